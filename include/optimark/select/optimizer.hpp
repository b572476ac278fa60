// Beyond the paper: the layout optimiser. K markers chosen so that the motion of every marker
// is best predicted from them, under the constraints users have (fixed markers, forbidden
// markers, per-region minimum counts, left/right pairs).
//
// Criterion: the total conditional variance of all markers given the chosen ones, the
// Gaussian-process sensor-placement criterion (A. Krause, A. Singh, C. Guestrin, "Near-optimal
// sensor placements in Gaussian processes", JMLR 9, 2008), on the empirical covariance of the
// displacements:
//   X = EvaluationData::displacement, size = [n, q = 3M] (mm, relative to the rest frame t_0),
//   S = (X - mu)^T (X - mu) / n, size = [q, q] (mm^2), mu the column means,
//   delta = ridge_relative * tr(S) / q (mm^2),
//   F(A) = tr(S - S_{:,A} (S_AA + delta I)^{-1} S_{A,:}) (mm^2), A = the 3|A| coordinates.
// F is what the best linear (ridge) prediction of every coordinate from the chosen ones leaves
// unexplained on the frames it is computed on; it needs one covariance, not a refit per
// candidate (greedy.hpp refits a cross-validated map per candidate). The ridge delta keeps
// nearly collinear markers from being rewarded for noise.
//
// Units: a marker, or with `symmetric` a left/right pair (both or neither); the units are the
// pairs in pair order, then the unpaired markers in evaluation order (as greedy.hpp). A unit
// with a forbidden marker is dropped; a unit with a fixed marker is taken first (in unit
// order) and counts toward K.
//
// Algorithm (select(K)):
//   1. R = S conditioned on the fixed units. Conditioning on unit u (columns c, p = 3|u|):
//      L = chol(R_cc + delta I), W = R_{:,c} L^{-T}, R <- R - W W^T, so that tr(R) = F.
//   2. Greedy: add the unit of largest gain per slot g_u / |u|, g_u = ||R_{:,c} L_u^{-T}||_F^2
//      (the drop of tr R it would give), among those that fit the remaining budget and keep
//      the region minimum reachable (below); ties within a relative 1e-12: the lower unit.
//   3. Exchange: for every non-fixed chosen unit i and every allowed unchosen unit j, F of the
//      layout with i replaced by j (from R with i's conditioning removed, a rank-p update);
//      apply the single best swap if it lowers F by more than a relative 1e-9 (ties: the
//      earlier position of i, then the lower j); at most max_exchange_passes passes. A swap
//      never leaves the region minimum less met than before.
// The result is a local optimum for single swaps, not the global optimum (choosing the best
// K is NP-hard; F is not submodular in general, so the greedy bound of Krause et al. is a
// guide, not a guarantee here).
//
// Minimum spacing (SelectionConstraints::min_spacing_mm > 0): a unit may be taken only when each
// of its markers is at least that far (at rest) from every chosen marker and from its own partner;
// an exchange candidate only when it is that far from every chosen marker but the removed unit's.
// Fixed markers closer than the spacing are refused (invalid_input "select.min_spacing"), and so
// is a K the greedy cannot place at that spacing, with the most it placed and a bound: by
// farthest-point sampling (D_K, its K-th distance), no K markers are ever 2 D_K apart, so a
// spacing above 2 D_K is refused before any work.
//
// Region minimum: with SelectionConstraints::region_minimum given, region r must hold at least
// region_minimum[r] markers (refused when it cannot); otherwise, with one_per_region, at least
// one marker per region when K allows (dropped for a K too small, as greedy.hpp does;
// OptimizedLayout::region_minimum_met says so). A step only takes a unit after which the
// remaining budget can still meet every minimum, estimated per region as the deficit plus
// (the size of its cheapest unit - 1): exact without pairs and for a one-per-region rule.
//
// Complexity: the covariance O(n q^2); each greedy step O(q^2) for every unit's gain plus
// O(q^2 p) for the conditioning, O(K q^2) in all; each exchange pass O(3K q^2) for the residual
// given every chosen unit and its product with the removal directions, then O(1) per (removed,
// candidate) pair of units (6 x 6 blocks at most; see select()). The residual of each removal
// is never formed: that was a q x q copy and update per chosen unit, 84 % of the selection at
// 468 markers (BM_SelectVariance/markers:468/frames:232/K:40 went from 2.43 s to 0.38-0.41 s, same
// layouts). Memory O(q^2). Deterministic: no threads, a fixed order everywhere.
//
// Frame space (EvaluationData::frame_space, eval/protocol.hpp): with Y = (X - mu) / sqrt(n)
// [n, q], S = Y^T Y has rank at most n, and every residual is R = Y^T P Y for an n x n matrix P
// (P = I before any conditioning; conditioning with the ridge is a rank-p update of P). The
// selector then holds Y, G = Y Y^T and, while selecting, P [n, n] and each unit's blocks of R
// (FrameResidual), instead of S and R: a greedy step costs O(p n q) for one product with Y and
// O(p^2) per unit; the exchange forms R's chosen columns once, O(n q |A|), then a pass costs
// O(q |A|) for its set-up, the same O(1) per (removed, candidate) pair as the dense form, and
// O(n q p + q |A| p) for the swap it applies. Memory O(n q + q |A|): at 35,709 markers x 67
// frames and K = 40 about 0.6 GB peak where S alone would be 91 GB. Same algorithm, same ties; its sums are
// formed in another order, so F agrees with the dense form's to rounding and the layouts are the
// same but for near-ties within it (tests/eval/frame_space.cpp).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>  // the closed-form 3 x 3 inverse of FrameResidual
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../support/memory.hpp"
#include "../types.hpp"
#include "constraints.hpp"
#include "../eval/protocol.hpp"
#include "units.hpp"

