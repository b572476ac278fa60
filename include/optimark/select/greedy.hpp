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
// Two forms (eval/protocol.hpp): on dense evaluation data the criterion is GramCvCriterion
// below, on per-block Grams [3M, 3M]; in frame space it is FrameCvCriterion
// (select/frame_cv.hpp), the same error in its kernel form over [n, n] matrices of the training
// frames, O(n^2 3M) per block and step. Both choose the same layouts where both run
// (tests/eval/frame_space.cpp).
//
// Speed (dense): the criterion is GramCvCriterion, linear_cv_sse (gram_cv.hpp) rewritten so that a
// candidate layout of p = 3K coordinates costs O(p^3) per fold instead of O(p^2 q) (q = 3M). It
// needs the rows of C C and C T (C the training covariance, T the test Gram) at the layout's
// coordinates only: each is computed when its coordinate is first asked for and kept, O(q^2),
// so a greedy path of K markers costs O(K q^2) per fold in set-up, not the O(q^3) of the whole
// products. A greedy step scores every candidate unit in one call
// (GramCvCriterion::sse_extended): O(p^2 q) per fold for the step, then O(p^2 |J|) per fold and
// candidate unit (|J| = 3 or 6 columns), where sse() of each candidate cost O(p^3).
// docs/evaluation.md has the measured times. Same formula, same ridge; the
// forms agree to rounding (tests/select/greedy_criterion.cpp). Where C_AA is nearly singular at
// the protocol's ridge that rounding reaches 1e-5 relative (both forms, against linear_cv_sse),
// enough to turn over near-ties: on synthesize_dense(468, 232) the layouts at K = 20 and 40
// changed; on the built-in capture and the AnimFace takes none did. The CV RMSE a step reports
// (GreedyResult::cv_rmse) is the same call's value.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "frame_cv.hpp"
#include "../eval/gram_cv.hpp"
#include "../eval/nested.hpp"
#include "../eval/protocol.hpp"
#include "units.hpp"
#include "../types.hpp"

namespace optimark {

/// linear_cv_sse(grams, selected) in O(folds p^3) per layout (see the top), plus O(q^2) per fold
/// for each of its coordinates not asked for before. Per fold b, with C
/// the training covariance Gram (centred, [q, q]), m the training mean, T, t the test block's
/// Gram and sum, A the layout's coordinates, Ai = (C_AA + lambda I)^-1 and M = Ai (C C)_AA Ai,
/// the squared error of linear_fold_sse expands to
///   tr T - 2 (m.t - (Ai m_A).(C t)_A) - 2 sum(Ai o (C T)_AA) + n_t |c|^2
///   + 2 (t_A.(Ai (C m)_A) - t_A.(M m_A)) + sum(T_AA o M),
///   |c|^2 = |m|^2 - 2 (Ai m_A).(C m)_A + m_A.(M m_A),
/// c the intercept, o the elementwise product.
///
/// The products C C and C T are never formed whole: a criterion reads only their rows (and C T's
/// columns) at the coordinates of layouts it is asked about, and their small blocks within a
/// unit. Rows and a unit's 3 x 3 blocks are computed as column dot products the first time they
/// are asked for, and kept. A greedy path of K markers so costs 3 x 3K q^2 multiply-adds per fold where the
/// whole products cost 2 q^3 (at 468 markers, K = 40: an eighth), and holds three [q] rows per
/// coordinate ever asked for (3K of them on one greedy path) where the products held two [q, q]
/// matrices. The caches make a criterion unsafe to call from two threads at once (const calls,
/// GreedySelector::cv_rmse included, fill them). Its values do not depend on the order of the
/// calls: every cached entry is the same dot product whichever call computes it.
class GramCvCriterion {
 public:
  explicit GramCvCriterion(const FoldGrams& g) : GramCvCriterion(FoldGrams(g)) {}
  /// Takes the block Grams over as the folds' test Grams T instead of copying them: at 468
  /// markers each is a 16 MB [q, q] matrix, and a selector needs them no more once built.
  explicit GramCvCriterion(FoldGrams&& g) : ridge_(g.ridge) {
    for (std::size_t b = 0; b < g.gram.size(); ++b) {
      Fold f;
      f.n = double(g.total_count - g.count[b]);
      f.nt = double(g.count[b]);
      f.m = (g.total_sum - g.sum[b]) / f.n;
      f.c = g.total_gram - g.gram[b];
      f.c.noalias() -= f.n * f.m * f.m.transpose();
      f.t = std::move(g.gram[b]);  // after its last read above
      f.ts = g.sum[b];
      f.cm.noalias() = f.c * f.m;
      f.cts.noalias() = f.c * f.ts;
      f.trace_t = f.t.trace();
      f.m_ts = f.m.dot(f.ts);
      f.m_m = f.m.squaredNorm();
      const Index q = f.c.rows();
      f.cc_row.resize(std::size_t(q));
      f.ct_row.resize(std::size_t(q));
      f.ct_col.resize(std::size_t(q));
      folds_.push_back(std::move(f));
    }
  }

