// Methods compared on one capture, through the seam (select/method.hpp): what `optimark
// evaluate` reports, as library calls.
//
//   MethodComparison cmp(data, /*nested=*/true);
//   std::vector<MethodRow> rows = cmp.run(QrMethod(), {6, 10, 15, 20});
//
// For every K a row holds the layout chosen on all kept frames and its errors (linear and
// influence mapping, eval/linear_map.hpp and eval/influence_error.hpp: only the map is held
// out), and with `nested` the errors of the layouts chosen again inside each fold on its
// training blocks alone (eval/nested.hpp: the honest numbers, the ones a recommendation is
// made on). run_draws() averages a method's seeded draws (random): every statistic of the row,
// per region too, is the mean over the draws; the spread of the RMSEs is their standard
// deviation; the layout shown is the first draw's.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../support/parallel.hpp"
#include "../types.hpp"
#include "../select/constraints.hpp"
#include "../eval/fold_error.hpp"
#include "../eval/gram_cv.hpp"
#include "../eval/influence_error.hpp"
#include "../eval/linear_map.hpp"
#include "../select/method.hpp"
#include "../eval/nested.hpp"
#include "../eval/protocol.hpp"
#include "../eval/statistics.hpp"

namespace optimark {

/// One method at one K.
struct MethodRow {
  std::string method;
  Index requested = 0;             // K asked for (the layout may differ: seed's closest count, pairs)
  ClusteredLayout layout;          // chosen on all kept frames (run_draws: the first draw's)
  ReconstructionReport linear;     // protocol 4b, the layout above
  ReconstructionReport influence;  // protocol 4a, its clusters
  bool honours_constraints = false;
  // run_draws: the number of draws and the standard deviation of the RMSEs over them.
  Index draws = 1;
  double rmse_sd = 0, rmse_influence_sd = 0;
  std::vector<double> rmse_draws;  // each draw's linear RMSE (mm)
  // nested (-1 when not asked): each fold's layout chosen without its block.
  double nested_rmse = -1, nested_rmse_influence = -1;
  std::vector<std::vector<Index>> nested_layouts;  // per block (run_draws: the first draw's)
  std::vector<std::vector<Index>> nested_owners;   // per block: those layouts' clusters (as ClusteredLayout::owner)
  std::vector<double> nested_block_rmse;           // per block, mm (run_draws: the mean over the draws)
};

/// Statistics averaged field by field (samples: the first's).
inline ErrorStats mean_stats(const std::vector<ErrorStats>& s) {
  ErrorStats m;
  if (s.empty()) return m;
  for (const ErrorStats& e : s) {
    m.rmse_mm += e.rmse_mm;
    m.mean_mm += e.mean_mm;
    m.p95_mm += e.p95_mm;
    m.max_mm += e.max_mm;
  }
  const double n = double(s.size());
  m.rmse_mm /= n;
  m.mean_mm /= n;
  m.p95_mm /= n;
  m.max_mm /= n;
  m.samples = s.front().samples;
  return m;
}

/// Sample standard deviation (0 for fewer than 2 values).
inline double sample_sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double mean = 0;
  for (double x : v) mean += x;
  mean /= double(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / double(v.size() - 1));
}