namespace optimark {

struct ConditionalVarianceOptions {
  /// Ridge of the conditioning, relative to the mean coordinate variance:
  /// delta = ridge_relative * tr(S) / q (mm^2); > 0. default = 0.01.
  double ridge_relative = 0.01;
  /// Exchange passes after the greedy, >= 0 (0 = the greedy alone). default = 20.
  Index max_exchange_passes = 20;
};

struct OptimizedLayout {
  /// Indices into EvaluationData::markers: the fixed units, then the greedy's picks in order;
  /// an exchange replaces a unit in place.
  std::vector<Index> markers;
  double objective_mm2 = 0;         // F(markers), mm^2 (total residual variance)
  double greedy_objective_mm2 = 0;  // F after the greedy, before the exchange, mm^2
  double total_variance_mm2 = 0;    // F of no marker = tr(S), mm^2
  Index exchanges = 0;              // swaps applied
  bool region_minimum_met = true;   // every region minimum (explicit, or the rule) holds
};

/// Conditional-variance greedy with exchange refinement (see the top of this header). Holds the
/// covariance of `data`'s displacements; select(K) may be called for several K.
class ConditionalVarianceSelector {
 public:
  explicit ConditionalVarianceSelector(const EvaluationData& data, SelectionConstraints constraints = {},
                                       ConditionalVarianceOptions options = {})
      : data_(data), options_(options), frame_(data.frame_space) {
    const Index m = data.marker_count();
    if (m < 1 || data.frame_count() < 1 || data.displacement.rows() != data.frame_count() ||
        data.displacement.cols() != 3 * m)
      throw invalid_input("select.data", "the evaluation data has " + std::to_string(data.frame_count()) +
                                             " frame(s), " + std::to_string(m) + " marker(s) and displacements [" +
                                             std::to_string(data.displacement.rows()) + ", " +
                                             std::to_string(data.displacement.cols()) + "]");
    if (!(options.ridge_relative > 0) || !std::isfinite(options.ridge_relative))
      throw invalid_input("select.ridge", "the conditioning ridge must be a finite number > 0, got " +
                                              std::to_string(options.ridge_relative));
    if (options.max_exchange_passes < 0)
      throw invalid_input("select.passes", "exchange passes must be >= 0, got " +
                                               std::to_string(options.max_exchange_passes));
    // Markers: -1 free, 1 fixed, 2 forbidden.
    std::vector<int> state(std::size_t(m), 0);
    const auto resolve = [&](const std::vector<std::string>& names, std::vector<Index> idx, const char* what) {
      for (const auto& n : names) {
        const Index j = data.find(n);
        if (j < 0) throw invalid_input("select.unknown_marker", std::string(what) + " marker '" + n + "' is not an evaluated marker");
        idx.push_back(j);
      }
      for (Index j : idx)
        if (j < 0 || j >= m)
          throw invalid_input("select.unknown_marker", std::string(what) + " marker index " + std::to_string(j) +
                                                           " outside [0, " + std::to_string(m) + ")");
      return idx;
    };
    for (Index j : resolve(constraints.fixed_names, constraints.fixed, "fixed")) state[std::size_t(j)] = 1;
    for (Index j : resolve(constraints.forbidden_names, constraints.forbidden, "forbidden")) {
      if (state[std::size_t(j)] == 1)
        throw invalid_input("select.fixed_forbidden", "marker '" + data.markers[std::size_t(j)] +
                                                          "' is both fixed and forbidden");
      state[std::size_t(j)] = 2;
    }
    // Units (greedy.hpp's order).
    std::vector<std::vector<Index>> units = selection_units(m, constraints.pairs, constraints.symmetric);
    for (auto& u : units) {
      bool fixed = false, forbidden = false;
      for (Index j : u) {
        fixed = fixed || state[std::size_t(j)] == 1;
        forbidden = forbidden || state[std::size_t(j)] == 2;
      }
      if (fixed && forbidden)
        throw invalid_input("select.fixed_forbidden", "fixed marker '" + data.markers[std::size_t(u[0])] + "' and '" +
                                                          data.markers[std::size_t(u[1])] +
                                                          "' form a left/right pair, and one of them is forbidden");
      if (forbidden) continue;
      (fixed ? fixed_units_ : free_units_).push_back(Index(units_.size()));
      units_.push_back(u);
    }
    for (Index u : fixed_units_) fixed_count_ += Index(units_[std::size_t(u)].size());
    spacing_ = constraints.min_spacing_mm;
    if (!(spacing_ >= 0) || !std::isfinite(spacing_))
      throw invalid_input("select.min_spacing", "the minimum spacing must be a finite number of mm >= 0, got " +
                                                    std::to_string(spacing_));
    if (spacing_ > 0) {
      std::vector<Index> fixed_markers;
      for (Index u : fixed_units_)
        for (Index j : units_[std::size_t(u)]) fixed_markers.push_back(j);
      for (std::size_t a = 0; a < fixed_markers.size(); ++a)
        for (std::size_t b = 0; b < a; ++b) {
          const double dist = distance(fixed_markers[a], fixed_markers[b]);
          if (dist < spacing_)
            throw invalid_input("select.min_spacing", "fixed markers '" + data.markers[std::size_t(fixed_markers[b])] +
                                                          "' and '" + data.markers[std::size_t(fixed_markers[a])] +
                                                          "' are " + mm(dist) + " mm apart at rest, closer than the "
                                                          "minimum spacing " + mm(spacing_) + " mm");
        }
    }
    allowed_count_ = 0;
    for (const auto& u : units_) allowed_count_ += Index(u.size());
    // Region requirements and each region's cheapest unit.
    const std::size_t g = data.regions.size();
    cheapest_.assign(g, std::numeric_limits<Index>::max());
    std::vector<Index> available(g, 0);
    for (const auto& u : units_)
      for (Index j : u) {
        const std::size_t r = std::size_t(data.region[std::size_t(j)]);
        cheapest_[r] = std::min(cheapest_[r], Index(u.size()));
        ++available[r];
      }
    if (!constraints.region_minimum.empty()) {
      if (constraints.region_minimum.size() != g)
        throw invalid_input("select.region_minimum", "region minimum counts: " +
                                                         std::to_string(constraints.region_minimum.size()) +
                                                         " given for " + std::to_string(g) + " regions");
      for (std::size_t r = 0; r < g; ++r) {
        if (constraints.region_minimum[r] < 0 || constraints.region_minimum[r] > available[r])
          throw invalid_input("select.region_minimum", "region '" + data.regions[r] + "' must hold " +
                                                           std::to_string(constraints.region_minimum[r]) +
                                                           " markers, but " + std::to_string(available[r]) +
                                                           " of its markers may be chosen");
      }
      need_ = constraints.region_minimum;
      explicit_minimum_ = true;
    } else {
      need_.assign(g, 0);
      if (constraints.one_per_region)
        for (std::size_t r = 0; r < g; ++r) need_[r] = available[r] > 0 ? 1 : 0;
    }
    // Covariance of the displacements, centred on their mean: S itself (dense), or its factor
    // Y = (X - mu) / sqrt(n), S = Y^T Y, and G = Y Y^T (frame space).
    const Index q = 3 * m;
    const Eigen::RowVectorXd mu = data.displacement.colwise().mean();
    if (frame_) {
      y_ = (data.displacement.rowwise() - mu) / std::sqrt(double(data.frame_count()));
      g_.setZero(y_.rows(), y_.rows());
      g_.selfadjointView<Eigen::Lower>().rankUpdate(y_);
      g_.triangularView<Eigen::StrictlyUpper>() = g_.transpose();
      trace_s_ = y_.squaredNorm();
    } else {
      require_memory(3.0 * double(q) * double(q) * 8.0,
                     "the conditional-variance optimiser's covariance and residual [3M, 3M] at " + std::to_string(m) +
                         " markers (the dense form)",
                     "use fewer markers, or the frame-space form (EvaluationForm::frame_space)");
      const Eigen::MatrixXd xc = data.displacement.rowwise() - mu;
      s_ = xc.transpose() * xc / double(data.frame_count());
      trace_s_ = s_.trace();
    }
    delta_ = options.ridge_relative * trace_s_ / double(q);
    if (!(delta_ > 0)) delta_ = options.ridge_relative;  // a capture that does not move: any ridge
  }