  /// Sum over the folds of the held-out squared 3D errors (mm^2), as linear_cv_sse.
  double sse(const std::vector<Index>& selected) const {
    const std::vector<Index> cols = detail::marker_columns(selected);
    const Index p = Index(cols.size());
    double total = 0;
    for (const Fold& f : folds_) {
      f.ensure_rows(cols);
      Eigen::MatrixXd cxx = f.c(cols, cols), ccaa(p, p), ctaa(p, p);
      for (Index r = 0; r < p; ++r)
        for (Index s = 0; s < p; ++s) {
          ccaa(r, s) = f.cc_row[std::size_t(cols[std::size_t(r)])](cols[std::size_t(s)]);
          ctaa(r, s) = f.ct_row[std::size_t(cols[std::size_t(r)])](cols[std::size_t(s)]);
        }
      const double tr = cxx.trace();
      cxx.diagonal().array() += ridge_ * (tr > 0 ? tr / double(p) : 1.0);
      const Eigen::MatrixXd ai = cxx.ldlt().solve(Eigen::MatrixXd::Identity(p, p));
      const Eigen::MatrixXd mm = ai * ccaa * ai;
      const Eigen::VectorXd ma = f.m(cols), ta = f.ts(cols), cma = f.cm(cols), ctsa = f.cts(cols);
      const Eigen::VectorXd u = ai * ma, mmx = mm * ma;
      const double c_ts = f.m_ts - u.dot(ctsa);
      const double c2 = f.m_m - 2 * u.dot(cma) + ma.dot(mmx);
      const double t2 = ai.cwiseProduct(ctaa).sum();
      const double t4 = ta.dot(ai * cma) - ta.dot(mmx);
      const double t5 = Eigen::MatrixXd(f.t(cols, cols)).cwiseProduct(mm).sum();
      total += std::max(f.trace_t - 2 * c_ts - 2 * t2 + f.nt * c2 + 2 * t4 + t5, 0.0);
    }
    return total;
  }