/// The row of the draws' means (see the top); draws of one method at one K.
inline MethodRow mean_of_draws(const std::vector<MethodRow>& draws) {
  if (draws.empty()) throw invalid_input("evaluate.draws", "averaging needs at least one draw");
  MethodRow r = draws.front();
  r.draws = Index(draws.size());
  const auto average = [&](auto get) {
    std::vector<ErrorStats> s;
    for (const MethodRow& d : draws) s.push_back(get(d));
    return mean_stats(s);
  };
  r.linear.overall = average([](const MethodRow& d) { return d.linear.overall; });
  r.influence.overall = average([](const MethodRow& d) { return d.influence.overall; });
  for (std::size_t g = 0; g < r.linear.per_region.size(); ++g) {
    r.linear.per_region[g] = average([g](const MethodRow& d) { return d.linear.per_region[g]; });
    r.influence.per_region[g] = average([g](const MethodRow& d) { return d.influence.per_region[g]; });
  }
  std::vector<double> lin, inf, nl, ni;
  for (const MethodRow& d : draws) {
    lin.push_back(d.linear.overall.rmse_mm);
    inf.push_back(d.influence.overall.rmse_mm);
    nl.push_back(d.nested_rmse);
    ni.push_back(d.nested_rmse_influence);
  }
  r.rmse_draws = lin;
  r.rmse_sd = sample_sd(lin);
  r.rmse_influence_sd = sample_sd(inf);
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
  };
  if (r.nested_rmse >= 0) {
    r.nested_rmse = mean(nl);
    r.nested_rmse_influence = mean(ni);
    for (std::size_t b = 0; b < r.nested_block_rmse.size(); ++b) {
      std::vector<double> v;
      for (const MethodRow& d : draws) v.push_back(d.nested_block_rmse[b]);
      r.nested_block_rmse[b] = mean(v);
    }
  }
  return r;
}

class MethodComparison {
 public:
  /// `data` must outlive the comparison. With `nested`, each fold's training data is prepared
  /// once here and shared by every method.
  MethodComparison(const EvaluationData& data, bool nested) : data_(data), nested_(nested) {
    influence_.radius_mm = evaluation_influence_radius(data_);  // the default, once for every layout
    if (nested_) {
      grams_ = std::make_unique<FoldErrors>(data_);
      for (Index b = 0; b < data_.protocol.folds; ++b) train_.push_back(training_data(data_, b));
    }
  }

  const EvaluationData& data() const { return data_; }
  bool nested() const { return nested_; }
  const std::vector<EvaluationData>& training() const { return train_; }

  /// Called with a line of progress before each piece of work (e.g. the CLI's stderr), one call
  /// at a time; with threads > 1 the pieces run (and report) in whichever order the threads take
  /// them. default = none.
  std::function<void(const std::string&)> progress;
  /// Threads for the pieces of work that are independent (parallel.hpp): the choices on all kept
  /// frames and on each fold's training frames, the rows of each K, the draws of run_draws. Any
  /// count gives the same rows, bit for bit. default = 1.
  int threads = 1;

  /// One row per K of `counts`, in order (see the top). Refuses constraints the method cannot
  /// honour (check_constraints). The same as rows() of choose_on() for every choice, which is
  /// how a distributed run (python/optimark/archive.py) splits the work.
  std::vector<MethodRow> run(const LayoutMethod& method, const std::vector<Index>& counts,
                             const SelectionConstraints& constraints = {}) const {
    check_constraints(method, constraints);
    std::vector<std::vector<ClusteredLayout>> chosen(static_cast<std::size_t>(choices()));
    parallel_for(choices(), threads, [&](Index t) { chosen[std::size_t(t)] = choose_on(method, t, counts, constraints); });
    return rows(method, counts, chosen);
  }

  /// The choices a row needs: 1 (on all kept frames), and with `nested` one per block.
  Index choices() const { return 1 + (nested_ ? data_.protocol.folds : 0); }

  /// Choice `t` of `method` at every K of `counts`: t = 0 on all kept frames, t = 1 + b without
  /// block b (nested). Each layout checked (check_layout).
  std::vector<ClusteredLayout> choose_on(const LayoutMethod& method, Index t, const std::vector<Index>& counts,
                                         const SelectionConstraints& constraints = {}) const {
    if (t < 0 || t >= choices())
      throw invalid_input("evaluate.choice", "choice " + std::to_string(t) + " is outside 0.." +
                                                 std::to_string(choices() - 1));
    say(method.name() + (t == 0 ? ": choosing on all kept frames"
                                : ": choosing without block " + std::to_string(t) + " of " +
                                      std::to_string(choices() - 1)));
    return choose(method, t == 0 ? data_ : train_[std::size_t(t - 1)], counts, constraints);
  }

