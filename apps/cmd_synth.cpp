// optimark synth: write the built-in dense capture (and its regions) to files.
#include <optimark/io/capture_file.hpp>
#include <optimark/io/json.hpp>
#include <optimark/synth/face.hpp>

#include "cli.hpp"

namespace optimark_cli {
namespace {

struct SynthArgs {
  std::string out, regions_out;
  std::uint64_t seed = 1;
  bool head_motion = false, quiet = false;
  double gap_rate = 0.0, noise_mm = 0.3;
};

int run(const SynthArgs& a) {
  const Log log{a.quiet};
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
  CLI::App* cmd = app.add_subcommand("synth", "write the built-in dense capture");
  cmd->add_option("--out", args->out, "output capture (.csv, .c3d, .trc)")->required();
  cmd->add_option("--regions-out", args->regions_out, "also write its regions JSON here");
  cmd->add_option("--seed", args->seed, "noise seed (default 1)");
  cmd->add_flag("--head-motion", args->head_motion, "add rigid head motion (default off)");
  cmd->add_option("--gap-rate", args->gap_rate, "occlusion gaps per marker per minute (default 0)");
  cmd->add_option("--noise-mm", args->noise_mm, "sensor noise standard deviation in mm (default 0.3)");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
