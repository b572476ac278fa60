// optimark synth: write the built-in dense capture (and its regions) to files, or (--kind) a
// large synthetic one: dense-mesh-like trajectories (synth/dense.hpp) or a face-like 4D
// capture with a real face's statistics (synth/face_4d.hpp), for trying the tool at density.
#include <optimark/io/capture_file.hpp>
#include <optimark/io/json.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>
#include <optimark/synth/face_4d.hpp>

#include "cli.hpp"

namespace optimark_cli {
namespace {

struct SynthArgs {
  std::string out, regions_out, kind = "face";
  optimark::Index markers = 0, frames = 0;
  std::uint64_t seed = 1;
  bool head_motion = false, quiet = false;
  double gap_rate = 0.0, noise_mm = 0.3;
};

int run(const SynthArgs& a) {
  const Log log{a.quiet};
  if (a.kind != "face") {  // one region of every marker: no regions file, no face options
    const auto refuse = [&](const std::string& what) {
      return optimark::invalid_input("cli.synth_options", what + " applies to --kind face only");
    };
    if (!a.regions_out.empty()) throw refuse("--regions-out");
    if (a.head_motion) throw refuse("--head-motion");
    if (a.gap_rate != 0.0) throw refuse("--gap-rate");
    if (a.noise_mm != 0.3) throw refuse("--noise-mm");
    if (a.markers < 1 || a.frames < 2)
      throw optimark::invalid_input("cli.synth_size", "--kind " + a.kind +
                                                          " needs --markers M (>= 1) and --frames N (>= 2), got " +
                                                          std::to_string(a.markers) + " and " + std::to_string(a.frames));
    const optimark::Capture c = a.kind == "dense" ? optimark::synthesize_dense(a.markers, a.frames, a.seed)
                                                  : optimark::synthesize_4d_face(a.markers, a.frames, a.seed);
    optimark::io::write_capture(a.out, c);
    log("wrote %s: %s, %lld frames, %lld markers, %.6g Hz", a.out.c_str(), c.source.c_str(),
        static_cast<long long>(c.frames()), static_cast<long long>(c.markers()), c.frame_rate);
    return 0;
  }
  if (a.markers != 0 || a.frames != 0)
    throw optimark::invalid_input("cli.synth_options", "--markers and --frames apply to --kind dense or face4d; "
                                                       "the built-in capture (--kind face) has its own");
  optimark::SynthOptions o;
  o.seed = a.seed;
  o.head_motion = a.head_motion;
  o.gap_rate = a.gap_rate;
  o.noise_mm = a.noise_mm;
  const optimark::SynthCapture s = optimark::synthesize_face(o);
  optimark::io::write_capture(a.out, s.capture);
  log("wrote %s: %lld frames, %lld markers, %.6g Hz", a.out.c_str(), static_cast<long long>(s.capture.frames()),
      static_cast<long long>(s.capture.markers()), s.capture.frame_rate);
  if (!a.regions_out.empty()) {
    optimark::io::write_regions_json(a.regions_out, s.regions);
    log("wrote %s: %zu regions", a.regions_out.c_str(), s.regions.regions.size());
  }
  return 0;
}

}  // namespace

Command add_synth_command(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cmd = app.add_subcommand("synth", "write the built-in dense capture, or (--kind) a large synthetic one");
  cmd->add_option("--out", args->out, "output capture (.csv, .c3d, .trc)")->required();
  cmd->add_option("--kind", args->kind,
                  "face (default: the built-in capture and its regions), dense (synthesize_dense: latent sources "
                  "mixed over a sheet) or face4d (synthesize_4d_face: a real 4D face's statistics, few broad modes)")
      ->check(CLI::IsMember({"face", "dense", "face4d"}));
  cmd->add_option("--markers", args->markers, "--kind dense or face4d: the marker count");
  cmd->add_option("--frames", args->frames, "--kind dense or face4d: the frame count (at 60 Hz)");
  cmd->add_option("--regions-out", args->regions_out, "also write its regions JSON here");
  cmd->add_option("--seed", args->seed, "noise seed (default 1)");
  cmd->add_flag("--head-motion", args->head_motion, "add rigid head motion (default off)");
  cmd->add_option("--gap-rate", args->gap_rate, "occlusion gaps per marker per minute (default 0)");
  cmd->add_option("--noise-mm", args->noise_mm, "sensor noise standard deviation in mm (default 0.3)");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
