// optimark evaluate: how well layouts of K markers reconstruct the whole dense capture
// (include/optimark/eval/protocol.hpp states the protocol), for every method of the seam
// (select/registry.hpp: the seed method, the baselines, greedy, the conditional-variance
// optimiser and `optimized`, the inner cross-validated choice among candidates), compared by
// compare/comparison.hpp; a table on stdout, JSON {"protocol", "results", "recommended"} and the
// RMSE-versus-K plot (SVG). This file parses arguments and prints; the library does the work.
#include <optimark/support/svd_instance.hpp>  // first: the SVD is compiled in instances/
#include <optimark/clean/stabilize.hpp>
#include <optimark/compare/comparison.hpp>
#include <optimark/compare/evaluation.hpp>
#include <optimark/select/registry.hpp>
#include <optimark/io/capture_file.hpp>
#include <optimark/eval/by_input.hpp>
#include <optimark/io/evaluation_json.hpp>
#include <optimark/io/preprocess.hpp>
#include <optimark/io/json.hpp>
#include <optimark/rig/mirror.hpp>
#include <optimark/svg/eval_svg.hpp>
#include <optimark/eval/marker_error.hpp>
#include <optimark/eval/driving_error.hpp>
#include <optimark/html/evaluate_page.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "viewer_assets.hpp"