  /// sse(selected + units[u]) for every u, in one call: what a greedy step asks. Same value as
  /// sse() to rounding, in O(p^2 q) per fold for the call plus O(p^2 |J|) per fold and unit
  /// instead of O(p^3). How: with the test scatter about the training mean
  /// Tz = T - t m^T - m t^T + n_t m m^T and G = Tz C, a fold's squared error is
  ///   tr Tz - 2 tr(Ai' G_A'A') + tr(Ai' (C C)_A'A' Ai' Tz_A'A'),  A' = A + J (J the unit's columns).
  /// C_AA = Q diag(L) Q^T once per call turns (C_AA + lambda' I)^-1 into Q D Q^T, D = 1/(L + lambda')
  /// for the unit's own ridge lambda' (it depends on tr C_JJ); the bordered inverse is
  /// Ai' = [Q D Q^T, 0; 0, 0] + W S^-1 W^T, W = [Q D b~; -I], b~ = Q^T C_AJ, S = C_JJ + lambda' I
  /// - b~^T D b~, so every term is a trace over the p eigen-directions or a product of
  /// [p, |J|] blocks of matrices rotated by Q once per call. A unit must not repeat a marker of
  /// `selected` (greedy's candidates never do).
  std::vector<double> sse_extended(const std::vector<Index>& selected, const std::vector<std::vector<Index>>& units) const {
    if (units.empty()) return {};  // the last step of a path: nothing fits, nothing to set up
    const std::vector<Index> a = detail::marker_columns(selected);
    std::vector<std::vector<Index>> unit_cols;
    for (const auto& u : units) unit_cols.push_back(detail::marker_columns(u));
    const Index p = Index(a.size());
    std::vector<double> total(units.size(), 0.0);
    using Mat = Eigen::MatrixXd;
    for (const Fold& f : folds_) {
      const Index q = f.c.rows();
      f.ensure_rows(a);
      // Rows A of Tz, G, G^T and C C, each [p, q].
      Mat tz_a(p, q), g_a(p, q), gt_a(p, q), cc_a(p, q);
      // (Fold::tz and Fold::g vectorised over k. Evaluated entry by entry instead, the compiler
      // fuses their multiply-adds differently and the reported CV RMSE moves in its 13th digit.)
      for (Index r = 0; r < p; ++r) {
        const Index i = a[std::size_t(r)];
        const double mi = f.m(i), ti = f.ts(i), ci = f.cm(i), si = f.cts(i);
        tz_a.row(r) = (f.t.col(i) - ti * f.m - mi * f.ts + (f.nt * mi) * f.m).transpose();
        g_a.row(r) = (f.ct_col[std::size_t(i)] - ti * f.cm - mi * f.cts + (f.nt * mi) * f.cm).transpose();
        gt_a.row(r) = (f.ct_row[std::size_t(i)] - ci * f.ts - si * f.m + (f.nt * ci) * f.m).transpose();
        cc_a.row(r) = f.cc_row[std::size_t(i)].transpose();
      }
      Eigen::VectorXd lam;
      Mat qm, bq, ccq, tzq, gq, hq, cct, tzt, gtl;
      double trace_caa = 0;
      if (p > 0) {
        const Mat caa = f.c(a, a);
        trace_caa = caa.trace();
        const Eigen::SelfAdjointEigenSolver<Mat> eig(caa);
        lam = eig.eigenvalues();
        qm = eig.eigenvectors();
        bq.noalias() = qm.transpose() * f.c(a, Eigen::all);
        ccq.noalias() = qm.transpose() * cc_a;
        tzq.noalias() = qm.transpose() * tz_a;
        gq.noalias() = qm.transpose() * g_a;
        hq.noalias() = qm.transpose() * gt_a;
        cct.noalias() = ccq(Eigen::all, a) * qm;  // Q^T (C C)_AA Q
        tzt.noalias() = tzq(Eigen::all, a) * qm;  // Q^T Tz_AA Q
        gtl.noalias() = gq(Eigen::all, a) * qm;   // Q^T G_AA Q
      }
      const double trace_tz = f.trace_t - 2 * f.m_ts + f.nt * f.m_m;
      for (std::size_t u = 0; u < units.size(); ++u) {
        const std::vector<Index>& j = unit_cols[u];
        const Index pj = Index(j.size());
        const Index pa = p + pj;
        const Mat cjj = f.c(j, j);
        const double tr = trace_caa + cjj.trace();
        const double lambda = ridge_ * (tr > 0 ? tr / double(pa) : 1.0);
        // The unit's own blocks: Tz_JJ, G_JJ, (C C)_JJ.
        Mat tzjj(pj, pj), gjj(pj, pj), ccjj(pj, pj), ctjj(pj, pj);
        f.unit_blocks(j, ccjj, ctjj);
        for (Index r = 0; r < pj; ++r)
          for (Index k = 0; k < pj; ++k) {
            const Index jr = j[std::size_t(r)], jk = j[std::size_t(k)];
            tzjj(r, k) = f.tz(jr, jk);
            gjj(r, k) = f.g(jr, jk, ctjj(k, r));
          }
        Mat s = cjj;
        s.diagonal().array() += lambda;
        Mat wgw = gjj, wcw = ccjj, wtw = tzjj, wxw = Mat::Zero(pj, pj);
        double tr_mg = 0, tr_mcmt = 0;
        if (p > 0) {
          const Eigen::ArrayXd d = (lam.array() + lambda).inverse();
          const Mat bt = bq(Eigen::all, j);            // b~ = Q^T C_AJ
          const Mat uu = d.matrix().asDiagonal() * bt;  // u = D b~ (E = Q u)
          s.noalias() -= bt.transpose() * uu;
          const Mat ccj = ccq(Eigen::all, j), tzj = tzq(Eigen::all, j);
          const Mat alpha = cct * uu, beta = tzt * uu, gamma = gtl * uu;
          wgw.noalias() += uu.transpose() * gamma;
          wgw.noalias() -= uu.transpose() * gq(Eigen::all, j);
          wgw.noalias() -= hq(Eigen::all, j).transpose() * uu;
          wcw.noalias() += uu.transpose() * alpha;
          wcw.noalias() -= uu.transpose() * ccj;
          wcw.noalias() -= ccj.transpose() * uu;
          wtw.noalias() += uu.transpose() * beta;
          wtw.noalias() -= uu.transpose() * tzj;
          wtw.noalias() -= tzj.transpose() * uu;
          const Mat dbeta = d.matrix().asDiagonal() * beta, dtzj = d.matrix().asDiagonal() * tzj;
          wxw.noalias() += alpha.transpose() * dbeta;
          wxw.noalias() -= alpha.transpose() * dtzj;
          wxw.noalias() -= ccj.transpose() * dbeta;
          wxw.noalias() += ccj.transpose() * dtzj;
          tr_mg = (d * gtl.diagonal().array()).sum();
          tr_mcmt = ((d.matrix() * d.matrix().transpose()).array() * cct.array() * tzt.array()).sum();
        }
        const Eigen::LLT<Mat> si(s);
        const Mat sw = si.solve(wcw);  // S^-1 W^T CC W
        const double term2 = tr_mg + si.solve(wgw).trace();
        const double term3 = tr_mcmt + 2 * si.solve(wxw).trace() + (sw * si.solve(wtw)).trace();
        total[u] += std::max(trace_tz - 2 * term2 + term3, 0.0);
      }
    }
    return total;
  }