  /// The rows of `method` at `counts` from its choices, chosen[t][i] = choose_on(method, t,
  /// counts)[i] for every t < choices().
  std::vector<MethodRow> rows(const LayoutMethod& method, const std::vector<Index>& counts,
                              const std::vector<std::vector<ClusteredLayout>>& chosen) const {
    if (Index(chosen.size()) != choices())
      throw invalid_input("evaluate.choice", std::to_string(chosen.size()) + " choices given, " +
                                                 std::to_string(choices()) + " needed");
    for (const auto& c : chosen)
      if (c.size() != counts.size())
        throw invalid_input("evaluate.choice", "a choice holds " + std::to_string(c.size()) + " layouts for " +
                                                   std::to_string(counts.size()) + " counts");
    std::vector<MethodRow> rows(counts.size());
    parallel_for(Index(counts.size()), threads, [&](Index k) {
      const std::size_t i = std::size_t(k);
      MethodRow& r = rows[i];
      r.method = method.name();
      r.requested = counts[i];
      r.honours_constraints = method.honours_constraints();
      r.layout = chosen[0][i];
      r.linear = evaluate_linear(data_, r.layout.selected);
      r.influence = evaluate_weights(data_, r.layout.selected,
                                     evaluation_influence(data_, r.layout.selected, r.layout.owner, influence_));
      if (!nested_) return;
      const NestedEvaluation lin =
          nested_linear(data_, [&](Index b) { return chosen[std::size_t(1 + b)][i].selected; }, grams_.get());
      r.nested_rmse = lin.rmse;
      r.nested_layouts = lin.layouts;
      r.nested_block_rmse = lin.block_rmse;
      r.nested_rmse_influence =
          nested_influence(data_, [&](Index b) { return chosen[std::size_t(1 + b)][i]; }, influence_).rmse;
      for (Index b = 0; b < data_.protocol.folds; ++b) r.nested_owners.push_back(chosen[std::size_t(1 + b)][i].owner);
    });
    return rows;
  }

  /// One row per K, each the mean over `draws` (methods of one name, e.g. RandomMethod(seed + i)).
  std::vector<MethodRow> run_draws(const std::vector<std::unique_ptr<LayoutMethod>>& draws,
                                   const std::vector<Index>& counts, const SelectionConstraints& constraints = {}) const {
    if (draws.empty()) throw invalid_input("evaluate.draws", "averaging needs at least one draw");
    std::vector<std::vector<MethodRow>> per_draw(draws.size());  // each draw's run() runs serially inside
    parallel_for(Index(draws.size()), threads,
                 [&](Index d) { per_draw[std::size_t(d)] = run(*draws[std::size_t(d)], counts, constraints); });
    return mean_rows(per_draw);
  }

  /// The rows of draws' rows per_draw[d][i] (draw d at the i-th K): per K, mean_of_draws.
  static std::vector<MethodRow> mean_rows(const std::vector<std::vector<MethodRow>>& per_draw) {
    if (per_draw.empty()) throw invalid_input("evaluate.draws", "averaging needs at least one draw");
    std::vector<std::vector<MethodRow>> per_k(per_draw.front().size());
    for (const auto& rows : per_draw)
      for (std::size_t i = 0; i < per_k.size(); ++i) per_k[i].push_back(rows.at(i));
    std::vector<MethodRow> out;
    for (const auto& rows : per_k) out.push_back(mean_of_draws(rows));
    return out;
  }

 private:
  std::vector<ClusteredLayout> choose(const LayoutMethod& method, const EvaluationData& d,
                                      const std::vector<Index>& counts, const SelectionConstraints& c) const {
    std::vector<ClusteredLayout> out = method.prepare(d, c)->choose_all(counts);
    if (out.size() != counts.size())
      throw invalid_input("select.contract", "method '" + method.name() + "' returned " + std::to_string(out.size()) +
                                                 " layouts for " + std::to_string(counts.size()) + " counts");
    for (std::size_t i = 0; i < counts.size(); ++i) check_layout(method, d, counts[i], out[i]);
    return out;
  }
  void say(const std::string& s) const {
    if (!progress) return;
    const std::lock_guard<std::mutex> lock(say_);
    progress(s);
  }