  const EvaluationData& data() const { return data_; }
  const ConditionalVarianceOptions& options() const { return options_; }
  /// S, size = [3M, 3M] (mm^2), column 3j + a; empty in frame space (frame_space()).
  const Eigen::MatrixXd& covariance() const { return s_; }
  /// Whether the selector works in frame space (the data's form, eval/protocol.hpp).
  bool frame_space() const { return frame_; }
  /// delta (mm^2).
  double ridge() const { return delta_; }
  /// The units (marker lists) a layout is built of, forbidden ones dropped.
  const std::vector<std::vector<Index>>& units() const { return units_; }

  /// F(markers) (mm^2) by its direct formula; any markers (duplicates refused).
  double objective(const std::vector<Index>& markers) const {
    const std::vector<Index> c = columns(markers);
    if (c.empty()) return trace_s_;
    if (frame_) {  // S_AA = Y_A^T Y_A, S_{A,:} S_{:,A} = Y_A^T G Y_A
      const Eigen::MatrixXd ya = y_(Eigen::all, c);
      Eigen::MatrixXd a = ya.transpose() * ya;
      a.diagonal().array() += delta_;
      const Eigen::MatrixXd sc = ya.transpose() * (g_ * ya);
      const Eigen::LLT<Eigen::MatrixXd> llt(a);
      return trace_s_ - sc.cwiseProduct(llt.solve(Eigen::MatrixXd::Identity(a.rows(), a.cols()))).sum();
    }
    Eigen::MatrixXd a = s_(c, c);
    a.diagonal().array() += delta_;
    const Eigen::MatrixXd sc = s_(Eigen::all, c);
    const Eigen::LLT<Eigen::MatrixXd> llt(a);
    return s_.trace() - (sc.transpose() * sc).cwiseProduct(llt.solve(Eigen::MatrixXd::Identity(a.rows(), a.cols()))).sum();
  }

  /// K markers (see the top of this header).
  OptimizedLayout select(Index k) const {
    if (frame_) {
      FrameResidual r(*this);
      return run(r, k);
    }
    DenseResidual r(*this);
    return run(r, k);
  }

 private:
  /// The greedy and the exchange (see the top), over either form of the residual R: DenseResidual
  /// holds R [q, q]; FrameResidual holds it as R = Y^T P Y with P [n, n] (see the frame-space
  /// paragraph at the top). Both offer: condition(u), single_gains(), gain(u), objective(markers),
  /// and per exchange pass begin_pass(chosen units, candidate units) -> tr(Full),
  /// begin_removal(position, at, p_i) -> tr(R_i), swap(u) -> F with the removed unit replaced by
  /// u, and apply_swap(at, p_i, u) for the swap taken (before `chosen` changes).
  template <typename Residual>
  OptimizedLayout run(Residual& res, Index k) const {
    if (k < 1 || k > allowed_count_)
      throw invalid_input("select.count", "marker count " + std::to_string(k) + " outside [1, " +
                                              std::to_string(allowed_count_) + "] (the markers that may be chosen)");
    if (fixed_count_ > k)
      throw invalid_input("select.fixed_count", std::to_string(fixed_count_) + " fixed marker(s) (pairs counted whole) "
                                                "exceed the marker count " + std::to_string(k));
    std::vector<Index> chosen = fixed_units_;  // unit indices
    std::vector<Index> count(need_.size(), 0);
    Index used = 0;
    for (Index u : chosen) add_counts(u, count, used, +1);
    bool minimum = true;
    if (cover_cost(count) > k - used) {
      if (explicit_minimum_)
        throw invalid_input("select.region_minimum", "the region minimum counts cannot be met with " +
                                                         std::to_string(k) + " markers and the fixed ones");
      minimum = false;  // the one-per-region rule, dropped for this K
    }
    if (spacing_ > 0) check_spacing_bound(k);
    // Per marker: how many chosen markers lie closer than the spacing (0 everywhere without one).
    std::vector<Index> crowd(std::size_t(data_.marker_count()), 0);
    const auto crowd_add = [&](Index u, Index sign) {
      if (spacing_ > 0)
        for (Index j : units_[std::size_t(u)])
          for (Index i = 0; i < data_.marker_count(); ++i)
            if (distance(i, j) < spacing_) crowd[std::size_t(i)] += sign;
    };
    for (Index u : chosen) crowd_add(u, +1);
    for (Index u : chosen) res.condition(u);
    std::vector<bool> taken(units_.size(), false);
    for (Index u : chosen) taken[std::size_t(u)] = true;
    OptimizedLayout out;
    out.total_variance_mm2 = trace_s_;
    // Greedy.
    for (;;) {
      const Index remaining = k - used;
      Index best = -1;
      double best_score = -std::numeric_limits<double>::infinity();
      const Eigen::VectorXd g1 = res.single_gains();
      for (Index u : free_units_) {
        const Index size = Index(units_[std::size_t(u)].size());
        if (taken[std::size_t(u)] || size > remaining) continue;
        if (minimum && !fits(count, u, remaining - size)) continue;
        if (spacing_ > 0 && !spaced(u, crowd)) continue;
        const double score = (size == 1 ? g1(units_[std::size_t(u)][0]) : res.gain(u)) / double(size);
        if (best < 0 || score > best_score * (1 + 1e-12)) {
          best = u;
          best_score = score;
        }
      }
      if (best < 0) break;  // budget spent (or only pairs left for one slot)
      taken[std::size_t(best)] = true;
      chosen.push_back(best);
      add_counts(best, count, used, +1);
      crowd_add(best, +1);
      res.condition(best);
    }
    if (spacing_ > 0 && used < k) {  // stopped by the spacing, unless only pairs were left for one slot
      bool fits_budget = false;
      for (Index u : free_units_) fits_budget = fits_budget || (!taken[std::size_t(u)] && Index(units_[std::size_t(u)].size()) <= k - used);
      if (fits_budget)
        throw invalid_input("select.min_spacing", "only " + std::to_string(used) + " of the " + std::to_string(k) +
                                                      " markers asked for could be placed " + mm(spacing_) +
                                                      " mm apart (greedily); ask for fewer markers or a smaller spacing");
    }
    out.greedy_objective_mm2 = res.objective(markers_of(chosen));  // the direct formula, as every F below
    double f = out.greedy_objective_mm2;
    // Exchange (the residual's begin_pass / begin_removal / swap; see DenseResidual for the algebra).
    for (Index pass = 0; pass < options_.max_exchange_passes && chosen.size() > fixed_units_.size(); ++pass) {
      std::vector<Index> candidates;
      for (Index u : free_units_)
        if (!taken[std::size_t(u)]) candidates.push_back(u);
      res.begin_pass(chosen, candidates);
      const Index current_cost = minimum ? cover_cost(count) : 0;
      double best_f = f * (1 - 1e-9);
      Index best_pos = -1, best_unit = -1, best_at = 0;  // best_at: the removed unit's first column in A
      Index offset = 0;
      for (std::size_t pos = 0; pos < chosen.size(); ++pos) {
        const Index ui = chosen[pos];
        const Index pi = 3 * Index(units_[std::size_t(ui)].size());
        const Index at = offset;
        offset += pi;
        if (pos < fixed_units_.size()) continue;
        res.begin_removal(Index(pos), at, pi);
        std::vector<Index> count_rest = count;
        Index used_rest = used;
        add_counts(ui, count_rest, used_rest, -1);
        const Index slots = k - used_rest;
        for (Index uj : candidates) {
          const Index size = Index(units_[std::size_t(uj)].size());
          if (size > slots) continue;
          if (minimum && swap_cost(count_rest, uj) > current_cost) continue;
          if (spacing_ > 0 && !spaced_without(uj, ui, crowd)) continue;
          const double fj = res.swap(uj);
          if (fj < best_f) {
            best_f = fj;
            best_pos = Index(pos);
            best_at = at;
            best_unit = uj;
          }
        }
      }
      if (best_pos < 0) break;
      const Index out_unit = chosen[std::size_t(best_pos)];
      res.apply_swap(best_at, 3 * Index(units_[std::size_t(out_unit)].size()), best_unit);
      taken[std::size_t(out_unit)] = false;
      taken[std::size_t(best_unit)] = true;
      add_counts(out_unit, count, used, -1);
      add_counts(best_unit, count, used, +1);
      crowd_add(out_unit, -1);
      crowd_add(best_unit, +1);
      chosen[std::size_t(best_pos)] = best_unit;
      ++out.exchanges;
      f = res.objective(markers_of(chosen));  // afresh, so that no rounding accumulates over passes
    }
    out.markers = markers_of(chosen);
    out.objective_mm2 = f;
    out.region_minimum_met = need_met(count);
    return out;
  }

