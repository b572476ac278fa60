// Baseline layouts at a marker count K, to compare the seed method against (eval/protocol.hpp):
//   random_markers         K distinct markers drawn uniformly (seeded; splitmix64, so the same
//                          seed gives the same draw on every platform)
//   farthest_point_order   farthest-point sampling on rest positions: start at the marker
//                          farthest from the centroid, then repeatedly the marker farthest from
//                          those chosen (ties: the lower index); its first K entries are the
//                          layout at K
//   k_medoids              k-medoids on a distance matrix (here the correlation distance
//                          1 - R/3, R = PearsonSum): BUILD initialisation, then alternate
//                          (assign to the nearest medoid; each cluster's medoid becomes the
//                          member with the least total distance to its cluster) until nothing
//                          changes
//   qr_pivots              column-pivoted QR (Businger-Golub), optionally in blocks of columns
//   qr_markers             the PySensors recipe (QR pivoting on the basis modes): the top
//                          r = 3K right singular vectors of the displacement matrix [N, 3M],
//                          pivoted in blocks of a marker's 3 coordinates
// Every function returns marker indices (of the matrices given) and documents its ties.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "random.hpp"

namespace optimark {

namespace detail {
inline void check_count(Index k, Index m, const char* what) {
  if (k < 1 || k > m)
    throw invalid_input("baselines.count", std::string(what) + ": marker count " + std::to_string(k) +
                                               " outside [1, " + std::to_string(m) + "]");
}
/// QR pivoting's choice (qr_pivots, qr_pivots_downdated): the unused block of largest residual
/// norm `norm(j)`; ties within a relative 1e-12: the lower block.
template <typename Norm>
Index largest_block(const std::vector<bool>& used, Norm norm) {
  Index best = -1;
  double best_norm = -1;
  for (Index j = 0; j < Index(used.size()); ++j) {
    if (used[std::size_t(j)]) continue;
    const double n = norm(j);
    if (n > best_norm * (1 + 1e-12) + 1e-300) {
      best_norm = n;
      best = j;
    }
  }
  return best;
}
}  // namespace detail

/// K distinct markers of [0, m), uniformly (partial Fisher-Yates with splitmix64 and
/// rejection sampling), in ascending order.
inline std::vector<Index> random_markers(Index m, Index k, std::uint64_t seed) {
  detail::check_count(k, m, "random");
  std::vector<Index> p(static_cast<std::size_t>(m));
  std::iota(p.begin(), p.end(), Index(0));
  std::uint64_t state = seed;
  for (Index i = 0; i < k; ++i) {
    const std::uint64_t range = std::uint64_t(m - i);
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % range;
    std::uint64_t r;
    do r = detail::splitmix64(state);
    while (r >= limit);
    std::swap(p[std::size_t(i)], p[std::size_t(i + Index(r % range))]);
  }
  p.resize(std::size_t(k));
  std::sort(p.begin(), p.end());
  return p;
}

/// Farthest-point order of the rows of `points` (size = [M, 3], mm), its first `k` entries.
template <typename Derived>
std::vector<Index> farthest_point_order(const Eigen::MatrixBase<Derived>& points, Index k) {
  const Index m = points.rows();
  detail::check_count(k, m, "farthest");
  const Eigen::RowVector3d c = points.colwise().mean();
  std::vector<Index> out;
  Index first = 0;
  double far = -1;
  for (Index i = 0; i < m; ++i) {
    const double d = (points.row(i) - c).norm();
    if (d > far) {
      far = d;
      first = i;
    }
  }
  out.push_back(first);
  std::vector<double> nearest(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i) nearest[std::size_t(i)] = (points.row(i) - points.row(first)).norm();
  while (Index(out.size()) < k) {
    Index best = -1;
    for (Index i = 0; i < m; ++i)
      if (std::find(out.begin(), out.end(), i) == out.end() &&
          (best < 0 || nearest[std::size_t(i)] > nearest[std::size_t(best)]))
        best = i;
    out.push_back(best);
    for (Index i = 0; i < m; ++i)
      nearest[std::size_t(i)] = std::min(nearest[std::size_t(i)], (points.row(i) - points.row(best)).norm());
  }
  return out;
}

struct KMedoidsResult {
  std::vector<Index> medoids;     // in ascending order
  std::vector<Index> assignment;  // size = [M]: position in `medoids` of each point's medoid
  double cost = 0;                // sum of distances to the assigned medoid
  Index iterations = 0;
};

/// k-medoids on a symmetric distance matrix (size = [M, M], >= 0): BUILD, then alternate.
/// Ties: the lower index everywhere.
template <typename Derived>
KMedoidsResult k_medoids(const Eigen::MatrixBase<Derived>& distance, Index k, Index max_iterations = 100) {
  const Index m = distance.rows();
  if (distance.cols() != m)
    throw invalid_input("baselines.distance", "k-medoids needs a square distance matrix, got [" + std::to_string(m) +
                                                  ", " + std::to_string(distance.cols()) + "]");
  detail::check_count(k, m, "k-medoids");
  const auto d = [&](Index i, Index j) { return double(distance(i, j)); };
  std::vector<Index> med;
  std::vector<double> near(std::size_t(m), std::numeric_limits<double>::infinity());
  // BUILD: the point with the least total distance, then the point that reduces the cost most.
  while (Index(med.size()) < k) {
    Index best = -1;
    double best_gain = -std::numeric_limits<double>::infinity();
    for (Index c = 0; c < m; ++c) {
      if (std::find(med.begin(), med.end(), c) != med.end()) continue;
      double gain = 0;
      for (Index i = 0; i < m; ++i) {
        const double cur = near[std::size_t(i)];
        gain += std::isinf(cur) ? -d(i, c) : std::max(0.0, cur - d(i, c));
      }
      if (gain > best_gain) {
        best_gain = gain;
        best = c;
      }
    }
    med.push_back(best);
    for (Index i = 0; i < m; ++i) near[std::size_t(i)] = std::min(near[std::size_t(i)], d(i, best));
  }
  KMedoidsResult r;
  std::vector<Index> assign(static_cast<std::size_t>(m));
  const auto do_assign = [&]() {
    for (Index i = 0; i < m; ++i) {
      Index b = 0;
      for (Index c = 1; c < k; ++c)
        if (d(i, med[std::size_t(c)]) < d(i, med[std::size_t(b)]) ||
            (d(i, med[std::size_t(c)]) == d(i, med[std::size_t(b)]) && med[std::size_t(c)] < med[std::size_t(b)]))
          b = c;
      assign[std::size_t(i)] = b;
    }
  };
  for (r.iterations = 0; r.iterations < max_iterations; ++r.iterations) {
    do_assign();
    bool changed = false;
    for (Index c = 0; c < k; ++c) {
      Index best = med[std::size_t(c)];
      double best_cost = std::numeric_limits<double>::infinity();
      for (Index x = 0; x < m; ++x) {
        if (assign[std::size_t(x)] != c) continue;
        double cost = 0;
        for (Index i = 0; i < m; ++i)
          if (assign[std::size_t(i)] == c) cost += d(i, x);
        if (cost < best_cost) {
          best_cost = cost;
          best = x;
        }
      }
      if (best != med[std::size_t(c)]) {
        med[std::size_t(c)] = best;
        changed = true;
      }
    }
    if (!changed) break;
  }
  // Ascending medoids, assignment renumbered.
  std::vector<Index> order(static_cast<std::size_t>(k));
  std::iota(order.begin(), order.end(), Index(0));
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return med[std::size_t(a)] < med[std::size_t(b)]; });
  std::vector<Index> rank(static_cast<std::size_t>(k));
  for (Index i = 0; i < k; ++i) {
    r.medoids.push_back(med[std::size_t(order[std::size_t(i)])]);
    rank[std::size_t(order[std::size_t(i)])] = i;
  }
  do_assign();
  for (Index i = 0; i < m; ++i) {
    r.assignment.push_back(rank[std::size_t(assign[std::size_t(i)])]);
    r.cost += d(i, med[std::size_t(assign[std::size_t(i)])]);
  }
  return r;
}

