// optimark: the command-line tool over the library.
//
//   optimark layout [--input FILE] [--regions FILE.json] [--stride N]
//                   [--refinement F | --target-count K] [--metric pearson-sum|pearson-mean]
//                   [--json OUT.json] [--svg OUT.svg]
//   optimark synth  --out FILE.csv [--regions-out FILE.json] [--seed S] ...
//
// Exit codes: 0 success, 2 bad input or usage (one line on stderr saying what is wrong),
// 1 an unexpected internal error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <optimark/io/capture_file.hpp>
#include <optimark/io/json.hpp>
#include <optimark/optimark.hpp>
#include <optimark/svg.hpp>
#include <optimark/synth.hpp>

namespace {

struct Log {
  bool quiet = false;
  template <typename... A>
  void operator()(const char* format, A... args) const {
    if (quiet) return;
    std::fprintf(stderr, "optimark: ");
    std::fprintf(stderr, format, args...);
    std::fprintf(stderr, "\n");
  }
};

/// Refuses an output path that names an input file: no input is ever overwritten.
void refuse_overwrite(const std::string& output, const std::vector<std::string>& inputs) {
  if (output.empty()) return;
  std::error_code ec;
  const auto out = std::filesystem::weakly_canonical(output, ec);
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    std::error_code ec2;
    if (std::filesystem::weakly_canonical(in, ec2) == out && !ec && !ec2)
      throw optimark::invalid_input("cli.output_is_input",
                                    "output '" + output + "' is the input file '" + in + "'; refusing to overwrite it");
  }
}

struct LayoutArgs {
  std::string input, regions, json, svg, metric = "pearson-sum", scalar = "double";
  optimark::Index stride = 5;
  double refinement = 1.0;
  optimark::Index target_count = 0;
  bool quiet = false;
};

template <typename Scalar, typename Metric>
optimark::LayoutResult run_layout(const optimark::Capture& capture, const optimark::RegionMap& map,
                                  const optimark::LayoutParameters& p) {
  return optimark::LayoutOptimizer<Scalar, Metric>(p).run(capture, map);
}

int layout_command(const LayoutArgs& a) {
  const Log log{a.quiet};
  refuse_overwrite(a.json, {a.input, a.regions});
  refuse_overwrite(a.svg, {a.input, a.regions});
  optimark::Capture capture;
  optimark::RegionMap map;
  std::string credit;
  if (a.input.empty()) {
    log("no --input: using the built-in dense capture (synthetic, 141 markers)");
    optimark::SynthCapture synth = optimark::synthesize_face();
    capture = std::move(synth.capture);
    map = std::move(synth.regions);
    credit = "built-in synthetic dense capture (optimark synth, seed 1)";
  } else {
    log("reading %s", a.input.c_str());
    optimark::io::CaptureReadResult r = optimark::io::read_capture(a.input);
    for (const auto& w : r.warnings) log("warning: %s", w.c_str());
    capture = std::move(r.capture);
    map = optimark::RegionMap::single(capture);
    credit = "input: " + a.input;
  }
  log("%lld frames, %lld markers, %.6g Hz", static_cast<long long>(capture.frames()),
      static_cast<long long>(capture.markers()), capture.frame_rate);
  if (!a.regions.empty()) map = optimark::io::read_regions_json(a.regions);

  optimark::LayoutParameters p;
  p.stride = a.stride;
  p.refinement = a.refinement;
  p.target_count = a.target_count;
  optimark::LayoutResult result;
  const bool sum = a.metric == "pearson-sum";
  if (a.scalar == "float")
    result = sum ? run_layout<float, optimark::PearsonSum>(capture, map, p)
                 : run_layout<float, optimark::PearsonMean>(capture, map, p);
  else
    result = sum ? run_layout<double, optimark::PearsonSum>(capture, map, p)
                 : run_layout<double, optimark::PearsonMean>(capture, map, p);

  if (!result.excluded.empty())
    log("%zu marker(s) in no region, excluded (listed in the JSON)", result.excluded.size());
  std::printf("%-20s %8s %8s %8s %10s %10s\n", "region", "markers", "frames", "layout", "mean_corr", "threshold");
  for (const auto& r : result.regions)
    std::printf("%-20s %8zu %8lld %8zu %10.4f %10.4f\n", r.name.c_str(), r.markers.size(),
                static_cast<long long>(r.frames_used), r.clustering.clusters.size(), r.mean_correlation,
                r.threshold);
  std::printf("layout: %zu markers (refinement %.6g, %s, stride %lld)\n", result.layout.size(), result.refinement,
              result.metric.c_str(), static_cast<long long>(result.parameters.stride));
  if (a.target_count > 0 && !result.target.exact)
    std::printf("note: no refinement factor gives exactly %lld markers; the closest reachable count is %lld\n",
                static_cast<long long>(a.target_count), static_cast<long long>(result.target.achieved));
  if (!a.json.empty()) {
    optimark::io::write_layout_json(a.json, result, capture);
    log("wrote %s", a.json.c_str());
  }
  if (!a.svg.empty()) {
    optimark::SvgOptions o;
    o.credit = credit;
    optimark::io::detail::write_file_atomically(a.svg, optimark::layout_svg(capture, result, o));
    log("wrote %s", a.svg.c_str());
  }
  return 0;
}