namespace optimark_cli {
namespace {

using optimark::Index;

struct EvalArgs {
  Preprocess pre;
  std::string inputs, credit, counts = "6,10,15,20", methods = "seed,random,farthest,kmedoids,qr,greedy,variance,optimized", json_out,
      svg_out, html_out, fixed, forbidden, folds = "5", up = "auto";
  Index stride = 5, draws = 20, max_count = 60, input_rank = 0, driving_max_markers = 8;
  double ridge = 1e-6, max_rmse = 0, min_spacing = 0;
  std::uint64_t seed = 1;
  int threads = 1;  // set by add_threads_option: all cores
  bool no_symmetry = false, no_region_minimum = false, nested = false, quiet = false;
  bool optimized_pairs = false, optimized_region_minimum = false, common_markers = false, driving_models = false;
};

/// --inputs: several takes of the same markers back to back (io::read_takes), then the
/// pre-processing of Preprocess (gap filling, stabilisation onto the first take's rest frame, regions).
Input load_takes(Preprocess& pre, const std::vector<std::string>& files, const Log& log) {
  for (const auto& f : files) log("reading %s", f.c_str());
  optimark::io::CaptureReadResult r = read_takes(files);
  for (const auto& w : r.warnings) log("warning: %s", w.c_str());
  Input in;
  in.capture = std::move(r.capture);
  in.credit = "input: " + in.capture.source;
  in.regions = optimark::RegionMap::single(in.capture);
  log("%zu takes back to back: %lld frames, %lld markers", files.size(), static_cast<long long>(in.capture.frames()),
      static_cast<long long>(in.capture.markers()));
  pre.apply(in, log);
  return in;
}

using optimark::MethodRow;

/// "5-block cross-validation", or "leave-one-capture-out (4 captures)".
std::string folds_text(const optimark::EvaluationData& d) {
  if (!d.inputs.empty()) return "leave-one-capture-out (" + std::to_string(d.inputs.size()) + " captures)";
  return std::to_string(d.protocol.folds) + "-block cross-validation";
}

/// With --nested: whether `r` holds a layout (and its clusters) per block.
bool has_nested_layouts(const MethodRow& r, const optimark::EvaluationData& d, const EvalArgs& a) {
  return a.nested && r.nested_layouts.size() == std::size_t(d.protocol.folds) &&
         r.nested_owners.size() == r.nested_layouts.size();
}

/// --driving-models: one row's models as the JSON's "models" (and "models_nested").
json driving_models_json(const std::vector<optimark::DrivingReport>& reports, const optimark::EvaluationData& d) {
  json models = json::array();
  for (const optimark::DrivingReport& m : reports) {
    json per_region = json::array();
    for (std::size_t g = 0; g < d.regions.size(); ++g)
      per_region.push_back({{"region", d.regions[g]},
                            {"rmse_mm", m.reconstruction.per_region[g].rmse_mm},
                            {"p95_mm", m.reconstruction.per_region[g].p95_mm},
                            {"max_mm", m.reconstruction.per_region[g].max_mm}});
    models.push_back({{"model", m.model},
                      {"rmse_mm", m.reconstruction.overall.rmse_mm},
                      {"mean_mm", m.reconstruction.overall.mean_mm},
                      {"p95_mm", m.reconstruction.overall.p95_mm},
                      {"max_mm", m.reconstruction.overall.max_mm},
                      {"edge_rmse_mm", m.edge_rmse_mm},
                      {"per_region", per_region}});
  }
  return models;
}

/// --driving-models: what the JSON's "driving_models" hold (its protocol entry).
std::string driving_protocol_text() {
  return "each row's layout as three driving rigs, each block reconstructed by the rig fitted on the others at "
         "ridge_relative: influence (the paper's weights, nothing fitted), linear (reconstruction_linear), sparse "
         "(each marker on at most P layout markers chosen for it by forward selection on the training blocks); "
         "edge_rmse_mm: the RMSE of each edge vector to a marker's 6 nearest at rest; random: its first draw's "
         "layout; models_nested (with --nested and --folds by-input): each block driven by its fold's layout, chosen "
         "without it, with that layout's clusters (eval/driving_error.hpp)";
}

/// --driving-models: the table of the rows' models (rows without them, e.g. a plain row under
/// --nested, are left out).
void print_driving_table(const std::vector<MethodRow>& rows, const std::vector<std::vector<optimark::DrivingReport>>& driving,
                         Index max_markers, const char* what) {
  std::printf("\n| method | K | influence RMSE / p95 / max (mm)%s | linear | sparse (P = %lld) | edge RMSE "
              "influence / linear / sparse (mm) |\n|---|---:|---:|---:|---:|---:|\n",
              what, static_cast<long long>(max_markers));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (driving[i].size() != 3) continue;
    std::printf("| %s | %zu |", rows[i].method.c_str(), rows[i].layout.selected.size());
    for (const optimark::DrivingReport& m : driving[i])
      std::printf(" %.3f / %.3f / %.3f |", m.reconstruction.overall.rmse_mm, m.reconstruction.overall.p95_mm,
                  m.reconstruction.overall.max_mm);
    std::printf(" %.3f / %.3f / %.3f |\n", driving[i][0].edge_rmse_mm, driving[i][1].edge_rmse_mm,
                driving[i][2].edge_rmse_mm);
  }
}

/// --html: the evaluate page (html/evaluate_page.hpp). Each row's per-marker held-out error
/// (eval/marker_error.hpp) from its nested layouts with --nested, else from its layout;
/// random's from its first draw (the row's RMSE is the draws' mean).
std::string evaluate_html(const Input& in, const optimark::EvaluationData& d, const std::vector<MethodRow>& rows,
                          const std::vector<optimark::Recommendation>& recommended, const EvalArgs& a,
                          const std::string& chart, const optimark::html::ViewerAssets& assets,
                          const std::vector<std::vector<optimark::DrivingReport>>& driving,
                          const std::vector<std::vector<optimark::DrivingReport>>& driving_nested, const Log& log) {
  log("viewer: each marker's held-out error for %zu rows", rows.size());
  std::vector<optimark::html::EvaluatedRow> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const MethodRow& r = rows[i];
    if (r.requested == 0) continue;  // --max-rmse-mm's row: the table and the JSON have it
    optimark::html::EvaluatedRow e;
    // --driving-models: the rigs' errors beside the row's, nested where the page's errors are.
    const bool nested_rigs = i < driving_nested.size() && !driving_nested[i].empty();
    if (i < driving.size())
      for (const optimark::DrivingReport& m : nested_rigs ? driving_nested[i] : driving[i])
        e.driving.push_back({m.model, m.reconstruction.overall.rmse_mm, m.reconstruction.overall.p95_mm,
                             m.reconstruction.overall.max_mm, m.edge_rmse_mm});
    e.method = r.method;
    e.k = Index(r.layout.selected.size());
    e.layout = r.layout.selected;
    const bool nested = a.nested && r.nested_layouts.size() == std::size_t(d.protocol.folds);
    e.rmse_mm = nested ? r.nested_rmse : r.linear.overall.rmse_mm;
    e.marker_rmse_mm = optimark::marker_rmse(
        d, [&](Index b) { return nested ? r.nested_layouts[std::size_t(b)] : r.layout.selected; });
    out.push_back(std::move(e));
  }
  optimark::html::EvaluatePageOptions o;
  o.credit = in.credit;
  o.up = a.up;
  o.chart_svg = chart.substr(chart.find("<svg"));
  o.error_label = a.nested ? "nested held-out RMSE" : "held-out RMSE";
  o.summary = {std::to_string(d.frame_count()) + " frames used (stride " + std::to_string(a.stride) + "), " +
                   folds_text(d) +
                   (a.nested ? ", each fold's layout chosen on its training blocks alone (--nested)" : ""),
               "Colour: each marker's " + o.error_label + " of the linear map (random: its first draw's layout)."};
  if (!recommended.empty()) {
    o.initial_method = recommended.back().method;
    o.initial_k = recommended.back().k;
  }
  const optimark::html::Page page = optimark::html::evaluate_page(in.capture, d, out, o);
  log("viewer: %s", optimark::html::view_text(page.data["view"]).c_str());
  return page.text(assets);
}