/// Column-pivoted QR, greedily: repeatedly the block of `block` consecutive columns of `a`
/// (block j = columns [j block, (j+1) block)) with the largest residual norm (Frobenius; ties:
/// the lower block), then its columns are projected out of every other column. With block = 1
/// this is Businger-Golub pivoting (the pivots of Eigen's ColPivHouseholderQR). Returns the
/// first `k` blocks chosen.
template <typename Derived>
std::vector<Index> qr_pivots(const Eigen::MatrixBase<Derived>& a, Index k, Index block = 1) {
  if (block < 1 || a.cols() % block != 0)
    throw invalid_input("baselines.block", "QR pivoting: " + std::to_string(a.cols()) +
                                               " columns do not split into blocks of " + std::to_string(block));
  const Index blocks = a.cols() / block;
  detail::check_count(k, blocks, "qr");
  Eigen::MatrixXd r = a.template cast<double>();
  std::vector<Index> out;
  std::vector<bool> used(std::size_t(blocks), false);
  const double scale = std::max(r.norm(), 1e-300);
  for (Index step = 0; step < k; ++step) {
    const Index best = detail::largest_block(used, [&](Index j) { return r.middleCols(j * block, block).squaredNorm(); });
    out.push_back(best);
    used[std::size_t(best)] = true;
    // Orthonormal basis of the chosen block's residual (modified Gram-Schmidt), projected out.
    for (Index c = 0; c < block; ++c) {
      Eigen::VectorXd q = r.col(best * block + c);
      const double qn = q.norm();
      if (qn <= 1e-13 * scale) continue;
      q /= qn;
      r -= q * (q.transpose() * r);
    }
  }
  return out;
}