  /// A unit's block (3 or 6 columns), a candidate's rows of V_i (3 or 6 x 3 or 6): on the stack.
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;

  /// F with the removed unit i replaced by candidate u, from the pass's blocks (both forms): u's
  /// Full_cc and Gram Full_{:,c}^T Full_{:,c}, its rows vc of V_i and hc of H_i = Full V_i, and
  /// N_i = V_i^T V_i. R_i = Full + V_i V_i^T, so R_i,cc = Full_cc + vc vc^T and
  /// R_i,:c^T R_i,:c = Gram + hc vc^T + vc hc^T + vc N_i vc^T.
  static double swap_objective(double trace_rest, double delta, const Small& full_cc, const Small& gram,
                               const Small& vc, const Small& hc, const Small& ni) {
    Small rcc = full_cc;
    rcc.noalias() += vc * vc.transpose();
    rcc.diagonal().array() += delta;
    Small q = gram;
    const Small hv = hc * vc.transpose();
    q += hv + hv.transpose();
    q.noalias() += vc * ni * vc.transpose();
    return trace_rest - Eigen::LLT<Small>(rcc).solve(q).trace();
  }

  /// R as a [q, q] matrix (the dense form).
  struct DenseResidual {
    const ConditionalVarianceSelector& sel;
    Eigen::MatrixXd r;
    // The exchange pass: Full, V, H, each candidate's columns, Full_cc and Gram; the removal's blocks.
    Eigen::MatrixXd full, v, h;
    std::vector<std::vector<Index>> unit_cols;
    std::vector<Small> full_cc, gram;
    double trace_full = 0, trace_rest = 0;
    Index at = 0, pi = 0;
    Small ni;

    explicit DenseResidual(const ConditionalVarianceSelector& s) : sel(s), r(s.s_) {}
    void condition(Index u) { sel.condition(r, u); }
    Eigen::VectorXd single_gains() const { return sel.single_gains(r); }
    double gain(Index u) const { return sel.gain(r, u); }
    double objective(const std::vector<Index>& markers) const { return sel.objective(markers); }

    // Per pass, with A the chosen columns, P = (S_AA + delta I)^{-1}, Y = S_{:,A} P and
    // Full = S - Y S_{A,:} (R given every chosen unit): removing unit i gives
    // R_i = Full + V_i V_i^T, V_i = Y_{:,c_i} L_i^{-T}, L_i L_i^T = P_{c_i c_i} (the partitioned
    // inverse), and a candidate unit u (columns c) then gains tr((R_i,cc + delta I)^{-1} R_i,:c^T R_i,:c)
    // with R_i,:c = Full_{:,c} + V_i V_i,c^T. So R_i is never formed: from Full_cc, the Gram
    // Full_{:,c}^T Full_{:,c} of every unit (once per pass), H = Full V (one product) and
    // N_i = V_i^T V_i, each (i, u) costs a few products of 6 x 6 matrices at most. (Forming R_i
    // for every i cost a q x q copy and update each: 84 % of BM_SelectVariance at 468 markers.)
    void begin_pass(const std::vector<Index>& chosen, const std::vector<Index>& candidates) {
      const Eigen::MatrixXd& s_ = sel.s_;
      const std::vector<Index> cols = sel.unit_columns(chosen);
      Eigen::MatrixXd a = s_(cols, cols);
      a.diagonal().array() += sel.delta_;
      const Eigen::MatrixXd p = Eigen::LLT<Eigen::MatrixXd>(a).solve(Eigen::MatrixXd::Identity(a.rows(), a.cols()));
      const Eigen::MatrixXd y = s_(Eigen::all, cols) * p;  // S_{:,A} (S_AA + delta I)^{-1}, [q, 3|A|]
      const Eigen::MatrixXd s_a = s_(cols, Eigen::all);
      full = s_;
      full.noalias() -= y * s_a;
      trace_full = full.trace();
      // V = [V_i] for every chosen unit (fixed ones too: their columns are simply not used).
      v.resize(y.rows(), y.cols());
      for (Index col = 0, pos = 0; pos < Index(chosen.size()); ++pos) {
        const Index width = 3 * Index(sel.units_[std::size_t(chosen[std::size_t(pos)])].size());
        const Eigen::LLT<Eigen::MatrixXd> lp(p.block(col, col, width, width));
        v.middleCols(col, width) = lp.matrixL().solve(y.middleCols(col, width).transpose()).transpose();  // Z L^{-T}
        col += width;
      }
      h = full * v;  // Full is symmetric: H_{c,:} = Full_{:,c}^T V
      // Each candidate unit's columns, Full_cc and Gram, [p, p] with p = 3 |u|.
      unit_cols.assign(sel.units_.size(), {});
      full_cc.assign(sel.units_.size(), Small());
      gram.assign(sel.units_.size(), Small());
      for (Index u : candidates) {
        const std::vector<Index>& c = unit_cols[std::size_t(u)] = sel.unit_columns({u});
        const Index pu = Index(c.size());
        Small& fc = full_cc[std::size_t(u)];
        Small& g = gram[std::size_t(u)];
        fc.resize(pu, pu);
        g.resize(pu, pu);
        for (Index r = 0; r < pu; ++r)  // Full's upper triangle on both sides: fc exactly symmetric
          for (Index q = r; q < pu; ++q) fc(r, q) = fc(q, r) = full(c[std::size_t(r)], c[std::size_t(q)]);
        column_gram(full, c.data(), pu, g);
      }
    }
    void begin_removal(Index, Index at_, Index pi_) {
      at = at_;
      pi = pi_;
      const auto vi = v.middleCols(at, pi);
      ni = vi.transpose() * vi;
      trace_rest = trace_full + ni.trace();
    }
    void apply_swap(Index, Index, Index) {}  // begin_pass forms the next pass's blocks afresh
    double swap(Index uj) const {
      const std::vector<Index>& c = unit_cols[std::size_t(uj)];
      const Index pu = Index(c.size());
      const auto vi = v.middleCols(at, pi);
      const auto hi = h.middleCols(at, pi);
      Small vc(pu, pi), hc(pu, pi);
      for (Index r = 0; r < pu; ++r) {
        vc.row(r) = vi.row(c[std::size_t(r)]);
        hc.row(r) = hi.row(c[std::size_t(r)]);
      }
      return swap_objective(trace_rest, sel.delta_, full_cc[std::size_t(uj)], gram[std::size_t(uj)], vc, hc, ni);
    }
  };

