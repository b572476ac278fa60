// optimark evaluate: how well layouts of K markers reconstruct the whole dense capture
// (include/optimark/eval/protocol.hpp states the protocol), for the seed method and baselines at the
// same K (eval/baselines.hpp), the greedy held-out optimiser (eval/greedy.hpp) and the
// conditional-variance optimiser (eval/optimizer.hpp, method "optimized"); a table on stdout,
// JSON {"protocol", "results", "recommended"} and the RMSE-versus-K plot (SVG).
#include <optimark/eval/baselines.hpp>
#include <optimark/svg/eval_svg.hpp>
#include <optimark/eval.hpp>
#include <optimark/clean/gap_fill.hpp>
#include <optimark/io/capture_file.hpp>
#include <optimark/io/json.hpp>
#include <optimark/layout.hpp>
#include <optimark/rig/mirror.hpp>
#include <optimark/eval/greedy.hpp>
#include <optimark/eval/optimizer.hpp>
#include <optimark/clean/stabilize.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "cli.hpp"

namespace optimark_cli {
namespace {

using optimark::Index;

struct EvalArgs {
  Preprocess pre;
  std::string inputs, credit, counts = "6,10,15,20", methods = "seed,random,farthest,kmedoids,qr,greedy,optimized", json_out,
      svg_out, fixed, forbidden;
  Index stride = 5, folds = 5, draws = 20, max_count = 60;
  double ridge = 1e-6, max_rmse = 0;
  std::uint64_t seed = 1;
  int threads = 1;  // set by add_threads_option: all cores
  bool no_symmetry = false, no_region_minimum = false, nested = false, quiet = false;
  bool optimized_pairs = false, optimized_region_minimum = false;
};

/// --inputs: several takes of the same markers back to back, then the pre-processing of
/// Preprocess (gap filling, stabilisation onto the first take's rest frame, regions).
Input load_takes(Preprocess& pre, const std::vector<std::string>& files, const Log& log) {
  Input in;
  for (const auto& f : files) {
    log("reading %s", f.c_str());
    optimark::io::CaptureReadResult r = optimark::io::read_capture(f);
    for (const auto& w : r.warnings) log("warning: %s", w.c_str());
    if (in.capture.marker_names.empty()) {
      in.capture = std::move(r.capture);
      in.capture.residuals.resize(0, 0);
      continue;
    }
    if (r.capture.marker_names != in.capture.marker_names)
      throw optimark::invalid_input("cli.inputs", "take '" + f + "' does not have the markers of the first take, in its order");
    if (r.capture.frame_rate != in.capture.frame_rate)
      throw optimark::invalid_input("cli.inputs", "take '" + f + "' is at " + std::to_string(r.capture.frame_rate) +
                                                      " Hz, the first at " + std::to_string(in.capture.frame_rate));
    Eigen::MatrixXd p(in.capture.frames() + r.capture.frames(), in.capture.positions.cols());
    p << in.capture.positions, r.capture.positions;
    in.capture.positions = std::move(p);
  }
  std::string names;
  for (const auto& f : files) names += (names.empty() ? "" : "+") + std::filesystem::path(f).filename().string();
  in.capture.source = names;
  in.credit = "input: " + names;
  in.regions = optimark::RegionMap::single(in.capture);
  log("%zu takes back to back: %lld frames, %lld markers", files.size(), static_cast<long long>(in.capture.frames()),
      static_cast<long long>(in.capture.markers()));
  pre.apply(in, log);
  return in;
}

json stats_json(const optimark::ErrorStats& s) {
  return {{"rmse_mm", s.rmse_mm}, {"mean_mm", s.mean_mm}, {"p95_mm", s.p95_mm}, {"max_mm", s.max_mm}};
}

struct Row {
  std::string method;
  Index requested = 0;
  std::vector<Index> markers;
  optimark::ReconstructionReport linear, influence;
  double rmse_sd = 0, rmse_influence_sd = 0;
  double nested_rmse = -1;            // --nested: the layout chosen inside each fold (mm); -1 = not asked
  double nested_rmse_influence = -1;  // --nested: the same for the influence mapping (mm)
  json extra = json::object();
};

Row evaluate_row(const optimark::EvaluationData& d, const std::string& method, Index requested,
                 const std::vector<Index>& sel, const std::vector<Index>* owner = nullptr) {
  Row r;
  r.method = method;
  r.requested = requested;
  r.markers = sel;
  r.linear = optimark::evaluate_linear(d, sel);
  const std::vector<Index> own = owner ? *owner : optimark::assign_by_correlation(d, sel);
  r.influence = optimark::evaluate_weights(d, sel, optimark::evaluation_influence(d, sel, own));
  return r;
}

int run(const EvalArgs& a) {
  const Log log{a.quiet};
  refuse_overwrite(a.json_out, {a.pre.input, a.pre.regions});
  refuse_overwrite(a.svg_out, {a.pre.input, a.pre.regions});
  if (!a.inputs.empty() && !a.pre.input.empty())
    throw optimark::invalid_input("cli.inputs", "--input and --inputs exclude each other");
  const std::vector<std::string> methods = split_names(a.methods);
  const std::vector<std::string> known = {"seed", "random", "farthest", "kmedoids", "qr", "greedy", "optimized"};
  if (methods.empty()) throw optimark::invalid_input("cli.methods", "--methods names no method");
  for (const auto& m : methods)
    if (std::find(known.begin(), known.end(), m) == known.end())
      throw optimark::invalid_input("cli.methods", "unknown method '" + m +
                                                       "' (known: seed, random, farthest, kmedoids, qr, greedy, optimized)");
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

  Preprocess pre = a.pre;
  Input in = a.inputs.empty() ? pre.load(log) : load_takes(pre, split_names(a.inputs), log);
  if (!a.credit.empty()) in.credit += "; " + a.credit;
  optimark::EvaluationProtocol protocol;
  protocol.stride = a.stride;
  protocol.folds = a.folds;
  protocol.ridge = a.ridge;
  const int threads = checked_threads(a.threads);
  const optimark::EvaluationData d =
      optimark::prepare_evaluation(in.capture, in.regions, protocol, optimark::SimdCovariance(threads));
  const Index m = d.marker_count();
  for (Index k : counts)
    if (k > m)
      throw optimark::invalid_input("cli.counts", "count " + std::to_string(k) + " exceeds the " + std::to_string(m) +
                                                      " evaluated markers");
  log("evaluating on %lld frames (stride %lld, %lld blocks), %lld markers in %zu regions",
      static_cast<long long>(d.frame_count()), static_cast<long long>(a.stride), static_cast<long long>(a.folds),
      static_cast<long long>(m), d.regions.size());

  // Symmetric pairs among the evaluated markers (for greedy).
  optimark::GreedyOptions gopt;
  gopt.region_minimum = !a.no_region_minimum;
  for (const auto& p : optimark::find_side_pairs(in.capture)) {
    const Index l = d.find(in.capture.marker_names[std::size_t(p.left)]);
    const Index r = d.find(in.capture.marker_names[std::size_t(p.right)]);
    if (l >= 0 && r >= 0) gopt.pairs.emplace_back(l, r);
  }
  gopt.symmetric = !a.no_symmetry && !gopt.pairs.empty();

  std::vector<Row> rows;
  const auto has = [&](const char* name) { return std::find(methods.begin(), methods.end(), name) != methods.end(); };
  // The optimiser's constraints: --fixed, --forbidden; pairs and one marker per region only when
  // asked (--symmetric-pairs, --region-minimum): unlike greedy's, they are off by default, as
  // on AnimFace they cost 5-30 % of nested RMSE (docs/evaluation.md).
  optimark::SelectionConstraints constraints;
  constraints.fixed_names = split_names(a.fixed);
  constraints.forbidden_names = split_names(a.forbidden);
  constraints.pairs = gopt.pairs;
  constraints.symmetric = a.optimized_pairs && !gopt.pairs.empty();
  constraints.one_per_region = a.optimized_region_minimum;
  const bool constrained = !constraints.fixed_names.empty() || !constraints.forbidden_names.empty();
  if (constrained && !has("optimized"))
    throw optimark::invalid_input("cli.constraints", "--fixed and --forbidden apply to the method 'optimized' only; "
                                                     "name it in --methods");
  // Built before any other work, so that a contradiction in the constraints is refused at once.
  std::unique_ptr<optimark::ConditionalVarianceSelector> optimizer;
  if (has("optimized")) optimizer = std::make_unique<optimark::ConditionalVarianceSelector>(d, constraints);
  Eigen::MatrixXd svd_v;
  if (has("qr")) svd_v = Eigen::BDCSVD<Eigen::MatrixXd>(d.displacement, Eigen::ComputeThinV).matrixV();
  std::unique_ptr<optimark::GreedySelector> greedy;
  if (has("greedy") || a.max_rmse > 0) greedy = std::make_unique<optimark::GreedySelector>(d, gopt);
  std::unique_ptr<optimark::NestedGreedy> nested;
  if (has("greedy") && a.nested) nested = std::make_unique<optimark::NestedGreedy>(d, gopt);
  // --nested, the other methods: each fold's layout chosen on its training frames alone.
  optimark::FoldGrams grams;
  std::vector<optimark::EvaluationData> train;
  if (a.nested) {
    grams = optimark::fold_grams(d);
    for (Index b = 0; b < a.folds; ++b) train.push_back(optimark::training_data(d, b));
  }
  // --nested, the optimiser: one selector per fold on its training frames (shared by every K).
  std::vector<optimark::ConditionalVarianceSelector> optimizer_folds;
  if (a.nested && optimizer)
    for (Index b = 0; b < a.folds; ++b) optimizer_folds.emplace_back(train[std::size_t(b)], constraints);
  // Both nested errors of the per-fold layouts `folds` (fold b's chosen without block b).
  const auto record_nested = [&](Row& row, const std::vector<optimark::ClusteredLayout>& folds) {
    const auto fold = [&](Index b) { return folds[std::size_t(b)]; };
    const optimark::NestedEvaluation lin =
        optimark::nested_linear(d, [&](Index b) { return folds[std::size_t(b)].selected; }, &grams);
    row.nested_rmse = lin.rmse;
    row.nested_rmse_influence = optimark::nested_influence(d, fold).rmse;
    json layouts = json::array();
    for (const auto& l : lin.layouts) {
      json names = json::array();
      for (Index j : l) names.push_back(d.markers[std::size_t(j)]);
      layouts.push_back(names);
    }
    row.extra["rmse_mm_nested"] = row.nested_rmse;
    row.extra["rmse_mm_influence_nested"] = row.nested_rmse_influence;
    row.extra["nested_layouts"] = layouts;
  };
  // A layout without clusters of its own, fold b: each marker to the layout marker it
  // correlates with most on the training frames.
  const auto clustered = [&](Index b, std::vector<Index> sel) {
    optimark::ClusteredLayout l;
    l.owner = optimark::assign_by_correlation(train[std::size_t(b)], sel);
    l.selected = std::move(sel);
    return l;
  };
  const auto nested_row = [&](Row& row, const auto& choose) {
    if (!a.nested) return;
    std::vector<optimark::ClusteredLayout> folds;
    for (Index b = 0; b < a.folds; ++b) folds.push_back(clustered(b, choose(b)));
    record_nested(row, folds);
  };
  const auto seed_layout = [&](const optimark::Capture& c, Index k, Index stride) {
    optimark::LayoutParameters p;
    p.stride = stride;
    p.target_count = k;
    return optimark::LayoutOptimizer<>(p, {}, {}, optimark::SimdCovariance(threads)).run(c, in.regions);
  };
  // Fold b's training frames as a capture of their own, for the seed method (they are
  // already every stride-th frame, so its layout runs on them at stride 1).
  const auto training_capture = [&](Index b) {
    const std::vector<Index>& frames = train[std::size_t(b)].frames;
    optimark::Capture sub;
    sub.marker_names = in.capture.marker_names;
    sub.frame_rate = in.capture.frame_rate;
    sub.source = in.capture.source;
    sub.positions.resize(Index(frames.size()), in.capture.positions.cols());
    for (std::size_t i = 0; i < frames.size(); ++i) sub.positions.row(Index(i)) = in.capture.positions.row(frames[i]);
    return sub;
  };
  // The seed layout's markers and its own clusters (per evaluated marker, a position in the layout).
  const auto seed_clusters = [&](const optimark::LayoutResult& layout) {
    optimark::ClusteredLayout l;
    for (const auto& lm : layout.layout) l.selected.push_back(d.find(lm.name));
    l.owner.assign(std::size_t(m), -1);
    for (const auto& r : layout.regions)
      for (const auto& c : r.clustering.clusters) {
        const Index rep = d.find(r.markers[std::size_t(c.representative)]);
        const Index pos = Index(std::find(l.selected.begin(), l.selected.end(), rep) - l.selected.begin());
        for (Index mm : c.members) l.owner[std::size_t(d.find(r.markers[std::size_t(mm)]))] = pos;
      }
    return l;
  };

  for (Index k : counts) {
    for (const auto& method : methods) {
      log("%s at K = %lld", method.c_str(), static_cast<long long>(k));
      if (method == "seed") {
        const optimark::LayoutResult layout = seed_layout(in.capture, k, a.stride);
        const optimark::ClusteredLayout own = seed_clusters(layout);
        Row row = evaluate_row(d, "seed", k, own.selected, &own.owner);
        row.extra = {{"refinement", layout.refinement}, {"exact_count", layout.target.exact}};
        if (a.nested) {
          std::vector<optimark::ClusteredLayout> folds;
          for (Index b = 0; b < a.folds; ++b) folds.push_back(seed_clusters(seed_layout(training_capture(b), k, 1)));
          record_nested(row, folds);
        }
        rows.push_back(std::move(row));
      } else if (method == "random") {
        std::vector<Row> draws;
        for (Index i = 0; i < a.draws; ++i) {
          draws.push_back(evaluate_row(d, "random", k, optimark::random_markers(m, k, a.seed + std::uint64_t(i))));
          // A random layout never looks at the motion: every fold draws the same one.
          nested_row(draws.back(), [&](Index) { return draws.back().markers; });
        }
        Row row = draws.front();
        const auto mean_sd = [&](auto get, double& sd) {
          double s = 0, s2 = 0;
          for (const auto& r : draws) {
            s += get(r);
            s2 += get(r) * get(r);
          }
          const double mean = s / double(draws.size());
          sd = draws.size() > 1 ? std::sqrt(std::max(0.0, (s2 - double(draws.size()) * mean * mean) /
                                                            double(draws.size() - 1)))
                                : 0.0;
          return mean;
        };
        double unused = 0;
        row.linear.overall.rmse_mm = mean_sd([](const Row& r) { return r.linear.overall.rmse_mm; }, row.rmse_sd);
        row.linear.overall.mean_mm = mean_sd([](const Row& r) { return r.linear.overall.mean_mm; }, unused);
        row.linear.overall.p95_mm = mean_sd([](const Row& r) { return r.linear.overall.p95_mm; }, unused);
        row.linear.overall.max_mm = mean_sd([](const Row& r) { return r.linear.overall.max_mm; }, unused);
        row.influence.overall.rmse_mm =
            mean_sd([](const Row& r) { return r.influence.overall.rmse_mm; }, row.rmse_influence_sd);
        for (std::size_t g = 0; g < d.regions.size(); ++g) {
          row.linear.per_region[g].rmse_mm =
              mean_sd([g](const Row& r) { return r.linear.per_region[g].rmse_mm; }, unused);
          row.influence.per_region[g].rmse_mm =
              mean_sd([g](const Row& r) { return r.influence.per_region[g].rmse_mm; }, unused);
        }
        if (a.nested) {
          row.nested_rmse = mean_sd([](const Row& r) { return r.nested_rmse; }, unused);
          row.nested_rmse_influence = mean_sd([](const Row& r) { return r.nested_rmse_influence; }, unused);
        }
        json per_draw = json::array();
        for (const auto& r : draws) per_draw.push_back(r.linear.overall.rmse_mm);
        row.extra = {{"draws", a.draws},
                     {"seed", a.seed},
                     {"statistic", "mean over draws; markers = the first draw's"},
                     {"rmse_mm_sd", row.rmse_sd},
                     {"rmse_mm_influence_sd", row.rmse_influence_sd},
                     {"rmse_mm_draws", per_draw}};
        if (a.nested) {
          row.extra["rmse_mm_nested"] = row.nested_rmse;
          row.extra["rmse_mm_influence_nested"] = row.nested_rmse_influence;
        }
        rows.push_back(std::move(row));
      } else if (method == "farthest") {
        Row row = evaluate_row(d, "farthest", k, optimark::farthest_point_order(d.rest, k));
        // The rest pose (frame t_0, every fold's reference) is all it looks at.
        nested_row(row, [&](Index) { return row.markers; });
        rows.push_back(std::move(row));
      } else if (method == "kmedoids") {
        const auto medoids = [k](const optimark::EvaluationData& e) {
          return optimark::k_medoids(Eigen::MatrixXd((1.0 - e.similarity.array() / 3.0).matrix()), k).medoids;
        };
        Row row = evaluate_row(d, "kmedoids", k, medoids(d));
        nested_row(row, [&](Index b) { return medoids(train[std::size_t(b)]); });
        rows.push_back(std::move(row));
      } else if (method == "qr") {
        Row row = evaluate_row(d, "qr", k, optimark::qr_markers(d.displacement, k, &svd_v));
        nested_row(row, [&](Index b) { return optimark::qr_markers(train[std::size_t(b)].displacement, k); });
        rows.push_back(std::move(row));
      } else if (method == "greedy") {
        const auto g = greedy->select(k);
        Row row = evaluate_row(d, "greedy", k, g.markers);
        row.extra = {{"cv_rmse_path_mm", g.cv_rmse}, {"symmetric", gopt.symmetric},
                     {"region_minimum_met", g.region_minimum_met}};
        if (nested) {
          log("greedy K=%lld nested: selecting again inside each of the %lld folds", static_cast<long long>(k),
              static_cast<long long>(a.folds));
          const optimark::NestedGreedyResult ng = nested->select(k);
          nested_row(row, [&](Index b) { return ng.layouts[std::size_t(b)]; });
        }
        rows.push_back(std::move(row));
      } else if (method == "optimized") {
        const optimark::OptimizedLayout o = optimizer->select(k);
        Row row = evaluate_row(d, "optimized", k, o.markers);
        row.extra = {{"objective_mm2", o.objective_mm2},
                     {"greedy_objective_mm2", o.greedy_objective_mm2},
                     {"total_variance_mm2", o.total_variance_mm2},
                     {"exchanges", o.exchanges},
                     {"region_minimum_met", o.region_minimum_met},
                     {"symmetric", constraints.symmetric},
                     {"one_per_region", constraints.one_per_region},
                     {"fixed", constraints.fixed_names},
                     {"forbidden", constraints.forbidden_names}};
        nested_row(row, [&](Index b) { return optimizer_folds[std::size_t(b)].select(k).markers; });
        rows.push_back(std::move(row));
      }
    }
  }
  // --nested: the best method per K on the nested linear error (with --fixed / --forbidden,
  // among the methods that honour them: the optimiser alone).
  json recommended = json::array();
  for (Index k : counts) {
    const Row* best = nullptr;
    for (const Row& r : rows)
      if (r.requested == k && r.nested_rmse >= 0 && (!constrained || r.method == "optimized") &&
          (!best || r.nested_rmse < best->nested_rmse))
        best = &r;
    if (best) {
      recommended.push_back({{"K", k}, {"method", best->method}, {"rmse_mm_nested", best->nested_rmse}});
      log("recommended at K = %lld: %s (%.3f mm nested)", static_cast<long long>(k), best->method.c_str(),
          best->nested_rmse);
    }
  }
  if (a.max_rmse > 0) {
    log("greedy until the held-out RMSE is at most %.3f mm (at most %lld markers)", a.max_rmse,
        static_cast<long long>(a.max_count));
    const auto g = greedy->select_until(a.max_rmse, a.max_count);
    Row row = evaluate_row(d, "greedy", 0, g.markers);
    row.extra = {{"max_rmse_mm", a.max_rmse}, {"target_met", g.target_met}, {"cv_rmse_path_mm", g.cv_rmse},
                 {"symmetric", gopt.symmetric}, {"region_minimum_met", g.region_minimum_met}};
    if (!g.target_met)
      log("note: no greedy layout of at most %lld markers reaches %.3f mm", static_cast<long long>(a.max_count),
          a.max_rmse);
    rows.push_back(std::move(row));
  }

  // Table.
  std::printf("| method | K | RMSE linear (mm) | mean | p95 | max | RMSE influence (mm) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    char buf[64];
    if (r.method == "random") std::snprintf(buf, sizeof buf, "%.3f ± %.3f", r.linear.overall.rmse_mm, r.rmse_sd);
    else std::snprintf(buf, sizeof buf, "%.3f", r.linear.overall.rmse_mm);
    std::string label = r.method;
    if (r.requested == 0) label += " (RMSE <= " + std::to_string(a.max_rmse).substr(0, 5) + ")";
    else if (r.requested != Index(r.markers.size())) label += " (asked " + std::to_string(r.requested) + ")";
    std::printf("| %s | %zu | %s | %.3f | %.3f | %.3f | %.3f |\n", label.c_str(), r.markers.size(), buf,
                r.linear.overall.mean_mm, r.linear.overall.p95_mm, r.linear.overall.max_mm,
                r.influence.overall.rmse_mm);
  }

  bool any_nested = false;
  for (const Row& r : rows) any_nested = any_nested || r.nested_rmse >= 0;
  if (any_nested) {
    std::printf("\n| method | K | RMSE linear, layout chosen on all frames (mm) | RMSE linear, chosen inside each fold (mm) "
                "| RMSE influence, all frames (mm) | RMSE influence, inside each fold (mm) |\n");
    std::printf("|---|---:|---:|---:|---:|---:|\n");
    for (const Row& r : rows)
      if (r.nested_rmse >= 0)
        std::printf("| %s | %zu | %.3f | %.3f | %.3f | %.3f |\n", r.method.c_str(), r.markers.size(),
                    r.linear.overall.rmse_mm, r.nested_rmse, r.influence.overall.rmse_mm, r.nested_rmse_influence);
  }

  if (!a.json_out.empty()) {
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
        {"folds", a.folds},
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
                      "keeps their layout; the optimiser on the training frames' covariance; clusters for the "
                      "influence mapping, rmse_mm_influence_nested, from the training frames' correlation, or the seed "
                      "layout's own)"},
        {"recommended", "with --nested: per K, the method of lowest rmse_mm_nested (with --fixed/--forbidden: among "
                        "the methods that honour them, the optimiser alone)"}};
    json results = json::array();
    for (const Row& r : rows) {
      json names = json::array();
      for (Index s : r.markers) names.push_back(d.markers[std::size_t(s)]);
      json per_region = json::array();
      for (std::size_t g = 0; g < d.regions.size(); ++g)
        per_region.push_back({{"region", d.regions[g]},
                              {"rmse_mm", r.linear.per_region[g].rmse_mm},
                              {"rmse_mm_influence", r.influence.per_region[g].rmse_mm},
                              {"p95_mm", r.linear.per_region[g].p95_mm},
                              {"max_mm", r.linear.per_region[g].max_mm}});
      json row = {{"method", r.method},
                  {"count", Index(r.markers.size())},
                  {"requested", r.requested},
                  {"markers", names},
                  {"rmse_mm", r.linear.overall.rmse_mm},
                  {"rmse_mm_influence", r.influence.overall.rmse_mm},
                  {"mean_mm", r.linear.overall.mean_mm},
                  {"p95_mm", r.linear.overall.p95_mm},
                  {"max_mm", r.linear.overall.max_mm},
                  {"influence", stats_json(r.influence.overall)},
                  {"per_region", per_region}};
      for (const auto& item : r.extra.items()) row[item.key()] = item.value();
      results.push_back(std::move(row));
    }
    j["results"] = results;
    if (a.nested) j["recommended"] = recommended;
    write_output(log, a.json_out, j.dump(2) + "\n");
  }
  if (!a.svg_out.empty()) {
    std::vector<optimark::EvalSeries> series;
    for (const auto& method : methods) {
      optimark::EvalSeries s{method, {}};
      for (const Row& r : rows)
        if (r.method == method && r.requested > 0)
          // --nested plots the honest errors (the layout chosen inside each fold); random's bars
          // stay its plain spread (its nested layouts are its plain ones).
          s.points.push_back({double(r.markers.size()), a.nested ? r.nested_rmse : r.linear.overall.rmse_mm,
                              a.nested ? r.nested_rmse_influence : r.influence.overall.rmse_mm,
                              r.method == "random" ? r.rmse_sd : 0.0});
      if (!s.points.empty()) series.push_back(std::move(s));
    }
    optimark::EvalSvgOptions o;
    o.credit = in.credit + "; " + std::to_string(d.frame_count()) + " frames used, " + std::to_string(m) +
               " markers, " + std::to_string(a.folds) + "-block cross-validation (docs/evaluation.md)" +
               (a.nested ? "; every line: each fold's layout chosen on its training blocks alone (--nested)" : "");
    if (a.nested) {
      o.linear_label = "linear (nested)";
      o.influence_label = "influence (nested)";
    }
    write_output(log, a.svg_out, optimark::eval_svg(series, o));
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
  cmd->add_option("--counts", args->counts, "marker counts K (default 6,10,15,20)");
  cmd->add_option("--methods", args->methods,
                  "methods: seed,random,farthest,kmedoids,qr,greedy,optimized (default all)");
  cmd->add_option("--fixed", args->fixed,
                  "optimized: markers NAME,NAME,... that must be in the layout (they count toward K)");
  cmd->add_option("--forbidden", args->forbidden, "optimized: markers NAME,NAME,... that may not be chosen");
  cmd->add_flag("--symmetric-pairs", args->optimized_pairs,
                "optimized: choose left/right pairs together (default off; greedy's are on, see --no-symmetry)");
  cmd->add_flag("--region-minimum", args->optimized_region_minimum,
                "optimized: at least one marker per region when K allows (default off; greedy's is on)");
  cmd->add_option("--stride", args->stride, "use every N-th frame (default 5, as the layout)");
  cmd->add_option("--folds", args->folds, "contiguous cross-validation blocks (default 5)");
  cmd->add_option("--ridge", args->ridge, "relative ridge term of the linear map (default 1e-6)");
  cmd->add_option("--draws", args->draws, "random layouts per count (default 20)");
  cmd->add_option("--seed", args->seed, "seed of the first random draw (default 1; draw i uses seed + i)");
  cmd->add_option("--max-rmse-mm", args->max_rmse,
                  "also: the smallest greedy layout whose held-out RMSE is at most this (mm)");
  cmd->add_option("--max-count", args->max_count, "at most this many markers for --max-rmse-mm (default 60)");
  cmd->add_flag("--no-symmetry", args->no_symmetry, "greedy, optimized: do not choose left/right pairs together");
  cmd->add_flag("--no-region-minimum", args->no_region_minimum,
                "greedy, optimized: do not require a marker per region");
  cmd->add_flag("--nested", args->nested,
                "also the nested error of every method: the layout chosen again inside each fold on its training "
                "blocks alone (honest for a method that looks at the motion, greedy above all; costs folds x the "
                "selection time)");
  cmd->add_option("--credit", args->credit, "data credit line for the JSON and the picture (e.g. the data's licence)");
  cmd->add_option("--json", args->json_out, "write the evaluation (JSON) here");
  cmd->add_option("--svg", args->svg_out, "write the RMSE-versus-K plot (SVG) here");
  add_threads_option(cmd, args->threads);
  cmd->add_flag("--quiet,-q", args->quiet, "no progress messages on stderr");
  return {cmd, [args] { return run(*args); }};
}

}  // namespace optimark_cli
