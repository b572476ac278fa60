// The whole comparison `optimark evaluate` reports, as one library call: every method named,
// at every K, through the seam (compare/comparison.hpp), with the settings the report states
// (greedy's left/right pairs and region rule, random's draws, the constraints of the methods
// that honour them) and the recommendation per K. The CLI and the Python module both call it,
// so their rows are the same rows (io/evaluation_json.hpp writes them).
//
//   EvaluationData d = prepare_evaluation(capture, regions, protocol);
//   EvaluationRequest q;  q.methods = {"qr", "optimized"};  q.nested = true;
//   EvaluationRun run = evaluate_methods(capture, regions, d, q);
//   run.recommended[0].method;  // the best method at the first K, on the nested error
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../regions.hpp"
#include "../rig/mirror.hpp"
#include "../types.hpp"
#include "comparison.hpp"
#include "../select/constraints.hpp"
#include "../select/method.hpp"
#include "../select/methods.hpp"
#include "../select/optimizer.hpp"
#include "../eval/protocol.hpp"
#include "../select/registry.hpp"

namespace optimark {

/// What to compare (the options of `optimark evaluate`).
struct EvaluationRequest {
  /// Methods by registry name (method_names()), in report order. default = all of them.
  std::vector<std::string> methods = method_names();
  /// Marker counts K (each at most the evaluated markers). default = 6, 10, 15, 20.
  std::vector<Index> counts = {6, 10, 15, 20};
  /// Also the nested error (each fold's layout chosen on its training blocks alone).
  bool nested = false;
  /// random: draws per K; draw i uses seed + i.
  Index draws = 20;
  std::uint64_t seed = 1;
  /// greedy: left/right name pairs chosen together (when the capture has any), and at least
  /// one marker per region. default = both on.
  bool greedy_symmetric = true, greedy_region_minimum = true;
  /// For the methods that honour constraints (variance, optimized): fixed and forbidden
  /// markers by name; `constraints.symmetric` uses the capture's left/right pairs (set here);
  /// `constraints.one_per_region`. default = none of them (unlike greedy's rules: they cost
  /// 5-30 % of nested RMSE on AnimFace, docs/evaluation.md).
  SelectionConstraints constraints = [] {
    SelectionConstraints c;
    c.one_per_region = false;
    return c;
  }();
  /// Threads: the covariance kernel's team, the comparison's independent pieces of work
  /// (MethodComparison::threads) and optimized's inner folds (any count gives the same numbers).
  int threads = 1;
};

/// The comparison's rows, K-major (every method at the first K, then the next), the settings
/// and constraints they ran with, and, when nested, the best method per K.
struct EvaluationRun {
  std::vector<MethodRow> rows;
  MethodSettings settings;
  SelectionConstraints constraints;
  bool constrained = false;  // fixed or forbidden markers or a spacing given: recommended among the honouring methods
  std::vector<Recommendation> recommended;
};

/// Refuses a request before any work: unknown methods ("select.unknown_method"), no method or
/// count ("evaluate.request"), a count above the evaluated markers ("evaluate.count"), fewer
/// than one draw ("evaluate.draws"), fixed/forbidden markers without a method that honours
/// them ("evaluate.constraints"), contradictory constraints (the optimiser's refusals). `run`
/// comes from evaluation_setup: its constraints and settings are the ones checked.
inline void check_request(const EvaluationData& d, const EvaluationRequest& q, const EvaluationRun& run) {
  if (q.methods.empty()) throw invalid_input("evaluate.request", "the request names no method");
  for (const auto& m : q.methods)
    if (std::find(method_names().begin(), method_names().end(), m) == method_names().end()) make_method(m);
  if (q.counts.empty()) throw invalid_input("evaluate.request", "the request names no marker count");
  for (Index k : q.counts)
    if (k < 1 || k > d.marker_count())
      throw invalid_input("evaluate.count", "count " + std::to_string(k) + " is outside 1.." +
                                                std::to_string(d.marker_count()) + " (the evaluated markers)");
  if (q.draws < 1) throw invalid_input("evaluate.draws", "random needs at least 1 draw, got " + std::to_string(q.draws));
  const auto has = [&](const char* name) { return std::find(q.methods.begin(), q.methods.end(), name) != q.methods.end(); };
  if (run.constrained && !has("optimized") && !has("variance"))
    throw invalid_input("evaluate.constraints", "fixed and forbidden markers and a minimum spacing apply to the methods "
                                                "that honour them (optimized, variance); name one of them");
  if (has("optimized") || has("variance")) ConditionalVarianceSelector check(d, run.constraints, run.settings.variance);
}

/// The settings of the registry's methods for `capture` (prepared as `d`): the seed method's
/// capture and regions, greedy's pairs among the evaluated markers (find_side_pairs) and rules.
inline MethodSettings evaluation_settings(const Capture& capture, const RegionMap& regions, const EvaluationData& d,
                                          const EvaluationRequest& q) {
  MethodSettings s;
  s.capture = &capture;
  s.regions = regions;
  s.threads = q.threads;
  s.greedy.region_minimum = q.greedy_region_minimum;
  for (const auto& p : find_side_pairs(capture)) {
    const Index l = d.find(capture.marker_names[std::size_t(p.left)]);
    const Index r = d.find(capture.marker_names[std::size_t(p.right)]);
    if (l >= 0 && r >= 0) s.greedy.pairs.emplace_back(l, r);
  }
  s.greedy.symmetric = q.greedy_symmetric && !s.greedy.pairs.empty();
  return s;
}

/// The run's settings (evaluation_settings) and constraints (q's, with the capture's pairs),
/// no rows yet.
inline EvaluationRun evaluation_setup(const Capture& capture, const RegionMap& regions, const EvaluationData& d,
                                      const EvaluationRequest& q) {
  EvaluationRun run;
  run.settings = evaluation_settings(capture, regions, d, q);
  run.constraints = q.constraints;
  run.constraints.pairs = run.settings.greedy.pairs;
  run.constraints.symmetric = q.constraints.symmetric && !run.settings.greedy.pairs.empty();
  run.constrained = !run.constraints.fixed_names.empty() || !run.constraints.forbidden_names.empty() ||
                    run.constraints.min_spacing_mm > 0;
  return run;
}

/// The methods behind the name `name` of `q`: random's `q.draws` draws (seed + i), else the
/// registry's one method with run.settings.
inline std::vector<std::unique_ptr<LayoutMethod>> request_methods(const std::string& name, const EvaluationRun& run,
                                                                  const EvaluationRequest& q) {
  std::vector<std::unique_ptr<LayoutMethod>> out;
  if (name == "random")
    for (Index i = 0; i < q.draws; ++i) out.push_back(std::make_unique<RandomMethod>(q.seed + std::uint64_t(i)));
  else
    out.push_back(make_method(name, run.settings));
  return out;
}

/// The constraints `method` runs with: the run's when it honours them, else none.
inline SelectionConstraints method_constraints(const LayoutMethod& method, const EvaluationRun& run) {
  return method.honours_constraints() ? run.constraints : SelectionConstraints{};
}

/// Rows K-major (every method at the first K, then the next) and the recommendation: the last
/// step of run_evaluation, once every method's rows are in run.rows in request order.
inline void finish_evaluation(EvaluationRun& run, const EvaluationRequest& q) {
  std::stable_sort(run.rows.begin(), run.rows.end(), [&](const MethodRow& x, const MethodRow& y) {
    return std::find(q.counts.begin(), q.counts.end(), x.requested) <
           std::find(q.counts.begin(), q.counts.end(), y.requested);
  });
  run.recommended = recommend(run.rows, run.constrained);
}

/// Fills `run` (from evaluation_setup on `d`) with every method of `q` at every K, K-major,
/// and the recommendation; refuses a bad request first (check_request). `progress` gets a
/// line before each piece of work (default none). A distributed run does the same work in
/// pieces: per method of request_methods(), MethodComparison::choose_on() for every choice,
/// rows() of them (random: mean_rows() of the draws' rows), then finish_evaluation().
inline void run_evaluation(EvaluationRun& run, const EvaluationData& d, const EvaluationRequest& q,
                           const std::function<void(const std::string&)>& progress = {}) {
  check_request(d, q, run);
  MethodComparison cmp(d, q.nested);
  cmp.progress = progress;
  cmp.threads = q.threads;
  std::string counts;
  for (Index k : q.counts) counts += (counts.empty() ? "" : ",") + std::to_string(k);
  for (const auto& name : q.methods) {
    if (progress) progress(name + " at K = " + counts);
    const std::vector<std::unique_ptr<LayoutMethod>> methods = request_methods(name, run, q);
    // Each random draw is a method of its own, the rows their means.
    const std::vector<MethodRow> got = name == "random"
                                           ? cmp.run_draws(methods, q.counts)
                                           : cmp.run(*methods.front(), q.counts, method_constraints(*methods.front(), run));
    run.rows.insert(run.rows.end(), got.begin(), got.end());
  }
  finish_evaluation(run, q);
}

/// Every method of `q` at every K on `d` (prepared from `capture` with `regions`, which must
/// outlive the call): evaluation_setup, then run_evaluation.
inline EvaluationRun evaluate_methods(const Capture& capture, const RegionMap& regions, const EvaluationData& d,
                                      const EvaluationRequest& q,
                                      const std::function<void(const std::string&)>& progress = {}) {
  EvaluationRun run = evaluation_setup(capture, regions, d, q);
  run_evaluation(run, d, q, progress);
  return run;
}

}  // namespace optimark