  /// R = Y^T P Y in frame space (see the top): Y the centred displacements / sqrt(n) [n, q],
  /// G = Y Y^T [n, n]. It holds P itself [n, n] and, for every unit u (columns c), the blocks
  /// B_u = R_cc = Y_c^T P Y_c and C_u = R_{:,c}^T R_{:,c} = Y_c^T P G P Y_c, which are all a greedy
  /// step reads. Every change of P is a low-rank P <- P + E S E^T (E [n, r], S = diag(+-1)):
  /// conditioning on unit c (p columns) with R_cc + delta I = L L^T is E = P Y_c L^{-T}, S = -I;
  /// removing a chosen unit i is E = z_i, S = +I (Woodbury, below). With T1 = Y^T E and
  /// T2 = Y^T P G E (one product with Y, [q, 2r]), U = [T1 T2] and
  /// Omega = [[S E^T G E S, S], [S, 0]], every block follows exactly:
  ///   B_u += T1_c S T1_c^T,   C_u += U_c Omega U_c^T,
  /// O(n q r) for the product and O(r^2) per unit, where holding W = P Y and G W [n, q] (as this
  /// form did before) cost O(n q p) in updates plus a pass over both per step.
  /// The exchange holds RA = Y^T P Y_A and QA = Y^T P G P Y_A [q, 3|A|] for the chosen columns A
  /// (formed once, at its first pass), which follow P the same way: RA += T1 S T1_A^T,
  /// QA += U Omega U_A^T. Per pass: removing unit i gives P_i = P + z_i z_i^T with
  /// z_i = P Y_{c_i} L_i^{-T} / sqrt(delta), L_i L_i^T = I - B_i / delta, hence the dense form's
  /// V_i = Y^T z_i = RA_i L_i^{-T} / sqrt(delta), H_i = Y^T P G z_i = QA_i L_i^{-T} / sqrt(delta),
  /// N_i = z_i^T G z_i and Full_cc = B_u, Gram = C_u: swap_objective applies. A swap applied is the
  /// removal then the conditioning on the new unit, one update of rank 2p; the new unit's columns
  /// of RA and QA come from the same product. So a pass costs O(q |A|) for V_i and H_i plus the
  /// pairs, not the O(n^2 q + n q |A|) of re-forming P Y, G P Y, Y^T Z and (G P Y)^T Z as the form
  /// before did: the same layouts and objectives to the printed digit, 5.15 s -> 3.55 s at 35,709
  /// markers x 67 frames (K = 40, 5 swaps) and 52.4 s -> 24.6 s at 100,000 x 120 (K = 60, 14
  /// swaps), synthesize_dense(M, N, 3), one selection, on the 2-core workplace machine.
  struct FrameResidual {
    const ConditionalVarianceSelector& sel;
    Eigen::MatrixXd p;           // P [n, n]
    std::vector<double> bb, cb;  // per unit u: B_u, C_u (p_u x p_u, column-major) at off[u]
    std::vector<Index> off;
    // The exchange: RA, QA over the chosen columns acols (in chosen order); the pass's Z, G Z,
    // each chosen position's L_i^{-T} / sqrt(delta); the removal's V_i, H_i, N_i.
    Eigen::MatrixXd ra, qa;
    std::vector<Index> acols;
    bool exchange = false;
    Eigen::MatrixXd z, gz;
    std::vector<Small> linv;
    double trace_full = 0, trace_rest = 0;
    Index at = 0, pi = 0;
    Eigen::MatrixXd v, h;
    Small ni;

    explicit FrameResidual(const ConditionalVarianceSelector& s)
        : sel(s), p(Eigen::MatrixXd::Identity(s.y_.rows(), s.y_.rows())) {
      const Eigen::MatrixXd& y = sel.y_;
      off.reserve(sel.units_.size() + 1);
      Index size = 0;
      for (const auto& u : sel.units_) {
        off.push_back(size);
        size += 9 * Index(u.size() * u.size());
      }
      off.push_back(size);
      bb.assign(std::size_t(size), 0.0);
      cb.assign(std::size_t(size), 0.0);
      // P = I: B_u = Y_c^T Y_c, C_u = Y_c^T G Y_c, from G Y in chunks of markers (a pair's
      // partner may lie in another chunk: its G Y column is then formed on its own).
      const Index m = sel.data_.marker_count(), chunk = 1024;
      std::vector<Index> unit_of(std::size_t(m), -1);
      for (std::size_t u = 0; u < sel.units_.size(); ++u) unit_of[std::size_t(sel.units_[u][0])] = Index(u);
      Eigen::MatrixXd gy;
      for (Index first = 0; first < m; first += chunk) {
        const Index count = std::min(chunk, m - first);
        gy.noalias() = sel.g_ * y.middleCols(3 * first, 3 * count);
        for (Index j = first; j < first + count; ++j) {
          const Index u = unit_of[std::size_t(j)];
          if (u < 0) continue;
          const std::vector<Index> c = sel.unit_columns({u});
          const Index pu = Index(c.size());
          Eigen::MatrixXd gyc(y.rows(), pu);
          for (Index a = 0; a < pu; ++a) {
            const Index col = c[std::size_t(a)] - 3 * first;
            gyc.col(a) = col < 3 * count ? Eigen::VectorXd(gy.col(col)) : Eigen::VectorXd(sel.g_ * y.col(c[std::size_t(a)]));
          }
          auto b = block(bb, u);
          auto cc = block(cb, u);
          for (Index a = 0; a < pu; ++a)
            for (Index e = a; e < pu; ++e) {
              b(a, e) = b(e, a) = y.col(c[std::size_t(a)]).dot(y.col(c[std::size_t(e)]));
              cc(a, e) = cc(e, a) = y.col(c[std::size_t(a)]).dot(gyc.col(e));
            }
        }
      }
    }

