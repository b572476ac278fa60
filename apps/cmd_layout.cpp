// optimark layout: the seed method (docs/method.md), or any method of the seam with --method
// (select/registry.hpp; its layout made a LayoutResult by select/method_layout.hpp), on a capture,
// with optional pre-processing and mirroring; a summary on stdout, the report (JSON) and
// picture (SVG).
#include <optimark/support/svd_instance.hpp>  // first: the SVD is compiled in instances/
#include <optimark/compare/comparison.hpp>
#include <optimark/io/evaluation_json.hpp>
#include <optimark/select/method_layout.hpp>
#include <optimark/select/registry.hpp>
#include <optimark/io/json.hpp>
#include <optimark/rig/mirror.hpp>
#include <optimark/svg/layout_svg.hpp>
#include <optimark/html/layout_page.hpp>

#include <cmath>

#include "cli.hpp"
#include "viewer_assets.hpp"
#include "seed_layout.hpp"

namespace optimark_cli {
namespace {

struct LayoutArgs {
  Preprocess pre;
  std::string json_out, svg_out, html_out, mesh, mesh_units = "auto", credit, metric = "pearson-sum", scalar = "double", midline, side_tokens = "L,R";
  std::string method = "seed", fixed, forbidden, inputs, up = "auto";
  optimark::Index stride = 5, target_count = 0, max_count = 60, input_rank = 0;
  double refinement = 1.0, mirror_tolerance = 3.0, max_rmse = 0, min_spacing = 0;
  double row_cache_mib = double(optimark::LayoutParameters{}.row_cache_bytes >> 20);
  bool refinement_given = false;
  int threads = 1;  // set by add_threads_option: all cores
  bool quiet = false, pairwise = false, mirror = false, common_markers = false;
};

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

/// --method NAME other than seed: K markers chosen through the seam on the evaluation
/// protocol's frames (every stride-th, 5 blocks for the methods that cross-validate), or with
/// --max-rmse-mm the smallest layout whose nested error meets the target; then clusters per
/// region (select/method_layout.hpp).
/// With --inputs (`stats`, the captures pooled in `in`), the pooled frames at stride 1 (each capture
/// already sampled from its own rest frame), one block per capture when there are at least 3.
optimark::LayoutResult chosen_layout(const LayoutArgs& a, const Input& in,
                                     const Inputs& stats, int threads, const Log& log,
                                     std::string& note) {
  const auto refuse = [&](const std::string& what) {
    return optimark::invalid_input("cli.method_options", what + " applies to --method seed only");
  };
  if (a.refinement_given) throw refuse("--refinement");
  if (!(a.min_spacing >= 0) || !std::isfinite(a.min_spacing))
    throw optimark::invalid_input("cli.min_spacing", "--min-spacing must be a number of mm >= 0");
  if (a.pairwise) throw refuse("--pairwise");
  if (a.metric != "pearson-sum") throw refuse("--metric");
  if (a.scalar != "double") throw refuse("--scalar");
  if ((a.target_count > 0) == (a.max_rmse > 0))
    throw optimark::invalid_input("cli.method_count", "--method " + a.method +
                                                          " needs the marker count: --target-count K, or --max-rmse-mm R");
  if (a.max_rmse < 0 || !std::isfinite(a.max_rmse))
    throw optimark::invalid_input("cli.max_rmse", "--max-rmse-mm must be a positive number of mm");
  optimark::EvaluationProtocol protocol;
  protocol.stride = stats.empty() ? a.stride : 1;
  const optimark::EvaluationData d =
      stats.size() >= 3
          ? optimark::prepare_by_input(in.capture, in.regions, stats.sources, stats.input_begin, protocol,
                                       optimark::SimdCovariance(threads))
          : optimark::prepare_evaluation(in.capture, in.regions, protocol, optimark::SimdCovariance(threads));
  if (a.target_count > d.marker_count())
    throw optimark::invalid_input("cli.target_count", "--target-count " + std::to_string(a.target_count) +
                                                          " exceeds the " + std::to_string(d.marker_count()) +
                                                          " markers of the regions");
  optimark::MethodSettings settings;
  settings.capture = &in.capture;
  settings.regions = in.regions;
  settings.threads = threads;
  optimark::MethodChoice choice =  // one marker per region when K allows
      optimark::method_with_constraints(a.method, settings, split_names(a.fixed), split_names(a.forbidden), a.min_spacing);
  const auto& method = choice.method;
  const optimark::SelectionConstraints& constraints = choice.constraints;
  optimark::ClusteredLayout chosen;
  optimark::Index requested = a.target_count;
  if (a.max_rmse > 0) {
    log("%s: the smallest layout whose nested RMSE is at most %.3f mm (at most %lld markers)", a.method.c_str(),
        a.max_rmse, static_cast<long long>(a.max_count));
    optimark::MethodComparison cmp(d, true);
    cmp.threads = threads;
    const optimark::TargetedLayout t = optimark::smallest_layout(cmp, *method, a.max_rmse, a.max_count, constraints);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %lld markers, nested RMSE %.3f mm (target %.3f mm)",
                  t.met ? "target met with" : "target NOT met; the largest layout tried:",
                  static_cast<long long>(t.row.layout.selected.size()), t.row.nested_rmse, a.max_rmse);
    note = buf;
    log("%s", note.c_str());
    chosen = t.row.layout;
    requested = optimark::Index(chosen.selected.size());
  } else {
    log("%s: choosing %lld markers on %lld frames", a.method.c_str(), static_cast<long long>(a.target_count),
        static_cast<long long>(d.frame_count()));
    chosen = method->choose(d, a.target_count, constraints);
    optimark::check_layout(*method, d, a.target_count, chosen);
  }
  if (!chosen.note.empty()) {
    log("%s", chosen.note.c_str());
    note += (note.empty() ? "" : "; ") + chosen.note;
  }
  return optimark::method_layout(in.capture, in.regions, d, chosen, requested);
}

int run(const LayoutArgs& a) {
  const Log log{a.quiet};
  refuse_overwrite(a.json_out, {a.pre.input, a.pre.regions});
  refuse_overwrite(a.svg_out, {a.pre.input, a.pre.regions});
  refuse_overwrite(a.html_out, {a.pre.input, a.pre.regions, a.mesh});
  if (!a.mesh.empty() && a.html_out.empty())
    throw optimark::invalid_input("cli.mesh_needs_html", "--mesh is drawn under the markers of --html: give --html OUT.html");
  // Before any work: a build without three.js refuses here, not after the layout.
  const optimark::html::ViewerAssets assets =
      a.html_out.empty() ? optimark::html::ViewerAssets{} : optimark::html::embedded_viewer_assets();
  const int threads = checked_threads(a.threads);
  Preprocess pre = a.pre;
  if (!a.inputs.empty() && !a.pre.input.empty())
    throw optimark::invalid_input("cli.inputs", "--input and --inputs exclude each other");
  for (const auto& f : split_names(a.inputs))
    for (const auto& o : {a.json_out, a.svg_out, a.html_out}) refuse_overwrite(o, {f});
  if (a.input_rank != 0 && a.inputs.empty())
    throw optimark::invalid_input("cli.input_rank", "--input-rank applies to --inputs");
  Inputs stats;
  Input in;
  if (a.inputs.empty()) in = pre.load(log);
  else stats = load_inputs(pre, split_names(a.inputs), a.stride, a.input_rank, a.common_markers, in, log);
  if (!a.credit.empty()) in.credit += "; " + a.credit;

  optimark::LayoutParameters p;
  p.stride = stats.empty() ? a.stride : 1;  // --inputs: every capture is sampled already
  p.refinement = a.refinement;
  p.target_count = a.target_count;
  p.pairwise_complete = a.pairwise;
  if (!std::isfinite(a.row_cache_mib) || a.row_cache_mib < 0 || a.row_cache_mib > 1048576)
    throw optimark::invalid_input("cli.row_cache", "--row-cache-mib must be a number of MiB from 0 to 1048576, got " +
                                                       std::to_string(a.row_cache_mib));
  p.row_cache_bytes = std::size_t(a.row_cache_mib * 1048576.0);
  std::string note;
  if (a.method == "seed" && a.min_spacing != 0)
    throw optimark::invalid_input("cli.method_options", "--min-spacing applies to --method optimized or variance, "
                                                        "not to the seed method");
  const optimark::LayoutResult result =
      a.method != "seed" ? chosen_layout(a, in, stats, threads, log, note)
                         : seed_layout(a.scalar, a.metric, in.capture, in.regions, p, threads);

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
  char how[128];
  if (a.method == "seed") std::snprintf(how, sizeof how, "refinement %.6g, %s", result.refinement, result.metric.c_str());
  else std::snprintf(how, sizeof how, "method %s", a.method.c_str());
  std::printf("layout: %zu markers (%s, stride %lld)%s\n", result.layout.size(), how,
              static_cast<long long>(stats.empty() ? result.parameters.stride : a.stride),
              twins.empty() ? "" : (" + " + std::to_string(twins.size()) + " mirrored twins").c_str());
  if (a.method == "seed" && a.target_count > 0 && !result.target.exhaustive)
    std::printf("search: bisection, %lld factors, %lld correlation rows computed, rows kept between clusterings "
                "<= %.1f MiB (peak %.1f MiB)\n",
                static_cast<long long>(result.target.candidates), static_cast<long long>(result.target.rows_computed),
                double(result.target.row_cache_limit_bytes) / 1048576.0,
                double(result.target.row_cache_peak_bytes) / 1048576.0);
  if (a.method == "seed" && a.target_count > 0 && !result.target.exact) {
    if (result.target.exhaustive)
      std::printf("note: no refinement factor gives exactly %lld markers; the closest reachable count is %lld\n",
                  static_cast<long long>(a.target_count), static_cast<long long>(result.target.achieved));
    else
      std::printf("note: the bisection of the refinement factor (a region above the matrix-free threshold) "
                  "reached %lld markers, the closest count of the %lld factors it tried to %lld\n",
                  static_cast<long long>(result.target.achieved), static_cast<long long>(result.target.candidates),
                  static_cast<long long>(a.target_count));
  }

  if (!a.json_out.empty()) {
    report.sections = pre.report;
    report.samples_filled_per_marker = pre.samples_filled_per_marker;
    optimark::io::LayoutReport full = optimark::io::layout_report(result, in.capture, report);
    full.extra_parameters["threads"] = threads;  // the kernel's team; the output is the same for any
    full.extra_parameters["method"] = a.method;
    if (a.max_rmse > 0) full.extra_parameters["max_rmse_mm"] = a.max_rmse;
    if (a.min_spacing > 0) full.extra_parameters["min_spacing_mm"] = a.min_spacing;
    if (!note.empty()) full.extra_parameters["method_note"] = note;
    if (!stats.empty()) {  // parameters.stride is the pooled frames' (1): each capture's sampling is here
      json inputs = json::array();
      for (const auto& st : stats.stats) inputs.push_back(optimark::io::input_to_json(st, in.capture.marker_names));
      full.extra_parameters["input_stride"] = a.stride;
      full.extra_parameters["inputs"] = inputs;
    }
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
  if (!a.html_out.empty()) {
    optimark::html::LayoutPageOptions o;
    o.credit = in.credit;
    o.twins = twins;
    o.up = a.up;
    if (a.method != "seed") o.method_line = "method " + a.method + ", stride " + std::to_string(a.stride);
    optimark::Mesh mesh;
    if (!a.mesh.empty()) {
      mesh = read_mesh(a.mesh, a.mesh_units);
      log("mesh %s: %lld vertices, %zu faces", a.mesh.c_str(), static_cast<long long>(mesh.vertex_count()),
          mesh.faces.size());
      o.mesh = &mesh;
    }
    const optimark::html::Page page = optimark::html::layout_page(in.capture, result, o);
    log("viewer: %s", optimark::html::view_text(page.data["view"]).c_str());
    write_output(log, a.html_out, page.text(assets));
  }
  return 0;
}

}  // namespace

Command add_layout_command(CLI::App& app) {
  auto args = std::make_shared<LayoutArgs>();
  CLI::App* cmd = app.add_subcommand("layout", "compute the optimized marker layout (docs/method.md)");
  args->pre.add_options(cmd);
  cmd->add_option("--stride", args->stride, "use every N-th frame (default 5)");
  cmd->add_option("--inputs", args->inputs,
                  "several captures FILE,FILE,... (instead of --input), pooled: each prepared on its own (gap filling, "
                  "stabilisation), sampled every --stride-th frame, its displacements from its own rest frame");
  cmd->add_flag("--common-markers", args->common_markers,
                "--inputs: pool on the markers every capture has (the others are listed per input in the JSON); "
                "without it a marker missing from a capture is an error naming it");
  cmd->add_option("--input-rank", args->input_rank,
                  "--inputs: keep each capture's best rank-R form of its displacements (dense meshes; default 0 = "
                  "exact)");
  auto* refine = cmd->add_option("--refinement", args->refinement,
                                 "refinement factor f, threshold = f * mean correlation (default 1.0)");
  auto* target = cmd->add_option("--target-count", args->target_count,
                                 "search the refinement factor giving K markers (or the closest count)");
  refine->excludes(target);
  cmd->add_option("--row-cache-mib", args->row_cache_mib,
                  "seed method, --target-count on a region above 4096 markers: correlation rows kept between the "
                  "bisection's clusterings, in MiB (default 256; the same layout for any value)");
  refine->each([args](const std::string&) { args->refinement_given = true; });
  cmd->add_option("--method", args->method,
                  "seed (default, the paper's method) or a method of `optimark evaluate`: random, farthest, kmedoids, "
                  "qr, greedy, variance, optimized (the evaluation's recommendation; needs --target-count or "
                  "--max-rmse-mm)")
      ->check(CLI::IsMember(optimark::method_names()));
  cmd->add_option("--fixed", args->fixed, "optimized, variance: markers NAME,NAME,... that must be in the layout");
  cmd->add_option("--forbidden", args->forbidden, "optimized, variance: markers NAME,NAME,... that may not be chosen");
  cmd->add_option("--min-spacing", args->min_spacing,
                  "optimized, variance: no two chosen markers closer than this at rest (mm; e.g. 10 on a dense mesh)");
  cmd->add_option("--max-rmse-mm", args->max_rmse,
                  "with --method: the smallest layout whose nested held-out RMSE is at most this (mm)");
  cmd->add_option("--max-count", args->max_count, "at most this many markers for --max-rmse-mm (default 60)");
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
  cmd->add_option("--html", args->html_out,
                  "write the 3D viewer here: one self-contained HTML file (orbit, click a marker, play the capture)");
  cmd->add_option("--mesh", args->mesh, "with --html: a mesh (.obj, .gltf, .glb) drawn under the markers");
  cmd->add_option("--credit", args->credit,
                  "data credit line for the pictures (e.g. the data's licence: \"AnimFace, CC BY-SA 4.0\")");
  add_mesh_units_option(cmd, args->mesh_units);
  add_up_option(cmd, args->up);
  add_threads_option(cmd, args->threads);
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
