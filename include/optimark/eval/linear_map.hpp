// Evaluation protocol step 4b: the ridge-regularised linear map from the layout markers' displacements
// to every marker's, fitted on the training blocks and tested frame by frame on the held-out one.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "protocol.hpp"
#include "statistics.hpp"

namespace optimark {

/// The fitted linear map of protocol step 4b: y = intercept + x B.
struct LinearMap {
  Eigen::MatrixXd coefficients;  // B, size = [3K, 3M]
  Eigen::RowVectorXd intercept;  // size = [3M]
  double lambda = 0;             // the absolute ridge term used
};

/// Fits y = c + x B on rows of `x` (size = [n, p]) and `y` (size = [n, q]) with the relative
/// ridge term (protocol step 4b).
template <typename DX, typename DY>
LinearMap fit_linear_map(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DY>& y, double ridge) {
  if (x.rows() != y.rows() || x.rows() < 1)
    throw invalid_input("evaluate.fit", "fit_linear_map: x has " + std::to_string(x.rows()) + " rows, y " +
                                            std::to_string(y.rows()));
  const Eigen::RowVectorXd mx = x.colwise().mean(), my = y.colwise().mean();
  const Eigen::MatrixXd xc = x.rowwise() - mx, yc = y.rowwise() - my;
  Eigen::MatrixXd g = xc.transpose() * xc;
  LinearMap f;
  f.lambda = ridge * (g.trace() > 0 ? g.trace() / double(g.rows()) : 1.0);
  g.diagonal().array() += f.lambda;
  f.coefficients = g.ldlt().solve(xc.transpose() * yc);
  f.intercept = my - mx * f.coefficients;
  return f;
}

namespace detail {
/// Frame space: the fitted map's estimate of block [b0, b1)'s displacements in kernel form,
/// est = my + H (D_R - my), H = Ex Xc^T (Xc Xc^T + lambda I)^-1 [n_t, n_r] (the identity
/// (Xc^T Xc + lambda I)^-1 Xc^T = Xc^T (Xc Xc^T + lambda I)^-1, as select/frame_cv.hpp). It
/// costs O(n_t n_r 3M) where the map B [3K, 3M] costs O(3K n_r 3M) and two copies of the
/// training rows [n_r, 3M]; same map, so the same estimate to rounding.
inline Eigen::MatrixXd kernel_estimate(const EvaluationData& d, const Eigen::MatrixXd& x, const Eigen::RowVectorXd& column_sum,
                                       Index b0, Index b1, double ridge) {
  const Eigen::MatrixXd& disp = d.displacement;
  const Index n = disp.rows(), nt = b1 - b0, nr = n - nt;
  Eigen::MatrixXd xc = rows_outside(x, b0, b1);
  const Eigen::RowVectorXd mx = xc.colwise().mean();
  xc.rowwise() -= mx;
  const Eigen::MatrixXd xt = x.middleRows(b0, nt).rowwise() - mx;
  const double tr = xc.squaredNorm();
  Eigen::MatrixXd k = xc * xc.transpose();
  k.diagonal().array() += ridge * (tr > 0 ? tr / double(x.cols()) : 1.0);
  const Eigen::MatrixXd h = k.llt().solve(xc * xt.transpose()).transpose();  // [n_t, n_r]
  const Eigen::RowVectorXd my = (column_sum - disp.middleRows(b0, nt).colwise().sum()) / double(nr);
  Eigen::MatrixXd est = (Eigen::VectorXd::Ones(nt) - h.rowwise().sum()) * my;
  if (b0 > 0) est.noalias() += h.leftCols(b0) * disp.topRows(b0);
  if (b1 < n) est.noalias() += h.rightCols(n - b1) * disp.bottomRows(n - b1);
  return est;
}
}  // namespace detail

/// Protocol step 4b and 5 for the layout `selected` (indices into d.markers), frame by frame.
/// Dense form: the map B fitted per block (fit_linear_map); frame space: the same map's
/// estimate in kernel form (detail::kernel_estimate).
inline ReconstructionReport evaluate_linear(const EvaluationData& d, const std::vector<Index>& selected) {
  detail::check_selection(d, selected);
  const Eigen::MatrixXd x = detail::selected_columns(d.displacement, selected);
  std::vector<std::vector<double>> errors = detail::region_errors(d, d.frame_count());
  const Eigen::RowVectorXd column_sum = d.frame_space ? Eigen::RowVectorXd(d.displacement.colwise().sum()) : Eigen::RowVectorXd();
  for (Index b = 0; b < d.protocol.folds; ++b) {
    const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
    if (d.frame_space) {
      detail::add_errors(d, d.displacement.middleRows(b0, b1 - b0),
                         detail::kernel_estimate(d, x, column_sum, b0, b1, d.protocol.ridge), errors);
      continue;
    }
    const LinearMap f = fit_linear_map(detail::rows_outside(x, b0, b1), detail::rows_outside(d.displacement, b0, b1),
                                       d.protocol.ridge);
    const Eigen::MatrixXd est = (x.middleRows(b0, b1 - b0) * f.coefficients).rowwise() + f.intercept;
    detail::add_errors(d, d.displacement.middleRows(b0, b1 - b0), est, errors);
  }
  return detail::report_from(d, errors);
}

}  // namespace optimark