struct SynthArgs {
  std::string out, regions_out;
  std::uint64_t seed = 1;
  bool head_motion = false, quiet = false;
  double gap_rate = 0.0, noise_mm = -1;
};

int synth_command(const SynthArgs& a) {
  const Log log{a.quiet};
  optimark::SynthOptions o;
  o.seed = a.seed;
  o.head_motion = a.head_motion;
  o.gap_rate = a.gap_rate;
  if (a.noise_mm >= 0) o.noise_mm = a.noise_mm;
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

int main(int argc, char** argv) {
  CLI::App app{"optimark " + std::string(optimark::version_string) +
               ": optimized facial motion-capture marker layouts from a dense capture"};
  app.require_subcommand(1);

  LayoutArgs la;
  CLI::App* layout = app.add_subcommand("layout", "compute the optimized marker layout (docs/method.md)");
  layout->add_option("--input", la.input, "capture file (.csv); default: the built-in dense capture");
  layout->add_option("--regions", la.regions,
                     "regions JSON {\"regions\": {name: [markers]}}; default: the built-in capture's "
                     "regions, or one region of all markers");
  layout->add_option("--stride", la.stride, "use every N-th frame (default 5)");
  auto* refine = layout->add_option("--refinement", la.refinement, "refinement factor f, threshold = f * mean correlation (default 1.0)");
  auto* target = layout->add_option("--target-count", la.target_count,
                                    "search the refinement factor giving K markers (or the closest count)");
  refine->excludes(target);
  layout->add_option("--metric", la.metric, "pearson-sum (default) or pearson-mean")
      ->check(CLI::IsMember({"pearson-sum", "pearson-mean"}));
  layout->add_option("--scalar", la.scalar, "correlation precision: double (default) or float")
      ->check(CLI::IsMember({"double", "float"}));
  layout->add_option("--json", la.json, "write the layout report (JSON) here");
  layout->add_option("--svg", la.svg, "write the layout picture (SVG) here");
  layout->add_flag("--quiet,-q", la.quiet, "no progress messages on stderr");

  SynthArgs sa;
  CLI::App* synth = app.add_subcommand("synth", "write the built-in dense capture");
  synth->add_option("--out", sa.out, "output capture (.csv)")->required();
  synth->add_option("--regions-out", sa.regions_out, "also write its regions JSON here");
  synth->add_option("--seed", sa.seed, "noise seed (default 1)");
  synth->add_flag("--head-motion", sa.head_motion, "add rigid head motion (default off)");
  synth->add_option("--gap-rate", sa.gap_rate, "occlusion gaps per marker per minute (default 0)");
  synth->add_option("--noise-mm", sa.noise_mm, "sensor noise standard deviation in mm (default 0.3)");
  synth->add_flag("--quiet,-q", sa.quiet, "no progress messages on stderr");

  const auto known = [&](const std::string& name) {
    for (const CLI::App* sub : {layout, synth})
      if (sub->get_name() == name) return true;
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    std::fprintf(stderr, "optimark: error: unknown command '%s' (commands: layout, synth; see optimark --help)\n",
                 argv[1]);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "optimark: error: %s (see optimark --help)\n", e.what());
    return 2;
  }
  try {
    if (layout->parsed()) return layout_command(la);
    if (synth->parsed()) return synth_command(sa);
  } catch (const std::invalid_argument& e) {  // optimark::invalid_input, parse_error
    std::fprintf(stderr, "optimark: error: %s\n", e.what());
    return 2;
  } catch (const optimark::io_error& e) {
    std::fprintf(stderr, "optimark: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "optimark: internal error: %s\n", e.what());
    return 1;
  }
  return 2;
}
