// Beyond the paper: a layout chosen to minimise the held-out reconstruction error directly.
// Greedy forward selection on the cross-validated error of the linear map (eval/gram_cv.hpp,
// protocol step 4b, computed from per-block Gram matrices: linear_cv_sse).
//
// Units: a marker, or with symmetry a left/right pair (both or neither; rig/mirror.hpp's name
// pairs), each step adds the unit that lowers the error most (ties: the earlier unit; units are
// the pairs in pair order, then the unpaired markers in evaluation order).
//
// select(K): exactly K markers when the units allow (a pair never overshoots K; if only pairs
// are left and one slot remains, the result has K - 1). Region minimum (default on): at least
// one marker per region; a step only takes a unit after which the remaining budget can still
// cover every uncovered region (each region's cheapest unit). When K is too small to cover
// every region, the minimum is dropped for that K (GreedyResult::region_minimum_met = false).
// The unconstrained greedy path is computed once and shared by every K: its steps are reused
// while they satisfy the constraints.
//
// select_until(max_rmse): the smallest greedy layout (the unconstrained path's shortest prefix)
// whose cross-validated RMSE is at most max_rmse, then, if a region has no marker, the best
// unit of an uncovered region is added until every region has one. Stops at max_count markers
// (target_met = false when the target was not reached).
//
// nested_greedy(K) / NestedGreedy::select(K): the honest error of the procedure -- selection
// repeated inside every fold on the training blocks only (GreedySelector on without_block
// grams), tested on the held-out block.
//
// Speed: the criterion is GramCvCriterion, linear_cv_sse (gram_cv.hpp) rewritten so that a
// candidate layout of p = 3K coordinates costs O(p^3) per fold instead of O(p^2 q) (q = 3M): the
// products of the training covariance with itself and with the test Gram are formed once per
// fold (O(q^3), 4 [q, q] matrices held per fold). Same formula, same ridge; the two agree to
// rounding (tests/eval/optimizer.cpp), so a pick can differ from linear_cv_sse's only on a
// near-tie.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "gram_cv.hpp"
#include "nested.hpp"
#include "protocol.hpp"
#include "units.hpp"
#include "../types.hpp"

namespace optimark {

/// linear_cv_sse(grams, selected) in O(folds p^3) per layout after an O(folds q^3) set-up (see
/// the top). Per fold b, with C the training covariance Gram (centred, [q, q]), m the training
/// mean, T, t the test block's Gram and sum, A the layout's coordinates, Ai = (C_AA + lambda I)^-1
/// and M = Ai (C C)_AA Ai, the squared error of linear_fold_sse expands to
///   tr T - 2 (m.t - (Ai m_A).(C t)_A) - 2 sum(Ai o (C T)_AA) + n_t |c|^2
///   + 2 (t_A.(Ai (C m)_A) - t_A.(M m_A)) + sum(T_AA o M),
///   |c|^2 = |m|^2 - 2 (Ai m_A).(C m)_A + m_A.(M m_A),
/// c the intercept, o the elementwise product.
class GramCvCriterion {
 public:
  explicit GramCvCriterion(const FoldGrams& g) : ridge_(g.ridge) {
    for (std::size_t b = 0; b < g.gram.size(); ++b) {
      Fold f;
      f.n = double(g.total_count - g.count[b]);
      f.nt = double(g.count[b]);
      f.m = (g.total_sum - g.sum[b]) / f.n;
      f.c = g.total_gram - g.gram[b];
      f.c.noalias() -= f.n * f.m * f.m.transpose();
      f.cc.noalias() = f.c * f.c;
      f.ct.noalias() = f.c * g.gram[b];
      f.t = g.gram[b];
      f.ts = g.sum[b];
      f.cm.noalias() = f.c * f.m;
      f.cts.noalias() = f.c * f.ts;
      f.trace_t = f.t.trace();
      f.m_ts = f.m.dot(f.ts);
      f.m_m = f.m.squaredNorm();
      folds_.push_back(std::move(f));
    }
  }

  /// Sum over the folds of the held-out squared 3D errors (mm^2), as linear_cv_sse.
  double sse(const std::vector<Index>& selected) const {
    std::vector<Index> cols;
    for (Index k : selected)
      for (Index a = 0; a < 3; ++a) cols.push_back(3 * k + a);
    const Index p = Index(cols.size());
    double total = 0;
    for (const Fold& f : folds_) {
      Eigen::MatrixXd cxx = f.c(cols, cols);
      const double tr = cxx.trace();
      cxx.diagonal().array() += ridge_ * (tr > 0 ? tr / double(p) : 1.0);
      const Eigen::MatrixXd ai = cxx.ldlt().solve(Eigen::MatrixXd::Identity(p, p));
      const Eigen::MatrixXd mm = ai * Eigen::MatrixXd(f.cc(cols, cols)) * ai;
      const Eigen::VectorXd ma = f.m(cols), ta = f.ts(cols), cma = f.cm(cols), ctsa = f.cts(cols);
      const Eigen::VectorXd u = ai * ma, mmx = mm * ma;
      const double c_ts = f.m_ts - u.dot(ctsa);
      const double c2 = f.m_m - 2 * u.dot(cma) + ma.dot(mmx);
      const double t2 = ai.cwiseProduct(Eigen::MatrixXd(f.ct(cols, cols))).sum();
      const double t4 = ta.dot(ai * cma) - ta.dot(mmx);
      const double t5 = Eigen::MatrixXd(f.t(cols, cols)).cwiseProduct(mm).sum();
      total += std::max(f.trace_t - 2 * c_ts - 2 * t2 + f.nt * c2 + 2 * t4 + t5, 0.0);
    }
    return total;
  }

