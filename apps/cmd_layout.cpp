// optimark layout: the seed method (docs/method.md) on a capture, with optional
// pre-processing and mirroring; a summary on stdout, the report (JSON) and picture (SVG).
#include <optimark/io/json.hpp>
#include <optimark/rig/mirror.hpp>
#include <optimark/svg/layout_svg.hpp>

#include "cli.hpp"

namespace optimark_cli {
namespace {

struct LayoutArgs {
  Preprocess pre;
  std::string json_out, svg_out, metric = "pearson-sum", scalar = "double", midline, side_tokens = "L,R";
  optimark::Index stride = 5, target_count = 0;
  double refinement = 1.0, mirror_tolerance = 3.0;
  int threads = 1;  // set by add_threads_option: all cores
  bool quiet = false, pairwise = false, mirror = false;
};

template <typename Scalar, typename Metric>
optimark::LayoutResult run_layout(const optimark::Capture& c, const optimark::RegionMap& map,
                                  const optimark::LayoutParameters& p, int threads) {
  return optimark::LayoutOptimizer<Scalar, Metric>(p, {}, {}, optimark::SimdCovariance(threads)).run(c, map);
}

template <typename Scalar>
optimark::LayoutResult run_metric(const std::string& metric, const optimark::Capture& c,
                                  const optimark::RegionMap& map, const optimark::LayoutParameters& p, int threads) {
  if (metric == "pearson-mean") return run_layout<Scalar, optimark::PearsonMean>(c, map, p, threads);
  if (metric == "rv") return run_layout<Scalar, optimark::RvCoefficient>(c, map, p, threads);
  return run_layout<Scalar, optimark::PearsonSum>(c, map, p, threads);
}

/// The symmetry plane for --mirror: from the midline markers (--midline, or the built-in
/// capture's) when there are any, else from L/R name pairs when there are at least 3.
optimark::SymmetryPlane estimate_plane(const LayoutArgs& a, const Input& in, const optimark::SideTokens& tokens,
                                       optimark::Index frame) {
  const auto pairs = optimark::find_side_pairs(in.capture, tokens);
  std::vector<std::string> midline = in.midline;
  if (!a.midline.empty()) midline = split_names(a.midline);
  if (!midline.empty()) return optimark::plane_from_midline(in.capture, midline, frame);
  if (pairs.size() >= 3) return optimark::plane_from_pairs(in.capture, pairs, frame);
  throw optimark::invalid_input("mirror.no_plane",
                                "--mirror needs the symmetry plane: found " + std::to_string(pairs.size()) +
                                    " left/right name pair(s) (3 needed) and no midline markers (give --midline NAMES)");
}

int run(const LayoutArgs& a) {
  const Log log{a.quiet};
  refuse_overwrite(a.json_out, {a.pre.input, a.pre.regions});
  refuse_overwrite(a.svg_out, {a.pre.input, a.pre.regions});
  const int threads = checked_threads(a.threads);
  Preprocess pre = a.pre;
  Input in = pre.load(log);

  optimark::LayoutParameters p;
  p.stride = a.stride;
  p.refinement = a.refinement;
  p.target_count = a.target_count;
  p.pairwise_complete = a.pairwise;
  const optimark::LayoutResult result = a.scalar == "float" ? run_metric<float>(a.metric, in.capture, in.regions, p, threads)
                                                             : run_metric<double>(a.metric, in.capture, in.regions, p, threads);

  optimark::io::LayoutReportOptions report;
  std::vector<optimark::MirroredMarker> twins;
  if (a.mirror) {
    optimark::SideTokens tokens;
    const auto comma = a.side_tokens.find(',');
    if (comma == std::string::npos || comma == 0 || comma + 1 == a.side_tokens.size())
      throw optimark::invalid_input("cli.side_tokens", "--side-tokens must be LEFT,RIGHT (e.g. L,R), got '" +
                                                          a.side_tokens + "'");
    tokens.tokens = {{"Left", "Right"}, {a.side_tokens.substr(0, comma), a.side_tokens.substr(comma + 1)}};
    const auto plane = estimate_plane(a, in, tokens, result.regions.front().rest_frame);
    twins = optimark::mirror_layout(result, in.capture, plane, a.mirror_tolerance, tokens);
    log("mirrored: plane from %s (%lld markers, RMS %.3f mm), %zu twin(s)", plane.method.c_str(),
        static_cast<long long>(plane.markers_used), plane.rms_mm, twins.size());
    report.mirror = optimark::io::LayoutReportOptions::Mirror{plane, twins, a.mirror_tolerance};
  }

  if (!result.excluded.empty())
    log("%zu marker(s) in no region, excluded (listed in the JSON)", result.excluded.size());
  std::printf("%-20s %8s %8s %8s %10s %10s\n", "region", "markers", "frames", "layout", "mean_corr", "threshold");
  for (const auto& r : result.regions)
    std::printf("%-20s %8zu %8lld %8zu %10.4f %10.4f\n", r.name.c_str(), r.markers.size(),
                static_cast<long long>(r.frames_used), r.clustering.clusters.size(), r.mean_correlation, r.threshold);
  std::printf("layout: %zu markers (refinement %.6g, %s, stride %lld)%s\n", result.layout.size(), result.refinement,
              result.metric.c_str(), static_cast<long long>(result.parameters.stride),
              twins.empty() ? "" : (" + " + std::to_string(twins.size()) + " mirrored twins").c_str());
  if (a.target_count > 0 && !result.target.exact)
    std::printf("note: no refinement factor gives exactly %lld markers; the closest reachable count is %lld\n",
                static_cast<long long>(a.target_count), static_cast<long long>(result.target.achieved));

  if (!a.json_out.empty()) {
    report.sections = pre.report;
    report.samples_filled_per_marker = pre.samples_filled_per_marker;
    optimark::io::LayoutReport full = optimark::io::layout_report(result, in.capture, report);
    full.extra_parameters["threads"] = threads;  // the kernel's team; the output is the same for any
    const auto text = optimark::io::format_layout_json(full);
    write_output(log, a.json_out, text);
  }
  if (!a.svg_out.empty()) {
    optimark::SvgOptions o;
    o.credit = in.credit;
    o.twins = twins;
    if (pre.report.contains("stabilization"))
      o.stable_markers = pre.report["stabilization"]["markers"].get<std::vector<std::string>>();
    write_output(log, a.svg_out, optimark::layout_svg(in.capture, result, o));
  }
  return 0;
}

}  // namespace

Command add_layout_command(CLI::App& app) {
  auto args = std::make_shared<LayoutArgs>();
  CLI::App* cmd = app.add_subcommand("layout", "compute the optimized marker layout (docs/method.md)");
  args->pre.add_options(cmd);
  cmd->add_option("--stride", args->stride, "use every N-th frame (default 5)");
  auto* refine = cmd->add_option("--refinement", args->refinement,
                                 "refinement factor f, threshold = f * mean correlation (default 1.0)");
  auto* target = cmd->add_option("--target-count", args->target_count,
                                 "search the refinement factor giving K markers (or the closest count)");
  refine->excludes(target);
  cmd->add_option("--metric", args->metric,
                  "pearson-sum (default, the paper's), pearson-mean (pearson-sum / 3: the same clustering) "
                  "or rv (RV coefficient of the markers' 3D trajectories)")
      ->check(CLI::IsMember({"pearson-sum", "pearson-mean", "rv"}));
  cmd->add_option("--scalar", args->scalar, "correlation precision: double (default) or float")
      ->check(CLI::IsMember({"double", "float"}));
  cmd->add_flag("--pairwise", args->pairwise,
                "pairwise-complete correlation instead of listwise deletion of frames with gaps");
  cmd->add_flag("--mirror", args->mirror, "add a mirrored twin of every off-plane layout marker");
  cmd->add_option("--midline", args->midline, "midline markers NAME,NAME,... for the symmetry plane");
  cmd->add_option("--mirror-tolerance", args->mirror_tolerance,
                  "markers within this distance of the plane (mm) are midline markers (default 3)");
  cmd->add_option("--side-tokens", args->side_tokens, "left and right name tokens for pairs (default L,R)");
  cmd->add_option("--json", args->json_out, "write the layout report (JSON) here");
  cmd->add_option("--svg", args->svg_out, "write the layout picture (SVG) here");
  add_threads_option(cmd, args->threads);
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