/// qr_pivots(rows.transpose(), k, block) for a wide matrix given by its rows (size = [q, r]: row
/// i of `rows` is column i of the matrix pivoted), without updating the residual: the residual
/// norms are downdated instead. Each step takes the block of largest residual norm (the same
/// rule and ties as qr_pivots), orthonormalises its residual columns against the directions
/// chosen so far (modified Gram-Schmidt, twice), and subtracts their squared projections
/// (one [q, r] x [r, block] product) from every column's residual norm; a norm that falls below
/// 1e-8 of its value when last computed is recomputed from its column (LAPACK's guard against
/// the downdate's cancellation). O(k q r) reading `rows` once per step, where qr_pivots updates the whole
/// [r, q] residual block by block: at 35,709 markers and K = 40 (r = 120) 1.2 s against 14 s.
/// The same pivots but for near-ties within rounding (tests/eval/frame_space.cpp); the QR method
/// uses it in frame space, qr_pivots in the dense form.
template <typename Derived>
std::vector<Index> qr_pivots_downdated(const Eigen::MatrixBase<Derived>& rows, Index k, Index block = 1) {
  const Index q = rows.rows(), r = rows.cols();
  if (block < 1 || q % block != 0)
    throw invalid_input("baselines.block", "QR pivoting: " + std::to_string(q) + " columns do not split into blocks of " +
                                               std::to_string(block));
  const Index blocks = q / block;
  detail::check_count(k, blocks, "qr");
  const Eigen::MatrixXd& a = rows.derived();
  const Eigen::VectorXd start = a.rowwise().squaredNorm();
  Eigen::VectorXd norm2 = start, ref = start;  // ref: each norm when last computed from its column
  Eigen::MatrixXd basis(r, 0);  // the chosen directions, orthonormal columns
  std::vector<Index> out;
  std::vector<bool> used(std::size_t(blocks), false);
  const double scale = std::max(std::sqrt(start.sum()), 1e-300);
  const auto residual = [&](Index col) {  // column col of the matrix minus its projection on the basis
    Eigen::VectorXd v = a.row(col).transpose();
    for (int pass = 0; pass < 2; ++pass) v -= basis * (basis.transpose() * v);
    return v;
  };
  for (Index step = 0; step < k; ++step) {
    const Index best = detail::largest_block(used, [&](Index j) { return norm2.segment(j * block, block).sum(); });
    out.push_back(best);
    used[std::size_t(best)] = true;
    if (step + 1 == k) break;
    const Index before = basis.cols();
    for (Index c = 0; c < block; ++c) {
      Eigen::VectorXd v = residual(best * block + c);
      const double vn = v.norm();
      if (vn <= 1e-13 * scale) continue;
      basis.conservativeResize(Eigen::NoChange, basis.cols() + 1);
      basis.col(basis.cols() - 1) = v / vn;
    }
    const Index added = basis.cols() - before;
    if (added == 0) continue;
    const Eigen::MatrixXd proj = a * basis.rightCols(added);  // [q, added]
    norm2 -= proj.rowwise().squaredNorm();
    for (Index i = 0; i < q; ++i)
      if (norm2(i) < 1e-8 * ref(i) && !used[std::size_t(i / block)]) ref(i) = norm2(i) = residual(i).squaredNorm();
  }
  return out;
}