    Eigen::Map<Eigen::MatrixXd> block(std::vector<double>& store, Index u) {
      const Index pu = 3 * Index(sel.units_[std::size_t(u)].size());
      return Eigen::Map<Eigen::MatrixXd>(store.data() + off[std::size_t(u)], pu, pu);
    }
    Eigen::Map<const Eigen::MatrixXd> block(const std::vector<double>& store, Index u) const {
      const Index pu = 3 * Index(sel.units_[std::size_t(u)].size());
      return Eigen::Map<const Eigen::MatrixXd>(store.data() + off[std::size_t(u)], pu, pu);
    }

    /// P <- P + E diag(s) E^T, every block (and in the exchange RA, QA) with it; returns
    /// Y^T X for the columns X = extra(P after the update), formed in the same product.
    template <typename Extra>
    Eigen::MatrixXd update(const Eigen::MatrixXd& e, const Eigen::VectorXd& s, Extra extra) {
      const Eigen::MatrixXd& y = sel.y_;
      const Index r = e.cols();
      const Eigen::MatrixXd ge = sel.g_ * e;
      Eigen::MatrixXd omega = Eigen::MatrixXd::Zero(2 * r, 2 * r);
      omega.topLeftCorner(r, r) = s.asDiagonal() * (e.transpose() * ge) * s.asDiagonal();
      omega.topRightCorner(r, r) = s.asDiagonal();
      omega.bottomLeftCorner(r, r) = s.asDiagonal();
      const Eigen::MatrixXd pge = p * ge;  // with P before the update
      p.noalias() += e * s.asDiagonal() * e.transpose();
      const Eigen::MatrixXd x = extra();
      Eigen::MatrixXd all(y.rows(), 2 * r + x.cols());
      all << e, pge, x;
      const Eigen::MatrixXd t = y.transpose() * all;  // [T1 T2 Y^T X], [q, 2r + cols(X)]
      const auto u_all = t.leftCols(2 * r);
      // A unit's rows of U (3 per marker; 2r <= 24 columns), on the stack, and lazy products:
      // no heap and no GEMM set-up per unit.
      using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 48>;
      for (std::size_t u = 0; u < sel.units_.size(); ++u) {
        const auto& markers = sel.units_[u];
        const Index pu = 3 * Index(markers.size());
        Rows uc(pu, 2 * r);
        for (std::size_t k = 0; k < markers.size(); ++k) uc.middleRows(3 * Index(k), 3) = u_all.middleRows(3 * markers[k], 3);
        const Rows t1 = uc.leftCols(r);
        const Rows ts = t1 * s.asDiagonal(), uo = uc.lazyProduct(omega);
        block(bb, Index(u)).noalias() += ts.lazyProduct(t1.transpose());
        block(cb, Index(u)).noalias() += uo.lazyProduct(uc.transpose());
      }
      if (exchange) {
        const Eigen::MatrixXd ua = u_all(acols, Eigen::all);  // [|A|, 2r]
        ra.noalias() += u_all.leftCols(r) * (s.asDiagonal() * ua.leftCols(r).transpose());
        qa.noalias() += u_all * (omega * ua.transpose());
      }
      return t.rightCols(x.cols());
    }

    void condition(Index u) {
      const std::vector<Index> c = sel.unit_columns({u});
      Eigen::MatrixXd m = block(bb, u);
      m.diagonal().array() += sel.delta_;
      const Eigen::LLT<Eigen::MatrixXd> llt(m);
      const Eigen::MatrixXd a = llt.matrixL().solve((p * sel.y_(Eigen::all, c)).transpose()).transpose();  // [n, p]
      update(a, -Eigen::VectorXd::Ones(a.cols()), [&] { return Eigen::MatrixXd(sel.y_.rows(), 0); });
    }
    double gain(Index u) const {
      Small rcc = block(bb, u);
      rcc.diagonal().array() += sel.delta_;
      return Eigen::LLT<Small>(rcc).solve(Small(block(cb, u))).trace();
    }
    /// Per marker: its gain as a one-marker unit (0 for the markers of pairs and forbidden ones,
    /// which run() never reads).
    Eigen::VectorXd single_gains() const {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(sel.data_.marker_count());
      for (std::size_t u = 0; u < sel.units_.size(); ++u) {
        if (sel.units_[u].size() != 1) continue;
        Eigen::Matrix3d rcc = Eigen::Map<const Eigen::Matrix3d>(bb.data() + off[u]);
        rcc.diagonal().array() += sel.delta_;
        g(sel.units_[u][0]) = trace_of_solve(rcc, Eigen::Map<const Eigen::Matrix3d>(cb.data() + off[u]));
      }
      return g;
    }
    /// tr(A^-1 B) for a 3 x 3 SPD A (R_cc + delta I) and symmetric B, by the closed-form inverse:
    /// Eigen's LLT solve of a 3 x 3 block goes through its general triangular solver, which cost
    /// more than the arithmetic here (a quarter of a selection at 35,709 markers).
    static double trace_of_solve(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
      return a.inverse().cwiseProduct(b).sum();
    }
    double objective(const std::vector<Index>& markers) const { return sel.objective(markers); }

