// The fast criterion for selection: the cross-validated squared error of the linear map
// (protocol step 4b) on any layout from per-block Gram matrices, with no pass over the frames.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../support/memory.hpp"
#include "../types.hpp"
#include "protocol.hpp"

namespace optimark {

// ---- the fast criterion for selection -----------------------------------------------------------

namespace detail {
/// The displacement columns of `markers`: 3k, 3k + 1, 3k + 2 for each marker k, in order.
inline std::vector<Index> marker_columns(const std::vector<Index>& markers) {
  std::vector<Index> cols;
  cols.reserve(3 * markers.size());
  for (Index k : markers)
    for (Index a = 0; a < 3; ++a) cols.push_back(3 * k + a);
  return cols;
}
}  // namespace detail

/// Per-block Gram matrices of the displacements, so that the cross-validated squared error of
/// a linear map on any layout needs no pass over the frames (greedy.hpp).
struct FoldGrams {
  std::vector<Eigen::MatrixXd> gram;  // per block: sum over its rows of d d^T, [3M, 3M]
  std::vector<Eigen::VectorXd> sum;   // per block: sum of d, [3M]
  std::vector<Index> count;           // per block: rows
  Eigen::MatrixXd total_gram;
  Eigen::VectorXd total_sum;
  Index total_count = 0;
  double ridge = 0;
};

/// The Grams of the blocks whose boundaries are `fold_begin` (size = [F + 1]; d.fold_begin for d's own).
inline FoldGrams fold_grams(const EvaluationData& d, const std::vector<Index>& fold_begin) {
  FoldGrams g;
  g.ridge = d.protocol.ridge;
  const Index q = d.displacement.cols(), folds = Index(fold_begin.size()) - 1;
  require_memory(double(folds + 1) * double(q) * double(q) * 8.0,
                 "the per-block Gram matrices [3M, 3M] of " + std::to_string(folds) + " blocks at " +
                     std::to_string(q / 3) + " markers (the dense form)",
                 "use fewer markers, or the frame-space form (EvaluationProtocol::form; chosen by "
                 "itself above 2048 markers with fewer frames than coordinates), which needs no such matrix");
  g.total_gram.setZero(q, q);
  g.total_sum.setZero(q);
  for (Index b = 0; b < folds; ++b) {
    const Index b0 = fold_begin[std::size_t(b)], b1 = fold_begin[std::size_t(b + 1)];
    const auto rows = d.displacement.middleRows(b0, b1 - b0);
    g.gram.push_back(rows.transpose() * rows);
    g.sum.push_back(rows.colwise().sum().transpose());
    g.count.push_back(b1 - b0);
    g.total_gram += g.gram.back();
    g.total_sum += g.sum.back();
    g.total_count += b1 - b0;
  }
  return g;
}

inline FoldGrams fold_grams(const EvaluationData& d) { return fold_grams(d, d.fold_begin); }

/// Squared 3D errors (mm^2) on block b of the linear map on the layout `selected` fitted on
/// the other blocks (one term of linear_cv_sse), from the Gram matrices alone.
inline double linear_fold_sse(const FoldGrams& g, const std::vector<Index>& selected, std::size_t b) {
  const Index p = 3 * Index(selected.size());
  const std::vector<Index> cols = detail::marker_columns(selected);
  const Eigen::MatrixXd& tg = g.gram[b];
  const Eigen::VectorXd& ts = g.sum[b];
  const double n = double(g.total_count - g.count[b]), nt = double(g.count[b]);
  const Eigen::VectorXd s = g.total_sum - ts;
  Eigen::MatrixXd sxx(p, p), sxy(p, tg.cols()), txx(p, p), txy(p, tg.cols());
  Eigen::VectorXd sx(p), tx(p);
  for (Index i = 0; i < p; ++i) {
    const Index ci = cols[std::size_t(i)];
    for (Index j = 0; j < p; ++j) {
      sxx(i, j) = g.total_gram(ci, cols[std::size_t(j)]) - tg(ci, cols[std::size_t(j)]);
      txx(i, j) = tg(ci, cols[std::size_t(j)]);
    }
    sxy.row(i) = g.total_gram.row(ci) - tg.row(ci);
    txy.row(i) = tg.row(ci);
    sx(i) = s(ci);
    tx(i) = ts(ci);
  }
  const Eigen::VectorXd mx = sx / n, my = s / n;
  Eigen::MatrixXd cxx = sxx - n * mx * mx.transpose();
  const Eigen::MatrixXd cxy = sxy - n * mx * my.transpose();
  const double lambda = g.ridge * (cxx.trace() > 0 ? cxx.trace() / double(p) : 1.0);
  cxx.diagonal().array() += lambda;
  const Eigen::MatrixXd bm = cxx.ldlt().solve(cxy);
  const Eigen::VectorXd c = my - bm.transpose() * mx;
  // sum_t |y - c - B^T x|^2 over the test rows.
  const double sse = tg.trace() - 2 * c.dot(ts) - 2 * bm.cwiseProduct(txy).sum() + nt * c.squaredNorm() +
                     2 * c.dot(bm.transpose() * tx) + bm.cwiseProduct(txx * bm).sum();
  return std::max(sse, 0.0);
}

/// Cross-validated sum of squared 3D errors (mm^2) of the linear map on the layout `selected`
/// (protocol 4b), from the Gram matrices alone; equals the squared errors of evaluate_linear
/// summed (up to rounding). RMSE = sqrt(sse / (N M)).
inline double linear_cv_sse(const FoldGrams& g, const std::vector<Index>& selected) {
  double sse = 0;
  for (std::size_t b = 0; b < g.gram.size(); ++b) sse += linear_fold_sse(g, selected, b);
  return sse;
}

/// The Gram matrices of every block but b: a cross-validation inside the training blocks of
/// fold b (greedy.hpp's nested evaluation).
inline FoldGrams without_block(const FoldGrams& g, std::size_t b) {
  if (b >= g.gram.size() || g.gram.size() < 3)
    throw invalid_input("evaluate.nested", "a nested cross-validation needs at least 3 blocks and a block in range");
  FoldGrams out;
  out.ridge = g.ridge;
  out.total_gram = g.total_gram - g.gram[b];
  out.total_sum = g.total_sum - g.sum[b];
  out.total_count = g.total_count - g.count[b];
  for (std::size_t c = 0; c < g.gram.size(); ++c)
    if (c != b) {
      out.gram.push_back(g.gram[c]);
      out.sum.push_back(g.sum[c]);
      out.count.push_back(g.count[c]);
    }
  return out;
}

}  // namespace optimark