  const EvaluationData& data_;
  bool nested_;
  std::unique_ptr<FoldErrors> grams_;  // nested only
  std::vector<EvaluationData> train_;
  InfluenceParameters influence_;  // the evaluation's default radius
  mutable std::mutex say_;         // one progress line at a time
};

/// The best method at one K on the nested linear error.
struct Recommendation {
  Index k = 0;
  std::string method;
  double rmse_mm_nested = 0;
};

/// Per K of `rows` (in first-seen order): the row of least nested RMSE (ties: the earlier row);
/// with `constrained`, among the rows of methods that honour constraints. Rows without a
/// nested error are skipped.
inline std::vector<Recommendation> recommend(const std::vector<MethodRow>& rows, bool constrained) {
  std::vector<Recommendation> out;
  std::vector<Index> ks;
  for (const MethodRow& r : rows)
    if (std::find(ks.begin(), ks.end(), r.requested) == ks.end()) ks.push_back(r.requested);
  for (Index k : ks) {
    const MethodRow* best = nullptr;
    for (const MethodRow& r : rows)
      if (r.requested == k && r.nested_rmse >= 0 && (!constrained || r.honours_constraints) &&
          (!best || r.nested_rmse < best->nested_rmse))
        best = &r;
    if (best) out.push_back({k, best->method, best->nested_rmse});
  }
  return out;
}

/// The smallest layout of `method` whose nested linear RMSE is at most `max_rmse_mm`, among
/// K = 1..max_count: the search result and every K it tried with its nested RMSE.
struct TargetedLayout {
  bool met = false;  // some K <= max_count meets the target (else: the row of max_count)
  MethodRow row;
  std::vector<std::pair<Index, double>> tried;  // K, nested RMSE (mm), in the order tried
};

/// Bisection on K over [1, max_count] for the least K with nested RMSE <= max_rmse_mm. It
/// assumes the nested error falls with K, which more markers make true on average but not at
/// every step: the K returned meets the target and K - 1 (when tried) does not, but a smaller
/// K elsewhere might. `cmp` must be nested (the target is judged on the honest error).
inline TargetedLayout smallest_layout(const MethodComparison& cmp, const LayoutMethod& method, double max_rmse_mm,
                                      Index max_count, const SelectionConstraints& constraints = {}) {
  if (!(max_rmse_mm > 0) || !std::isfinite(max_rmse_mm))
    throw invalid_input("select.max_rmse", "the error target must be a positive number of mm, got " +
                                               std::to_string(max_rmse_mm));
  if (!cmp.nested())
    throw invalid_input("select.max_rmse", "the error target is judged on the nested error: the comparison must be nested");
  max_count = std::min(max_count, cmp.data().marker_count());
  if (max_count < 1) throw invalid_input("select.max_rmse", "the largest layout allowed must hold at least one marker");
  TargetedLayout t;
  const auto at = [&](Index k) {
    MethodRow r = cmp.run(method, {k}, constraints).front();
    t.tried.emplace_back(k, r.nested_rmse);
    return r;
  };
  MethodRow hi = at(max_count);
  if (hi.nested_rmse > max_rmse_mm) {
    t.row = std::move(hi);
    return t;
  }
  Index lo_k = 0, hi_k = max_count;  // e(lo_k) > target (or lo_k = 0), e(hi_k) <= target
  while (hi_k - lo_k > 1) {
    const Index mid = lo_k + (hi_k - lo_k) / 2;
    MethodRow r = at(mid);
    if (r.nested_rmse <= max_rmse_mm) {
      hi_k = mid;
      hi = std::move(r);
    } else {
      lo_k = mid;
    }
  }
  t.met = true;
  t.row = std::move(hi);
  return t;
}

}  // namespace optimark