    void begin_pass(const std::vector<Index>& chosen, const std::vector<Index>&) {
      const Eigen::MatrixXd& y = sel.y_;
      const double delta = sel.delta_;
      if (!exchange) {  // RA, QA once: Y^T [P Y_A, P G P Y_A]
        acols = sel.unit_columns(chosen);
        const Eigen::MatrixXd pya = p * y(Eigen::all, acols);
        ra.noalias() = y.transpose() * pya;  // two products, not one of twice the width: no [q, 6|A|] temporary
        qa.noalias() = y.transpose() * (p * (sel.g_ * pya));
        exchange = true;
      }
      trace_full = p.cwiseProduct(sel.g_).sum();  // tr(Y^T P Y) = tr(P G)
      z.resize(y.rows(), Index(acols.size()));
      linv.assign(chosen.size(), Small());
      for (Index at_ = 0, pos = 0; pos < Index(chosen.size()); ++pos) {
        const Index u = chosen[std::size_t(pos)];
        const Index pi_ = 3 * Index(sel.units_[std::size_t(u)].size());
        Small mi = -block(bb, u) / delta;
        mi.diagonal().array() += 1.0;
        mi = (mi + mi.transpose()).eval() * 0.5;
        const Eigen::LLT<Small> li(mi);
        Small& l = linv[std::size_t(pos)];
        l = li.matrixU().solve(Small(Small::Identity(pi_, pi_))) / std::sqrt(delta);  // L^{-T} / sqrt(delta)
        const std::vector<Index> ci(acols.begin() + at_, acols.begin() + at_ + pi_);
        z.middleCols(at_, pi_) = (p * y(Eigen::all, ci)) * l;
        at_ += pi_;
      }
      gz.noalias() = sel.g_ * z;
    }
    void begin_removal(Index pos, Index at_, Index pi_) {
      at = at_;
      pi = pi_;
      const Small& l = linv[std::size_t(pos)];
      v.noalias() = ra.middleCols(at, pi) * l;
      h.noalias() = qa.middleCols(at, pi) * l;
      ni = z.middleCols(at, pi).transpose() * gz.middleCols(at, pi);
      ni = (ni + ni.transpose()).eval() * 0.5;
      trace_rest = trace_full + ni.trace();
    }
    double swap(Index uj) const {
      const std::vector<Index>& units = sel.units_[std::size_t(uj)];
      const Index pu = 3 * Index(units.size());
      if (pu == 3 && pi == 3) {  // a marker for a marker, the common case: fixed-size 3 x 3 blocks
        using M3 = Eigen::Matrix3d;
        const Index col = 3 * units[0];
        const M3 vc = v.middleRows<3>(col), hc = h.middleRows<3>(col);
        M3 rcc = Eigen::Map<const M3>(bb.data() + off[std::size_t(uj)]);
        rcc.noalias() += vc * vc.transpose();
        rcc.diagonal().array() += sel.delta_;
        M3 q = Eigen::Map<const M3>(cb.data() + off[std::size_t(uj)]);
        const M3 hv = hc * vc.transpose();
        q += hv + hv.transpose();
        q.noalias() += vc * Eigen::Map<const M3>(ni.data()) * vc.transpose();
        return trace_rest - trace_of_solve(rcc, q);
      }
      Small vc(pu, pi), hc(pu, pi);
      for (Index r = 0; r < pu; ++r) {
        const Index col = 3 * units[std::size_t(r / 3)] + r % 3;
        vc.row(r) = v.row(col);
        hc.row(r) = h.row(col);
      }
      return swap_objective(trace_rest, sel.delta_, Small(block(bb, uj)), Small(block(cb, uj)), vc, hc, ni);
    }
    /// The swap chosen by the pass (the unit at columns [at, at + pi) of A, by unit uj):
    /// the removal (E = z_i, +) then the conditioning on uj (E = a, -) as one update, whose product
    /// also gives uj's columns of RA and QA.
    void apply_swap(Index at_, Index pi_, Index uj) {
      const Eigen::MatrixXd& y = sel.y_;
      const std::vector<Index> cj = sel.unit_columns({uj});
      const Index pj = Index(cj.size());
      const Eigen::MatrixXd zi = z.middleCols(at_, pi_);
      const Eigen::MatrixXd yj = y(Eigen::all, cj);
      const Eigen::MatrixXd pyj = p * yj + zi * (zi.transpose() * yj);  // P_i Y_cj
      Eigen::MatrixXd m = yj.transpose() * pyj;                         // Y_cj^T P_i Y_cj
      m = (m + m.transpose()).eval() * 0.5;
      m.diagonal().array() += sel.delta_;
      const Eigen::LLT<Eigen::MatrixXd> lj(m);
      const Eigen::MatrixXd a = lj.matrixL().solve(pyj.transpose()).transpose();
      Eigen::MatrixXd e(y.rows(), pi_ + pj);
      e << zi, a;
      Eigen::VectorXd s(pi_ + pj);
      s << Eigen::VectorXd::Ones(pi_), -Eigen::VectorXd::Ones(pj);
      const Eigen::MatrixXd fresh = update(e, s, [&] {
        const Eigen::MatrixXd py = p * yj;
        Eigen::MatrixXd x(y.rows(), 2 * pj);
        x << py, p * (sel.g_ * py);
        return x;
      });
      // uj's columns replace the removed unit's in A, RA and QA.
      const Index rest = Index(acols.size()) - at_ - pi_;
      const auto splice = [&](Eigen::MatrixXd& mat, const Eigen::MatrixXd& cols) {
        if (pj == pi_) {
          mat.middleCols(at_, pj) = cols;
          return;
        }
        Eigen::MatrixXd next(mat.rows(), mat.cols() - pi_ + pj);
        next << mat.leftCols(at_), cols, mat.rightCols(rest);
        mat.swap(next);
      };
      splice(ra, fresh.leftCols(pj));
      splice(qa, fresh.rightCols(pj));
      acols.erase(acols.begin() + at_, acols.begin() + at_ + pi_);
      acols.insert(acols.begin() + at_, cj.begin(), cj.end());
    }
  };