/// The thin right singular vectors V [q, n] of a wide matrix X [n, q] (n <= q), in descending
/// order of the singular values, through a QR of the tall transpose: X^T = Q R (Householder,
/// O(q n^2) in blocked products), R^T = U S W^T (an n x n SVD by `Svd`), so X = U S (Q W)^T and
/// V = Q W. The same subspaces as `Svd` on X itself, which bidiagonalises the whole [q, n]
/// transpose with level-2 Householder steps instead (measured in bench_select: BM_WideSvd).
template <typename Svd = Eigen::BDCSVD<Eigen::MatrixXd>, typename Derived>
Eigen::MatrixXd wide_right_singular_vectors(const Eigen::MatrixBase<Derived>& x) {
  const Index n = x.rows(), q = x.cols();
  if (n > q)
    throw invalid_input("baselines.size", "the QR route to the right singular vectors needs a wide matrix, got [" +
                                              std::to_string(n) + ", " + std::to_string(q) + "]");
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(x.transpose());
  const Eigen::MatrixXd rt = qr.matrixQR().topRows(n).template triangularView<Eigen::Upper>().transpose();
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(q, n);
  v.topRows(n) = Svd(rt, Eigen::ComputeThinV).matrixV();
  v.applyOnTheLeft(qr.householderQ());
  return v;
}

/// QR sensor placement on displacements (size = [N, 3M], column 3m + a): the top
/// r = min(3K, rank) right singular vectors V_r (size = [3M, r]) and QR pivoting of V_r^T in
/// blocks of 3 (one marker). `svd_v` may pass the V of a precomputed SVD (all columns);
/// `downdated` pivots by qr_pivots_downdated (frame space) instead of qr_pivots.
/// A template only so that the translation units that never call it do not compile Eigen's
/// BDCSVD (about 20 s of compile time per unit with GCC 12).
template <typename MatrixType = Eigen::MatrixXd>
std::vector<Index> qr_markers(const MatrixType& displacement, Index k, const Eigen::MatrixXd* svd_v = nullptr,
                              bool downdated = false) {
  if (displacement.cols() % 3 != 0)
    throw invalid_input("baselines.size", "displacements must have 3 columns per marker, got " +
                                              std::to_string(displacement.cols()));
  detail::check_count(k, displacement.cols() / 3, "qr");
  Eigen::MatrixXd v;
  if (svd_v) v = *svd_v;
  else v = Eigen::BDCSVD<Eigen::MatrixXd>(displacement, Eigen::ComputeThinV).matrixV();
  const Index r = std::min<Index>(3 * k, v.cols());
  if (downdated) return qr_pivots_downdated(Eigen::MatrixXd(v.leftCols(r)), k, 3);
  return qr_pivots(v.leftCols(r).transpose(), k, 3);
}

}  // namespace optimark
