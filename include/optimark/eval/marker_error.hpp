// Where a layout fails: each marker's held-out error of the linear map (protocol step 4b),
// block by block as evaluate_linear computes it, summed per marker instead of pooled. The
// viewer's evaluate page colours the face with it. Per marker j:
//   rmse_j = sqrt( sum_t |d_j(t) - est_j(t)|^2 / N ),  t over every block's test frames,
// so that sqrt( sum_j rmse_j^2 / M ) is the pooled RMSE of evaluate_linear (one layout) or of
// nested_linear (a layout per block), to rounding (tests/eval/marker_error.cpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "linear_map.hpp"
#include "protocol.hpp"
#include "statistics.hpp"

namespace optimark {

/// Per evaluated marker, size = [M], mm: the held-out RMSE when block b is reconstructed from
/// the layout `layout_of(b)` (indices into d.markers; the same layout for every block gives
/// evaluate_linear's errors, each fold's own gives nested_linear's). Memory O(N M) beyond `d`.
template <typename LayoutOf>
Eigen::VectorXd marker_rmse(const EvaluationData& d, LayoutOf&& layout_of) {
  const Index m = d.marker_count(), n = d.frame_count();
  Eigen::VectorXd sse = Eigen::VectorXd::Zero(m);
  const Eigen::RowVectorXd column_sum =
      d.frame_space ? Eigen::RowVectorXd(d.displacement.colwise().sum()) : Eigen::RowVectorXd();
  for (Index b = 0; b < d.protocol.folds; ++b) {
    const std::vector<Index> selected = layout_of(b);
    detail::check_selection(d, selected);
    const Eigen::MatrixXd x = detail::selected_columns(d.displacement, selected);
    const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
    Eigen::MatrixXd est;
    if (d.frame_space) est = detail::kernel_estimate(d, x, column_sum, b0, b1, d.protocol.ridge);
    else {
      const LinearMap f = fit_linear_map(detail::rows_outside(x, b0, b1), detail::rows_outside(d.displacement, b0, b1),
                                         d.protocol.ridge);
      est = (x.middleRows(b0, b1 - b0) * f.coefficients).rowwise() + f.intercept;
    }
    est -= d.displacement.middleRows(b0, b1 - b0);
    for (Index j = 0; j < m; ++j) sse(j) += est.middleCols(3 * j, 3).squaredNorm();
  }
  return (sse / double(std::max<Index>(n, 1))).cwiseSqrt();
}

}  // namespace optimark
