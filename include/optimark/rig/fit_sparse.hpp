// The sparse driving model's per-vertex step: forward selection of at most P layout markers
// for one vertex, by training fit, and the ridge fit on them.
//
// For one vertex with centred training displacements y (size = [n, 3]) and the centred marker
// displacements X (size = [n, 3K]), with G = X^T X, b = X^T y (size = [3K, 3]) and
// A = G + lambda I, the ridge objective on a marker set S (each marker = its 3 axis columns) is
//     F(S) = min_B |y - X_S B|^2 + lambda |B|^2 = y^T y - tr(b_S^T A_SS^-1 b_S).
// Forward selection adds, P times, the marker that lowers F the most (ties: the lower marker
// index); it stops early when no marker lowers F (a vertex that does not move selects none).
// A marker's 3 columns enter together, so a vertex's x, y and z share one marker set.
//
// The fast form keeps the Schur complement of A on the chosen columns (a Cholesky row block
// per chosen marker), so a step costs O(|S| K) per vertex instead of a solve per candidate;
// select_markers_naive is the definition (a solve of A_{S+j} per candidate), the reference it is
// tested against. Both return the coefficients from one direct solve of A_SS B = b_S.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {

/// One vertex's markers and coefficients.
struct SparseSelection {
  std::vector<Index> markers;    // chosen layout markers, in the order chosen (at most P)
  Eigen::MatrixXd coefficients;  // size = [3 |markers|, 3]: row 3i + a = marker i's axis a
  double objective = 0;          // tr(b_S^T A_SS^-1 b_S): the fit gained (F = y^T y - objective)
};

namespace detail {
inline void check_selection_input(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b, Index p) {
  if (a.rows() != a.cols() || a.rows() % 3 != 0 || b.rows() != a.rows() || b.cols() != 3)
    throw invalid_input("rig.selection", "forward selection needs A [3K, 3K] and b [3K, 3], got A [" +
                                             std::to_string(a.rows()) + ", " + std::to_string(a.cols()) + "] and b [" +
                                             std::to_string(b.rows()) + ", " + std::to_string(b.cols()) + "]");
  if (p < 0) throw invalid_input("rig.max_markers", "at most P markers per vertex: P must be >= 0, got " + std::to_string(p));
}

/// A_SS B = b_S for the chosen markers; the fit gained tr(b_S^T B).
inline void solve_selected(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b, SparseSelection& s) {
  const Index n = 3 * Index(s.markers.size());
  std::vector<Index> cols;
  for (Index m : s.markers)
    for (Index c = 0; c < 3; ++c) cols.push_back(3 * m + c);
  if (n == 0) {
    s.coefficients.resize(0, 3);
    s.objective = 0;
    return;
  }
  const Eigen::MatrixXd ass = a(cols, cols), bs = b(cols, Eigen::all);
  s.coefficients = ass.ldlt().solve(bs);
  s.objective = (bs.transpose() * s.coefficients).trace();
}

/// tr(r^T D^-1 r) for a 3 x 3 block D (positive definite; 0 when it is not: a marker with no
/// motion left to explain adds nothing).
inline double block_gain(const Eigen::Matrix3d& d, const Eigen::Matrix3d& r) {
  const Eigen::LLT<Eigen::Matrix3d> llt(d);
  if (llt.info() != Eigen::Success) return 0;
  return (r.transpose() * llt.solve(r)).trace();
}
}  // namespace detail

/// Forward selection of at most `p` markers for one vertex (the rule at the top): `a` = G +
/// lambda I (size = [3K, 3K]), `b` = X^T y (size = [3K, 3]).
inline SparseSelection select_markers(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b, Index p) {
  detail::check_selection_input(a, b, p);
  const Index k = a.rows() / 3, steps = std::min(p, k);
  SparseSelection s;
  // v: the chosen markers' Cholesky rows, L^-1 A_{S,:} (size = [3|S|, 3K]); r = b - v^T L^-1 b_S,
  // the residual right-hand side; diag[j] = (A / S)_jj, the Schur complement's 3 x 3 blocks.
  Eigen::MatrixXd v(3 * steps, 3 * k), r = b;
  std::vector<Eigen::Matrix3d> diag(static_cast<std::size_t>(k));
  for (Index j = 0; j < k; ++j) diag[std::size_t(j)] = a.block<3, 3>(3 * j, 3 * j);
  std::vector<char> taken(static_cast<std::size_t>(k), 0);
  for (Index step = 0; step < steps; ++step) {
    Index best = -1;
    double gain = 0;
    for (Index j = 0; j < k; ++j) {
      if (taken[std::size_t(j)]) continue;
      const double g = detail::block_gain(diag[std::size_t(j)], r.block<3, 3>(3 * j, 0));
      if (g > gain) {  // strict: ties keep the lower index
        gain = g;
        best = j;
      }
    }
    if (best < 0) break;
    const Index rows = 3 * step;
    Eigen::MatrixXd row = a.middleRows(3 * best, 3);  // (A / S)_{best, :}
    if (rows > 0) row.noalias() -= v.topRows(rows).middleCols(3 * best, 3).transpose() * v.topRows(rows);
    const Eigen::LLT<Eigen::Matrix3d> llt(Eigen::Matrix3d(row.middleCols(3 * best, 3)));
    if (llt.info() != Eigen::Success) break;
    v.middleRows(rows, 3) = llt.matrixL().solve(row);
    const Eigen::Matrix3d z = llt.matrixL().solve(Eigen::Matrix3d(r.middleRows(3 * best, 3)));
    r.noalias() -= v.middleRows(rows, 3).transpose() * z;
    for (Index j = 0; j < k; ++j) {
      const auto nj = v.block<3, 3>(rows, 3 * j);
      diag[std::size_t(j)].noalias() -= nj.transpose() * nj;
    }
    taken[std::size_t(best)] = 1;
    s.markers.push_back(best);
  }
  detail::solve_selected(a, b, s);
  return s;
}

/// The definition: at each step every candidate's F(S + j) from a solve of A on S + j; the
/// largest fit gained wins (ties: the lower index), and nothing is added when no candidate
/// gains. The reference select_markers is tested against.
inline SparseSelection select_markers_naive(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                                            Index p) {
  detail::check_selection_input(a, b, p);
  const Index k = a.rows() / 3;
  SparseSelection s;
  detail::solve_selected(a, b, s);
  for (Index step = 0; step < std::min(p, k); ++step) {
    Index best = -1;
    double objective = s.objective;
    for (Index j = 0; j < k; ++j) {
      bool taken = false;
      for (Index m : s.markers) taken = taken || m == j;
      if (taken) continue;
      SparseSelection t = s;
      t.markers.push_back(j);
      detail::solve_selected(a, b, t);
      if (t.objective > objective) {
        objective = t.objective;
        best = j;
      }
    }
    if (best < 0) break;
    s.markers.push_back(best);
    detail::solve_selected(a, b, s);
  }
  return s;
}

}  // namespace optimark