int run(const EvalArgs& given) {
  EvalArgs a = given;  // --folds by-input sets nested
  const Log log{a.quiet};
  refuse_overwrite(a.json_out, {a.pre.input, a.pre.regions});
  refuse_overwrite(a.svg_out, {a.pre.input, a.pre.regions});
  refuse_overwrite(a.html_out, {a.pre.input, a.pre.regions});
  for (const auto& f : split_names(a.inputs))
    for (const auto& o : {a.json_out, a.svg_out, a.html_out}) refuse_overwrite(o, {f});
  const optimark::html::ViewerAssets assets =
      a.html_out.empty() ? optimark::html::ViewerAssets{} : optimark::html::embedded_viewer_assets();
  if (!a.inputs.empty() && !a.pre.input.empty())
    throw optimark::invalid_input("cli.inputs", "--input and --inputs exclude each other");
  const std::vector<std::string> methods = split_names(a.methods);
  const std::vector<std::string>& known = optimark::method_names();
  if (methods.empty()) throw optimark::invalid_input("cli.methods", "--methods names no method");
  for (const auto& m : methods)
    if (std::find(known.begin(), known.end(), m) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw optimark::invalid_input("cli.methods", "unknown method '" + m + "' (known: " + list + ")");
    }
  std::vector<Index> counts;
  for (const auto& c : split_names(a.counts)) {
    char* end = nullptr;
    const long long v = std::strtoll(c.c_str(), &end, 10);
    if (end != c.c_str() + c.size() || v < 1)
      throw optimark::invalid_input("cli.counts", "--counts must be positive integers, got '" + c + "'");
    counts.push_back(Index(v));
  }
  if (counts.empty() && !(a.max_rmse > 0)) throw optimark::invalid_input("cli.counts", "--counts names no count");
  if (a.draws < 1) throw optimark::invalid_input("cli.draws", "--draws must be at least 1");
  if (a.max_rmse < 0 || !std::isfinite(a.max_rmse))
    throw optimark::invalid_input("cli.max_rmse", "--max-rmse-mm must be a positive number of mm");

  // --folds: a number of contiguous blocks, or by-input (leave one capture of --inputs out).
  const bool by_input = a.folds == "by-input";
  optimark::Index folds = 0;
  if (!by_input) {
    char* end = nullptr;
    const long long v = std::strtoll(a.folds.c_str(), &end, 10);
    if (a.folds.empty() || end != a.folds.c_str() + a.folds.size())  // (a count below 2: evaluate.folds)
      throw optimark::invalid_input("cli.folds", "--folds must be a number of blocks (at least 2) or by-input, got '" +
                                                     a.folds + "'");
    folds = optimark::Index(v);
  } else if (a.inputs.empty()) {
    throw optimark::invalid_input("cli.folds", "--folds by-input holds out one capture of --inputs A,B,... at a "
                                               "time; give at least 2 with --inputs");
  } else if (a.max_rmse > 0) {
    throw optimark::invalid_input("cli.folds", "--max-rmse-mm is not available with --folds by-input");
  }
  if (a.input_rank != 0 && !by_input)
    throw optimark::invalid_input("cli.input_rank", "--input-rank applies to --folds by-input");
  a.nested = a.nested || by_input;  // by-input: the layout is chosen again without each capture

  Preprocess pre = a.pre;
  Inputs stats;
  Input in;
  if (a.common_markers && !by_input)
    throw optimark::invalid_input("cli.common_markers", "--common-markers applies to --folds by-input");
  if (by_input) stats = load_inputs(pre, split_names(a.inputs), a.stride, a.input_rank, a.common_markers, in, log);
  else in = a.inputs.empty() ? pre.load(log) : load_takes(pre, split_names(a.inputs), log);
  if (!a.credit.empty()) in.credit += "; " + a.credit;
  optimark::EvaluationProtocol protocol;
  protocol.stride = a.stride;
  protocol.folds = folds;
  protocol.ridge = a.ridge;
  const int threads = checked_threads(a.threads);
  const optimark::EvaluationData d =
      by_input ? optimark::prepare_by_input(in.capture, in.regions, stats.sources, stats.input_begin, protocol,
                                            optimark::SimdCovariance(threads))
               : optimark::prepare_evaluation(in.capture, in.regions, protocol, optimark::SimdCovariance(threads));
  const Index m = d.marker_count();
  for (Index k : counts)
    if (k > m)
      throw optimark::invalid_input("cli.counts", "count " + std::to_string(k) + " exceeds the " + std::to_string(m) +
                                                      " evaluated markers");
  log("evaluating on %lld frames (stride %lld, %s), %lld markers in %zu regions",
      static_cast<long long>(d.frame_count()), static_cast<long long>(a.stride), folds_text(d).c_str(),
      static_cast<long long>(m), d.regions.size());

  // The comparison (compare/evaluation.hpp): greedy's pairs and region rule, the seed method's
  // capture, the random draws; the constraints of the methods that honour them (variance,
  // optimized): --fixed, --forbidden; pairs and one marker per region only when asked
  // (--symmetric-pairs, --region-minimum): unlike greedy's, they are off by default, as on
  // AnimFace they cost 5-30 % of nested RMSE (docs/evaluation.md).
  optimark::EvaluationRequest q;
  q.methods = methods;
  q.counts = counts;
  q.nested = a.nested;
  q.draws = a.draws;
  q.seed = a.seed;
  q.greedy_symmetric = !a.no_symmetry;
  q.greedy_region_minimum = !a.no_region_minimum;
  q.constraints.fixed_names = split_names(a.fixed);
  q.constraints.forbidden_names = split_names(a.forbidden);
  q.constraints.min_spacing_mm = a.min_spacing;
  q.constraints.symmetric = a.optimized_pairs;
  q.constraints.one_per_region = a.optimized_region_minimum;
  q.threads = threads;
  const auto has = [&](const char* name) { return std::find(methods.begin(), methods.end(), name) != methods.end(); };
  if ((!q.constraints.fixed_names.empty() || !q.constraints.forbidden_names.empty() || a.min_spacing > 0) &&
      !has("optimized") && !has("variance"))
    throw optimark::invalid_input("cli.constraints", "--fixed, --forbidden and --min-spacing apply to the methods that "
                                                     "honour them (optimized, variance); name one in --methods");
  if (!(a.min_spacing >= 0) || !std::isfinite(a.min_spacing))
    throw optimark::invalid_input("cli.min_spacing", "--min-spacing must be a number of mm >= 0");
  optimark::EvaluationRun run = optimark::evaluation_setup(in.capture, in.regions, d, q);
  const optimark::MethodSettings& settings = run.settings;
  const optimark::SelectionConstraints& constraints = run.constraints;
  // A contradiction in the constraints is refused before any work.
  if (a.max_rmse > 0) optimark::ConditionalVarianceSelector check(d, constraints, settings.variance);
  if (!counts.empty()) optimark::run_evaluation(run, d, q, [&](const std::string& s) { log("%s", s.c_str()); });
  std::vector<MethodRow>& rows = run.rows;
  // --nested: the best method per K on the nested linear error (with --fixed / --forbidden,
  // among the methods that honour them).
  const std::vector<optimark::Recommendation>& recommended = run.recommended;
  for (const auto& r : recommended)
    log("recommended at K = %lld: %s (%.3f mm nested)", static_cast<long long>(r.k), r.method.c_str(),
        r.rmse_mm_nested);
  json target_json;
  if (a.max_rmse > 0) {
    log("the smallest optimized layout whose nested RMSE is at most %.3f mm (at most %lld markers)", a.max_rmse,
        static_cast<long long>(a.max_count));
    const auto method = optimark::make_method("optimized", settings);
    optimark::MethodComparison cmp(d, true);
    cmp.threads = threads;
    const optimark::TargetedLayout t = optimark::smallest_layout(cmp, *method, a.max_rmse, a.max_count, constraints);
    MethodRow row = t.row;
    row.requested = 0;
    json tried = json::array();
    for (const auto& [k, e] : t.tried) tried.push_back({{"K", k}, {"rmse_mm_nested", e}});
    target_json = {{"max_rmse_mm", a.max_rmse}, {"target_met", t.met}, {"counts_tried", tried}};
    if (!t.met)
      log("note: no optimized layout of at most %lld markers reaches %.3f mm nested",
          static_cast<long long>(a.max_count), a.max_rmse);
    rows.push_back(std::move(row));
  }

  // --driving-models: every row's layout judged as the three driving rigs (eval/driving_error.hpp);
  // with --nested (and by-input) also each fold's own layout driving its held-out block.
  json driving_json = json::array();
  std::vector<std::vector<optimark::DrivingReport>> driving, driving_nested;
  if (a.driving_models) {
    optimark::DrivingEvaluation de;
    de.max_markers = a.driving_max_markers;
    de.threads = threads;
    const std::vector<optimark::Edge> edges = optimark::neighbour_edges(d.rest, de.neighbours);
    for (const MethodRow& r : rows) {
      driving.push_back(optimark::evaluate_driving_models(d, r.layout.selected, r.layout.owner, de, edges));
      json row = {{"method", r.method},
                  {"count", Index(r.layout.selected.size())},
                  {"requested", r.requested},
                  {"models", driving_models_json(driving.back(), d)}};
      if (has_nested_layouts(r, d, a)) {
        driving_nested.push_back(
            optimark::evaluate_driving_models_nested(d, r.nested_layouts, r.nested_owners, de, edges));
        row["models_nested"] = driving_models_json(driving_nested.back(), d);
      } else {
        driving_nested.emplace_back();
      }
      driving_json.push_back(std::move(row));
    }
  }

  // Table.
  std::printf("| method | K | RMSE linear (mm) | mean | p95 | max | RMSE influence (mm) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  for (const MethodRow& r : rows) {
    char buf[64];
    if (r.method == "random") std::snprintf(buf, sizeof buf, "%.3f ± %.3f", r.linear.overall.rmse_mm, r.rmse_sd);
    else std::snprintf(buf, sizeof buf, "%.3f", r.linear.overall.rmse_mm);
    std::string label = r.method;
    if (r.requested == 0) label += " (RMSE <= " + std::to_string(a.max_rmse).substr(0, 5) + ")";
    else if (r.requested != Index(r.layout.selected.size())) label += " (asked " + std::to_string(r.requested) + ")";
    std::printf("| %s | %zu | %s | %.3f | %.3f | %.3f | %.3f |\n", label.c_str(), r.layout.selected.size(), buf,
                r.linear.overall.mean_mm, r.linear.overall.p95_mm, r.linear.overall.max_mm,
                r.influence.overall.rmse_mm);
  }

  bool any_nested = false;
  for (const MethodRow& r : rows) any_nested = any_nested || r.nested_rmse >= 0;
  if (any_nested) {
    std::printf("\n| method | K | RMSE linear, layout chosen on all frames (mm) | RMSE linear, chosen inside each fold (mm) "
                "| RMSE influence, all frames (mm) | RMSE influence, inside each fold (mm) |\n");
    std::printf("|---|---:|---:|---:|---:|---:|\n");
    for (const MethodRow& r : rows)
      if (r.nested_rmse >= 0)
        std::printf("| %s | %zu | %.3f | %.3f | %.3f | %.3f |\n", r.method.c_str(), r.layout.selected.size(),
                    r.linear.overall.rmse_mm, r.nested_rmse, r.influence.overall.rmse_mm, r.nested_rmse_influence);
  }
  if (a.driving_models) {
    bool any = false;
    for (const auto& n : driving_nested) any = any || !n.empty();
    print_driving_table(rows, driving, a.driving_max_markers, any ? ", layout chosen on all frames" : "");
    if (any) print_driving_table(rows, driving_nested, a.driving_max_markers, ", each block's layout chosen without it");
  }
  if (by_input) {  // each capture held out: its RMSE, then the pooled one
    std::printf("\n| method | K |");
    for (const auto& name : d.inputs) std::printf(" held out %s (mm) |", std::filesystem::path(name).filename().string().c_str());
    std::printf(" pooled (mm) |\n|---|---:|");
    for (std::size_t c = 0; c <= d.inputs.size(); ++c) std::printf("---:|");
    std::printf("\n");
    for (const MethodRow& r : rows) {
      std::printf("| %s | %zu |", r.method.c_str(), r.layout.selected.size());
      for (double e : r.nested_block_rmse) std::printf(" %.3f |", e);
      std::printf(" %.3f |\n", r.nested_rmse);
    }
  }

  if (!a.json_out.empty() && by_input) {
    json j = optimark::io::by_input_evaluation_json(stats.stats, d, run, q, in.credit);
    if (a.driving_models) {
      j["protocol"]["driving_models"] = driving_protocol_text();
      j["driving_models"] = driving_json;
    }
    write_output(log, a.json_out, j.dump(2) + "\n");
  } else if (!a.json_out.empty()) {
    json j;
    j["optimark_version"] = optimark::version_string;
    j["input"] = {{"source", in.capture.source}, {"frames", in.capture.frames()}, {"markers", in.capture.markers()},
                  {"frame_rate", in.capture.frame_rate}, {"credit", in.credit}};
    for (const auto& item : pre.report.items()) j[item.key()] = item.value();
    j["protocol"] = {
        {"frames", "every " + std::to_string(a.stride) + "-th frame; frames where any evaluated marker is missing "
                   "dropped; the first kept frame is the rest pose"},
        {"stride", a.stride},
        {"frames_used", d.frame_count()},
        {"rest_frame", d.frames.front()},
        {"markers_evaluated", m},
        {"regions", d.regions},
        {"folds", folds},
        {"split", "contiguous blocks of the kept frames; each block tested once, fitted on the others"},
        {"reconstruction_linear",
         "least squares with intercept and ridge, per output coordinate over all 3K layout coordinates"},
        {"ridge_relative", a.ridge},
        {"ridge_definition", "lambda = ridge_relative * trace(Xc^T Xc) / (3K), Xc the centred training inputs"},
        {"reconstruction_influence",
         "d_j(t) = sum_k w_k(x_j) d_k(t), WendlandC2, radius 2 x median nearest-neighbour distance; clusters: "
         "the seed layout's own, else each marker to the layout marker it correlates with most (PearsonSum)"},
        {"error", "3D Euclidean distance (mm) between true and reconstructed displacement from the rest frame, over "
                  "every test frame and every evaluated marker (layout markers included)"},
        {"p95", "linear interpolation between order statistics"},
        {"selection", "layouts are chosen on all kept frames; only the reconstruction map is held out (greedy "
                      "minimises this same cross-validated error; --nested adds rmse_mm_nested to every method, the "
                      "layout chosen again inside each fold on its training blocks alone: the seed method on a capture "
                      "of those frames at stride 1, k-medoids on their correlation, QR on their displacements, greedy "
                      "by its inner cross-validation; random and farthest do not look at the motion, so every fold "
                      "keeps their layout; variance on the training frames' covariance; optimized by inner cross-validation on the "
                      "training blocks alone; clusters for the "
                      "influence mapping, rmse_mm_influence_nested, from the training frames' correlation, or the seed "
                      "layout's own)"},
        {"recommended", "with --nested: per K, the method of lowest rmse_mm_nested (with --fixed/--forbidden: among "
                        "the methods that honour them: optimized, variance)"}};
    j["results"] = optimark::io::evaluation_rows_to_json(run, d, a.seed, target_json);
    if (a.nested) j["recommended"] = optimark::io::recommendations_to_json(recommended);
    if (a.driving_models) {
      j["protocol"]["driving_models"] = driving_protocol_text();
      j["driving_models"] = driving_json;
    }
    write_output(log, a.json_out, j.dump(2) + "\n");
  }
  if (!a.svg_out.empty() || !a.html_out.empty()) {
    std::vector<optimark::EvalSeries> series;
    for (const auto& method : methods) {
      optimark::EvalSeries s{method, {}};
      for (const MethodRow& r : rows)
        if (r.method == method && r.requested > 0)
          // --nested plots the honest errors (the layout chosen inside each fold); random's bars
          // stay its plain spread (its nested layouts are its plain ones).
          s.points.push_back({double(r.layout.selected.size()), a.nested ? r.nested_rmse : r.linear.overall.rmse_mm,
                              a.nested ? r.nested_rmse_influence : r.influence.overall.rmse_mm,
                              r.method == "random" ? r.rmse_sd : 0.0});
      if (!s.points.empty()) series.push_back(std::move(s));
    }
    optimark::EvalSvgOptions o;
    o.credit = in.credit + "; " + std::to_string(d.frame_count()) + " frames used, " + std::to_string(m) +
               " markers, " + folds_text(d) + " (docs/evaluation.md)" +
               (a.nested ? "; every line: each fold's layout chosen on its training blocks alone (--nested)" : "");
    if (a.nested) {
      o.linear_label = "linear (nested)";
      o.influence_label = "influence (nested)";
    }
    const std::string chart = optimark::eval_svg(series, o);
    if (!a.svg_out.empty()) write_output(log, a.svg_out, chart);
    if (!a.html_out.empty()) write_output(log, a.html_out, evaluate_html(in, d, rows, recommended, a, chart, assets, driving, driving_nested, log));
  }
  return 0;
}

}  // namespace

