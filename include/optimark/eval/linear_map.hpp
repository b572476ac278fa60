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

/// Protocol step 4b and 5 for the layout `selected` (indices into d.markers), frame by frame.
inline ReconstructionReport evaluate_linear(const EvaluationData& d, const std::vector<Index>& selected) {
  detail::check_selection(d, selected);
  const Eigen::MatrixXd x = detail::selected_columns(d.displacement, selected);
  std::vector<std::vector<double>> errors(d.regions.size());
  for (Index b = 0; b < d.protocol.folds; ++b) {
    const Index b0 = d.fold_begin[std::size_t(b)], b1 = d.fold_begin[std::size_t(b + 1)];
    const LinearMap f = fit_linear_map(detail::rows_outside(x, b0, b1), detail::rows_outside(d.displacement, b0, b1),
                                       d.protocol.ridge);
    const Eigen::MatrixXd est = (x.middleRows(b0, b1 - b0) * f.coefficients).rowwise() + f.intercept;
    detail::add_errors(d, d.displacement.middleRows(b0, b1 - b0), est, errors);
  }
  return detail::report_from(d, errors);
}

}  // namespace optimark