 private:
  struct Fold {
    Eigen::MatrixXd c, t;            // [q, q]: C, T
    Eigen::VectorXd m, ts, cm, cts;  // [q]: m, t, C m, C t
    double n = 0, nt = 0, trace_t = 0, m_ts = 0, m_m = 0;
    /// Computed on first use (empty until then), per coordinate i: (C C)(i, :) (= C c_i, C being
    /// symmetric), (C T)(i, :) (= T c_i) and (C T)(:, i) (= C t_i).
    mutable std::vector<Eigen::VectorXd> cc_row, ct_row, ct_col;
    /// The 3 x 3 blocks of markers lo <= hi that a unit reads (a marker's own, lo = hi, or a
    /// left/right pair's): cc(r, s) = (C C)(3 lo + r, 3 hi + s), lohi(r, s) = (C T)(3 lo + r,
    /// 3 hi + s), hilo(r, s) = (C T)(3 hi + r, 3 lo + s). Computed on first use.
    struct Block {
      Eigen::Matrix3d cc, lohi, hilo;
    };
    mutable std::map<std::pair<Index, Index>, Block> blocks;

    /// (C C)(i, k) and (C T)(i, k): C and T are symmetric, so each entry is a dot product of two
    /// columns. Every cached entry is computed by one of these.
    double cc_entry(Index i, Index k) const { return c.col(i).dot(c.col(k)); }
    double ct_entry(Index i, Index k) const { return c.col(i).dot(t.col(k)); }
    /// Tz(i, k), Tz = T - t m^T - m t^T + n_t m m^T: the test scatter about the training mean.
    double tz(Index i, Index k) const { return t(i, k) - ts(i) * m(k) - m(i) * ts(k) + nt * m(i) * m(k); }
    /// G(i, k), G = Tz C = (C T)^T - t (C m)^T - m (C t)^T + n_t m (C m)^T, given ct_ki = (C T)(k, i).
    double g(Index i, Index k, double ct_ki) const { return ct_ki - ts(i) * cm(k) - m(i) * cts(k) + nt * m(i) * cm(k); }