 private:
  struct Fold {
    Eigen::MatrixXd c, cc, ct, t;  // [q, q]: C, C C, C T, T
    Eigen::VectorXd m, ts, cm, cts;  // [q]: m, t, C m, C t
    double n = 0, nt = 0, trace_t = 0, m_ts = 0, m_m = 0;
  };
  double ridge_ = 0;
  std::vector<Fold> folds_;
};

struct GreedyOptions {
  /// Left/right pairs as indices into EvaluationData::markers; with `symmetric` a pair is
  /// one unit. default = none.
  std::vector<std::pair<Index, Index>> pairs;
  bool symmetric = false;
  /// At least one marker per region when K allows. default = true.
  bool region_minimum = true;
};

struct GreedyResult {
  std::vector<Index> markers;   // indices into EvaluationData::markers, in selection order
  std::vector<double> cv_rmse;  // cross-validated RMSE (mm) after each unit
  bool region_minimum_met = true;
  bool target_met = true;       // select_until only
};

class GreedySelector {
 public:
  explicit GreedySelector(const EvaluationData& data, GreedyOptions options = {})
      : GreedySelector(data, fold_grams(data), std::move(options)) {}

  /// Selection on the blocks of `grams` only (e.g. without_block(fold_grams(data), b): the
  /// training blocks of fold b, for a nested evaluation).
  GreedySelector(const EvaluationData& data, FoldGrams grams, GreedyOptions options)
      : data_(data), options_(std::move(options)), grams_(std::move(grams)), criterion_(grams_) {
    const Index m = data.marker_count();
    units_ = selection_units(m, options_.pairs, options_.symmetric);
    cheapest_.assign(data.regions.size(), std::numeric_limits<Index>::max());
    for (const auto& u : units_)
      for (Index j : u) {
        auto& c = cheapest_[std::size_t(data.region[std::size_t(j)])];
        c = std::min(c, Index(u.size()));
      }
  }

  const GreedyOptions& options() const { return options_; }
  const EvaluationData& data() const { return data_; }

  /// Cross-validated RMSE (mm) of the linear map on `selected`, over the selector's blocks.
  double cv_rmse(const std::vector<Index>& selected) const {
    return std::sqrt(criterion_.sse(selected) / double(grams_.total_count * data_.marker_count()));
  }

  /// K markers (see the top of this header).
  GreedyResult select(Index k) {
    if (k < 1 || k > data_.marker_count())
      throw invalid_input("select.count", "greedy selection: marker count " + std::to_string(k) + " outside [1, " +
                                              std::to_string(data_.marker_count()) + "]");
    GreedyResult r;
    std::vector<bool> taken(units_.size(), false);
    bool minimum = options_.region_minimum && cover_cost(r.markers) <= k;
    r.region_minimum_met = minimum || !options_.region_minimum;
    bool on_path = true;
    for (std::size_t step = 0; Index(r.markers.size()) < k; ++step) {
      const Index remaining = k - Index(r.markers.size());
      const auto allowed = [&](std::size_t u) {
        if (taken[u] || Index(units_[u].size()) > remaining) return false;
        if (!minimum) return true;
        std::vector<Index> after = r.markers;
        after.insert(after.end(), units_[u].begin(), units_[u].end());
        return cover_cost(after) <= remaining - Index(units_[u].size());
      };
      std::size_t unit = units_.size();
      double rmse = 0;
      if (on_path) {
        extend_path(step);
        if (step < path_.size() && allowed(path_[step].first)) {
          unit = path_[step].first;
          rmse = path_[step].second;
        } else {
          on_path = false;
        }
      }
      if (unit == units_.size()) {
        const auto best = best_unit(r.markers, allowed);
        unit = best.first;
        rmse = best.second;
      }
      if (unit == units_.size()) break;  // nothing fits the budget (only pairs left)
      taken[unit] = true;
      r.markers.insert(r.markers.end(), units_[unit].begin(), units_[unit].end());
      r.cv_rmse.push_back(rmse);
    }
    return r;
  }