Command add_evaluate_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "held-out reconstruction error of layouts at marker counts K: the seed method against baselines");
  args->pre.add_options(cmd);
  cmd->add_option("--inputs", args->inputs, "several takes FILE,FILE,... back to back (instead of --input)");
  cmd->add_flag("--common-markers", args->common_markers,
                "--folds by-input: pool the captures on the markers every one has (the others are listed per input "
                "in the JSON); without it a marker missing from a capture is an error naming it");
  cmd->add_option("--input-rank", args->input_rank,
                  "--folds by-input: keep each capture's best rank-R form of its displacements (dense meshes; "
                  "the JSON reports the variance kept; default 0 = exact)");
  cmd->add_option("--counts", args->counts, "marker counts K (default 6,10,15,20)");
  cmd->add_option("--methods", args->methods,
                  "methods: seed,random,farthest,kmedoids,qr,greedy,variance,optimized (default all)");
  cmd->add_option("--fixed", args->fixed,
                  "optimized, variance: markers NAME,NAME,... that must be in the layout (they count toward K)");
  cmd->add_option("--forbidden", args->forbidden, "optimized, variance: markers NAME,NAME,... that may not be chosen");
  cmd->add_option("--min-spacing", args->min_spacing,
                  "optimized, variance: no two chosen markers closer than this at rest (mm; e.g. 10 on a dense mesh)");
  cmd->add_flag("--symmetric-pairs", args->optimized_pairs,
                "optimized, variance: choose left/right pairs together (default off; greedy's are on, see --no-symmetry)");
  cmd->add_flag("--region-minimum", args->optimized_region_minimum,
                "optimized, variance: at least one marker per region when K allows (default off; greedy's is on)");
  cmd->add_option("--stride", args->stride, "use every N-th frame (default 5, as the layout)");
  cmd->add_option("--folds", args->folds,
                  "contiguous cross-validation blocks (default 5), or by-input: hold out one capture of --inputs at a "
                  "time, each prepared on its own (its gap filling, stabilisation, rest frame); implies --nested");
  cmd->add_option("--ridge", args->ridge, "relative ridge term of the linear map (default 1e-6)");
  cmd->add_option("--draws", args->draws, "random layouts per count (default 20)");
  cmd->add_option("--seed", args->seed, "seed of the first random draw (default 1; draw i uses seed + i)");
  cmd->add_option("--max-rmse-mm", args->max_rmse,
                  "also: the smallest optimized layout whose nested RMSE is at most this (mm), with the constraints");
  cmd->add_option("--max-count", args->max_count, "at most this many markers for --max-rmse-mm (default 60)");
  cmd->add_flag("--no-symmetry", args->no_symmetry, "greedy: do not choose left/right pairs together");
  cmd->add_flag("--no-region-minimum", args->no_region_minimum,
                "greedy: do not require a marker per region");
  cmd->add_flag("--nested", args->nested,
                "also the nested error of every method: the layout chosen again inside each fold on its training "
                "blocks alone (honest for a method that looks at the motion, greedy above all; costs folds x the "
                "selection time)");
  cmd->add_flag("--driving-models", args->driving_models,
                "also every row's layout as the three driving rigs of `optimark rig` (influence, linear, sparse): "
                "their held-out RMSE, p95, max and edge RMSE on the same blocks (a table and \"driving_models\" in "
                "the JSON); with --nested and --folds by-input also each block driven by its fold's own layout "
                "(\"models_nested\", a second table), and --html shows the chosen row's rigs");
  cmd->add_option("--max-markers", args->driving_max_markers,
                  "--driving-models: the sparse rig's markers per vertex (default 8)");
  cmd->add_option("--credit", args->credit, "data credit line for the JSON and the picture (e.g. the data's licence)");
  cmd->add_option("--json", args->json_out, "write the evaluation (JSON) here");
  cmd->add_option("--svg", args->svg_out, "write the RMSE-versus-K plot (SVG) here");
  cmd->add_option("--html", args->html_out,
                  "write the 3D viewer here: each marker's held-out error on the face, by method and K (one "
                  "self-contained HTML file)");
  add_up_option(cmd, args->up);
  add_threads_option(cmd, args->threads);
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