    /// Computes the rows of the coordinates `cols` not yet held, in one pass over C and T: (C C)(i, :),
    /// (C T)(i, :) and (C T)(:, i). (An Eigen product with so few columns spends most of its time
    /// packing the whole [q, q] operand, call after call; the dots read each column of C and T
    /// once per batch, and an entry's value does not depend on the batch it was computed in.)
    void ensure_rows(const std::vector<Index>& cols) const {
      std::vector<Index> missing;
      for (Index i : cols)
        if (cc_row[std::size_t(i)].size() == 0 && std::find(missing.begin(), missing.end(), i) == missing.end())
          missing.push_back(i);
      if (missing.empty()) return;
      const Index q = c.rows();
      const std::size_t s = missing.size();
      // Filled aside and moved in whole: a non-empty cc_row marks a coordinate as held, so an
      // allocation failure part-way must leave no row half-computed.
      std::vector<Eigen::VectorXd> cc_new(s, Eigen::VectorXd(q)), ct_row_new = cc_new, ct_col_new = cc_new;
      for (Index k = 0; k < q; ++k)
        for (std::size_t x = 0; x < s; ++x) {
          const Index i = missing[x];
          cc_new[x](k) = cc_entry(k, i);
          ct_row_new[x](k) = ct_entry(i, k);
          ct_col_new[x](k) = ct_entry(k, i);
        }
      for (std::size_t x = 0; x < s; ++x) {  // moves: no allocation, no throw
        const std::size_t i = std::size_t(missing[x]);
        ct_row[i] = std::move(ct_row_new[x]);
        ct_col[i] = std::move(ct_col_new[x]);
        cc_row[i] = std::move(cc_new[x]);
      }
    }
    const Block& block(Index lo, Index hi) const {
      auto it = blocks.find({lo, hi});
      if (it != blocks.end()) return it->second;
      Block x;
      for (Index r = 0; r < 3; ++r)
        for (Index s = 0; s < 3; ++s) {
          x.cc(r, s) = cc_entry(3 * lo + r, 3 * hi + s);
          x.lohi(r, s) = ct_entry(3 * lo + r, 3 * hi + s);
          x.hilo(r, s) = ct_entry(3 * hi + r, 3 * lo + s);
        }
      return blocks.emplace(std::make_pair(lo, hi), x).first->second;
    }
    /// A unit's blocks cc(r, k) = (C C)(j_r, j_k) and ct(r, k) = (C T)(j_r, j_k) (j: its
    /// coordinates, the three of each of its one or two markers in turn), one look-up per pair
    /// of its markers.
    void unit_blocks(const std::vector<Index>& j, Eigen::MatrixXd& cc, Eigen::MatrixXd& ct) const {
      const Index n = Index(j.size()) / 3;
      for (Index x = 0; x < n; ++x)
        for (Index y = 0; y < n; ++y) {
          const Index a = j[std::size_t(3 * x)] / 3, b = j[std::size_t(3 * y)] / 3;
          const Block& blk = block(std::min(a, b), std::max(a, b));
          for (Index r = 0; r < 3; ++r)
            for (Index s = 0; s < 3; ++s) {
              cc(3 * x + r, 3 * y + s) = a <= b ? blk.cc(r, s) : blk.cc(s, r);
              ct(3 * x + r, 3 * y + s) = a <= b ? blk.lohi(r, s) : blk.hilo(r, s);
            }
        }
    }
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
  /// Selection on the blocks of `data`, in its form: the per-block Grams (GramCvCriterion) when
  /// dense, the kernel form (FrameCvCriterion, select/frame_cv.hpp) in frame space.
  explicit GreedySelector(const EvaluationData& data, GreedyOptions options = {})
      : data_(data), options_(std::move(options)) {
    if (data.frame_space) {
      frame_.emplace(data);
      frames_ = data.frame_count();
    } else {
      FoldGrams g = fold_grams(data);
      frames_ = g.total_count;
      dense_.emplace(std::move(g));
    }
    set_units();
  }