  std::vector<Index> columns(const std::vector<Index>& markers) const {
    std::vector<Index> c;
    std::vector<bool> seen(std::size_t(data_.marker_count()), false);
    for (Index j : markers) {
      if (j < 0 || j >= data_.marker_count() || seen[std::size_t(j)])
        throw invalid_input("select.markers", "marker " + std::to_string(j) + " is out of range or repeated");
      seen[std::size_t(j)] = true;
      for (Index a = 0; a < 3; ++a) c.push_back(3 * j + a);
    }
    return c;
  }
  std::vector<Index> markers_of(const std::vector<Index>& units) const {
    std::vector<Index> out;
    for (Index u : units) out.insert(out.end(), units_[std::size_t(u)].begin(), units_[std::size_t(u)].end());
    return out;
  }
  std::vector<Index> unit_columns(const std::vector<Index>& units) const {
    std::vector<Index> c;
    for (Index u : units)
      for (Index j : units_[std::size_t(u)])
        for (Index a = 0; a < 3; ++a) c.push_back(3 * j + a);
    return c;
  }
  /// Rest-pose distance of markers i and j (mm).
  double distance(Index i, Index j) const { return (data_.rest.row(i) - data_.rest.row(j)).norm(); }
  static std::string mm(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }
  /// Unit u keeps the spacing from every chosen marker (crowd) and within itself.
  bool spaced(Index u, const std::vector<Index>& crowd) const {
    const std::vector<Index>& m = units_[std::size_t(u)];
    for (Index j : m)
      if (crowd[std::size_t(j)] > 0) return false;
    return m.size() < 2 || distance(m[0], m[1]) >= spacing_;
  }
  /// As spaced(u), with unit `removed` taken out of the chosen markers.
  bool spaced_without(Index u, Index removed, const std::vector<Index>& crowd) const {
    const std::vector<Index>& m = units_[std::size_t(u)];
    for (Index j : m) {
      Index near = crowd[std::size_t(j)];
      for (Index r : units_[std::size_t(removed)]) near -= distance(j, r) < spacing_ ? 1 : 0;
      if (near > 0) return false;
    }
    return m.size() < 2 || distance(m[0], m[1]) >= spacing_;
  }
  /// Refuses a spacing no K markers can keep: above 2 D_K, D_K the K-th farthest-point distance
  /// (the greedy max-min placement is within a factor 2 of the best).
  void check_spacing_bound(Index k) const {
    const Index m = data_.marker_count();
    if (k < 2) return;
    std::vector<double> nearest(std::size_t(m), std::numeric_limits<double>::infinity());
    Index next = 0;
    double dk = 0;
    for (Index step = 0; step < k; ++step) {
      const Index at = next;
      dk = step == 0 ? std::numeric_limits<double>::infinity() : nearest[std::size_t(at)];
      double far = -1;
      for (Index i = 0; i < m; ++i) {
        nearest[std::size_t(i)] = std::min(nearest[std::size_t(i)], distance(i, at));
        if (nearest[std::size_t(i)] > far) {
          far = nearest[std::size_t(i)];
          next = i;
        }
      }
    }
    if (spacing_ > 2 * dk)
      throw invalid_input("select.min_spacing", std::to_string(k) + " markers cannot sit " + mm(spacing_) +
                                                    " mm apart on this capture: any " + std::to_string(k) +
                                                    " of its markers have two within " + mm(2 * dk) + " mm of each other");
  }
  void add_counts(Index u, std::vector<Index>& count, Index& used, Index sign) const {
    for (Index j : units_[std::size_t(u)]) count[std::size_t(data_.region[std::size_t(j)])] += sign;
    used += sign * Index(units_[std::size_t(u)].size());
  }
  /// Slots still needed to meet every region minimum (see the top).
  Index cover_cost(const std::vector<Index>& count) const {
    Index cost = 0;
    for (std::size_t r = 0; r < need_.size(); ++r)
      if (count[r] < need_[r]) cost += need_[r] - count[r] + cheapest_[r] - 1;
    return cost;
  }
  bool need_met(const std::vector<Index>& count) const {
    for (std::size_t r = 0; r < need_.size(); ++r)
      if (count[r] < need_[r]) return false;
    return true;
  }
  bool fits(const std::vector<Index>& count, Index u, Index remaining_after) const {
    return swap_cost(count, u) <= remaining_after;
  }
  Index swap_cost(std::vector<Index> count, Index u) const {
    Index used = 0;
    add_counts(u, count, used, +1);
    return cover_cost(count);
  }
  /// R <- R conditioned on unit u.
  void condition(Eigen::MatrixXd& r, Index u) const {
    const std::vector<Index> c = unit_columns({u});
    Eigen::MatrixXd rcc = r(c, c);
    rcc.diagonal().array() += delta_;
    const Eigen::LLT<Eigen::MatrixXd> llt(rcc);
    const Eigen::MatrixXd w = llt.matrixL().solve(Eigen::MatrixXd(r(Eigen::all, c)).transpose()).transpose();
    r.noalias() -= w * w.transpose();
  }
  /// g_u on R for any unit.
  double gain(const Eigen::MatrixXd& r, Index u) const {
    const std::vector<Index> c = unit_columns({u});
    Eigen::MatrixXd rcc = r(c, c);
    rcc.diagonal().array() += delta_;
    const Eigen::LLT<Eigen::MatrixXd> llt(rcc);
    return llt.matrixL().solve(Eigen::MatrixXd(r(Eigen::all, c)).transpose()).squaredNorm();
  }
  /// g_u on R of every single marker j (as gain(r, {j})), size = [M]: the 3x3 blocks
  /// R_{:,c}^T R_{:,c}, tr((R_cc + delta I)^{-1} R_{:,c}^T R_{:,c}).
  Eigen::VectorXd single_gains(const Eigen::MatrixXd& r) const {
    const Index m = data_.marker_count();
    Eigen::VectorXd g(m);
    for (Index j = 0; j < m; ++j) {
      const Index c[3] = {3 * j, 3 * j + 1, 3 * j + 2};
      Eigen::Matrix3d ctc;
      column_gram(r, c, 3, ctc);
      Eigen::Matrix3d rcc = r.block(3 * j, 3 * j, 3, 3);
      rcc.diagonal().array() += delta_;
      g(j) = Eigen::LLT<Eigen::Matrix3d>(rcc).solve(ctc).trace();
    }
    return g;
  }

  /// g = R_{:,c}^T R_{:,c} for the n columns c, [n, n], as column dot products, each pair once:
  /// Eigen's general product on a q x 3 or q x 6 block costs more in set-up than in arithmetic.
  template <typename Gram>
  static void column_gram(const Eigen::MatrixXd& r, const Index* c, Index n, Gram& g) {
    for (Index a = 0; a < n; ++a)
      for (Index b = a; b < n; ++b) g(a, b) = g(b, a) = r.col(c[a]).dot(r.col(c[b]));
  }


  const EvaluationData& data_;
  ConditionalVarianceOptions options_;
  std::vector<std::vector<Index>> units_;  // allowed units (forbidden ones dropped)
  std::vector<Index> fixed_units_, free_units_;  // indices into units_
  Index fixed_count_ = 0, allowed_count_ = 0;
  std::vector<Index> need_;      // per region: the minimum count
  std::vector<Index> cheapest_;  // per region: its cheapest unit's size
  bool explicit_minimum_ = false;
  double spacing_ = 0;  // min_spacing_mm
  bool frame_ = false;
  Eigen::MatrixXd s_;      // dense: S [q, q]
  Eigen::MatrixXd y_, g_;  // frame space: Y [n, q], G = Y Y^T [n, n]
  double trace_s_ = 0;     // tr S
  double delta_ = 0;
};

/// The optimised layout of K markers of `data` (ConditionalVarianceSelector(data, c, o).select(k)).
inline OptimizedLayout conditional_variance_layout(const EvaluationData& data, Index k,
                                                   const SelectionConstraints& constraints = {},
                                                   const ConditionalVarianceOptions& options = {}) {
  return ConditionalVarianceSelector(data, constraints, options).select(k);
}

}  // namespace optimark