  /// The smallest greedy layout with cross-validated RMSE <= max_rmse_mm (see the top).
  GreedyResult select_until(double max_rmse_mm, Index max_count) {
    if (!(max_rmse_mm > 0) || !std::isfinite(max_rmse_mm))
      throw invalid_input("select.max_rmse", "the error target must be a positive number of mm, got " +
                                                 std::to_string(max_rmse_mm));
    max_count = std::min(max_count, data_.marker_count());
    GreedyResult r;
    std::vector<bool> taken(units_.size(), false);
    r.target_met = false;
    for (std::size_t step = 0;; ++step) {
      extend_path(step);
      if (step >= path_.size()) break;
      const std::size_t u = path_[step].first;
      if (Index(r.markers.size() + units_[u].size()) > max_count) break;
      taken[u] = true;
      r.markers.insert(r.markers.end(), units_[u].begin(), units_[u].end());
      r.cv_rmse.push_back(path_[step].second);
      if (path_[step].second <= max_rmse_mm) {
        r.target_met = true;
        break;
      }
    }
    if (options_.region_minimum) {
      while (cover_cost(r.markers) > 0) {
        const auto allowed = [&](std::size_t u) {
          if (taken[u] || Index(r.markers.size() + units_[u].size()) > max_count) return false;
          for (Index j : units_[u])
            if (!covered(r.markers, data_.region[std::size_t(j)])) return true;
          return false;
        };
        const auto best = best_unit(r.markers, allowed);
        if (best.first == units_.size()) break;
        taken[best.first] = true;
        r.markers.insert(r.markers.end(), units_[best.first].begin(), units_[best.first].end());
        r.cv_rmse.push_back(best.second);
      }
      r.region_minimum_met = cover_cost(r.markers) == 0;
    }
    return r;
  }

 private:
  bool covered(const std::vector<Index>& sel, Index region) const {
    for (Index j : sel)
      if (data_.region[std::size_t(j)] == region) return true;
    return false;
  }
  /// Slots needed to give every uncovered region a marker (each region's cheapest unit).
  Index cover_cost(const std::vector<Index>& sel) const {
    Index cost = 0;
    for (std::size_t g = 0; g < data_.regions.size(); ++g)
      if (!covered(sel, Index(g)) && cheapest_[g] != std::numeric_limits<Index>::max()) cost += cheapest_[g];
    return cost;
  }
  template <typename Allowed>
  std::pair<std::size_t, double> best_unit(const std::vector<Index>& sel, Allowed allowed) const {
    std::size_t best = units_.size();
    double best_sse = std::numeric_limits<double>::infinity();
    std::vector<Index> trial;
    for (std::size_t u = 0; u < units_.size(); ++u) {
      if (!allowed(u)) continue;
      trial = sel;
      trial.insert(trial.end(), units_[u].begin(), units_[u].end());
      const double sse = criterion_.sse(trial);
      if (sse < best_sse) {
        best_sse = sse;
        best = u;
      }
    }
    return {best, std::sqrt(best_sse / double(grams_.total_count * data_.marker_count()))};
  }
  /// Computes the unconstrained path up to step `step` (inclusive) when possible.
  void extend_path(std::size_t step) {
    while (path_.size() <= step) {
      std::vector<Index> sel;
      std::vector<bool> taken(units_.size(), false);
      for (const auto& s : path_) {
        taken[s.first] = true;
        sel.insert(sel.end(), units_[s.first].begin(), units_[s.first].end());
      }
      const auto best = best_unit(sel, [&](std::size_t u) { return !taken[u]; });
      if (best.first == units_.size()) return;
      path_.push_back(best);
    }
  }

  const EvaluationData& data_;
  GreedyOptions options_;
  FoldGrams grams_;
  GramCvCriterion criterion_;  // after grams_: built from it
  std::vector<std::vector<Index>> units_;
  std::vector<Index> cheapest_;                      // per region: its cheapest unit's size
  std::vector<std::pair<std::size_t, double>> path_;  // the unconstrained path: unit, CV RMSE
};

/// Greedy selection evaluated with the selection inside the cross-validation: for each block b,
/// the layout is chosen on the other blocks alone (their own inner cross-validation), the
/// linear map fitted on them, and the error measured on b. So the test frames never choose the
/// markers, unlike GreedySelector::cv_rmse of a layout chosen on every block (which is the
/// error greedy minimised, hence optimistic).
using NestedGreedyResult = NestedEvaluation;

/// One inner GreedySelector per block, kept so that several K share each fold's greedy path
/// (as GreedySelector shares its own across K).
class NestedGreedy {
 public:
  explicit NestedGreedy(const EvaluationData& data, const GreedyOptions& options = {})
      : data_(data), all_(fold_grams(data)) {
    for (std::size_t b = 0; b < all_.gram.size(); ++b) inner_.emplace_back(data, without_block(all_, b), options);
  }

  NestedGreedyResult select(Index k) {
    return nested_linear(data_, [&](Index b) { return inner_[std::size_t(b)].select(k).markers; }, &all_);
  }

 private:
  const EvaluationData& data_;
  FoldGrams all_;
  std::vector<GreedySelector> inner_;
};

inline NestedGreedyResult nested_greedy(const EvaluationData& data, Index k, const GreedyOptions& options = {}) {
  return NestedGreedy(data, options).select(k);
}

}  // namespace optimark