  /// Dense form: selection on the blocks of `grams` only (e.g. without_block(fold_grams(data),
  /// b): the training blocks of fold b, for a nested evaluation).
  GreedySelector(const EvaluationData& data, FoldGrams grams, GreedyOptions options)
      : data_(data), options_(std::move(options)), frames_(grams.total_count) {
    dense_.emplace(std::move(grams));
    set_units();
  }

  const GreedyOptions& options() const { return options_; }
  const EvaluationData& data() const { return data_; }

  /// Cross-validated RMSE (mm) of the linear map on `selected`, over the selector's blocks.
  double cv_rmse(const std::vector<Index>& selected) const {
    return std::sqrt(sse(selected) / double(frames_ * data_.marker_count()));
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
  void set_units() {
    const Index m = data_.marker_count();
    units_ = selection_units(m, options_.pairs, options_.symmetric);
    cheapest_.assign(data_.regions.size(), std::numeric_limits<Index>::max());
    for (const auto& u : units_)
      for (Index j : u) {
        auto& c = cheapest_[std::size_t(data_.region[std::size_t(j)])];
        c = std::min(c, Index(u.size()));
      }
  }
  /// The criterion of the selector's form.
  double sse(const std::vector<Index>& selected) const { return dense_ ? dense_->sse(selected) : frame_->sse(selected); }
  std::vector<double> sse_extended(const std::vector<Index>& selected, const std::vector<std::vector<Index>>& units) const {
    return dense_ ? dense_->sse_extended(selected, units) : frame_->sse_extended(selected, units);
  }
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
    std::vector<std::size_t> candidates;
    std::vector<std::vector<Index>> trial_units;
    for (std::size_t u = 0; u < units_.size(); ++u)
      if (allowed(u)) {
        candidates.push_back(u);
        trial_units.push_back(units_[u]);
      }
    const std::vector<double> sse = sse_extended(sel, trial_units);
    for (std::size_t i = 0; i < candidates.size(); ++i)
      if (sse[i] < best_sse) {
        best_sse = sse[i];
        best = candidates[i];
      }
    return {best, std::sqrt(best_sse / double(frames_ * data_.marker_count()))};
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
  Index frames_ = 0;           // rows of every block together
  std::optional<GramCvCriterion> dense_;   // dense form: owns the block Grams
  std::optional<FrameCvCriterion> frame_;  // frame space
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
/// Dense: the inner selectors share the outer Grams (without_block). Frame space: each inner
/// selector runs on training_data(data, b), whose blocks are the other blocks.
class NestedGreedy {
 public:
  explicit NestedGreedy(const EvaluationData& data, const GreedyOptions& options = {})
      : data_(data),
        all_(data.frame_space ? nullptr : std::make_shared<const FoldGrams>(fold_grams(data))),
        errors_(data.frame_space ? FoldErrors(data) : FoldErrors(all_)) {
    for (std::size_t b = 0; b < errors_.blocks(); ++b)
      if (all_ && errors_.blocks() >= 3) {  // two blocks (two pooled captures): training_data re-cuts them
        inner_.emplace_back(data, without_block(*all_, b), options);
      } else {
        train_.push_back(std::make_unique<EvaluationData>(training_data(data, Index(b))));
        inner_.emplace_back(*train_.back(), options);
      }
  }

  NestedGreedyResult select(Index k) {
    return nested_linear(data_, [&](Index b) { return inner_[std::size_t(b)].select(k).markers; }, &errors_);
  }

 private:
  const EvaluationData& data_;
  std::shared_ptr<const FoldGrams> all_;               // dense form
  std::vector<std::unique_ptr<EvaluationData>> train_;  // frame space: each block's training data
  FoldErrors errors_;
  std::vector<GreedySelector> inner_;
};

inline NestedGreedyResult nested_greedy(const EvaluationData& data, Index k, const GreedyOptions& options = {}) {
  return NestedGreedy(data, options).select(k);
}

}  // namespace optimark
