// Shared by the eval tests: a capture where the answer is known, and the linear map's error
// by its definition, one frame at a time.
#pragma once

#include <Eigen/Core>
#include <optimark/eval/linear_map.hpp>
#include <optimark/eval/protocol.hpp>

#include <random>
#include <string>
#include <vector>

using namespace optimark;

namespace eval_support {
/// T frames; markers 0..2 move independently (smooth random), markers 3.. are fixed linear
/// combinations of them (plus an offset), so three markers explain everything.
inline Capture combination_capture(Index frames, Index extra, unsigned seed, double noise = 0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Capture c;
  c.source = "combination";
  const Index m = 3 + extra;
  for (Index j = 0; j < m; ++j) c.marker_names.push_back("m" + std::to_string(j));
  c.positions.resize(frames, 3 * m);
  Eigen::MatrixXd mix(3 * extra, 9);
  for (Index i = 0; i < mix.size(); ++i) mix(i) = n(rng);
  Eigen::VectorXd state = Eigen::VectorXd::Zero(9);
  for (Index t = 0; t < frames; ++t) {
    for (Index i = 0; i < 9; ++i) state(i) = 0.9 * state(i) + n(rng);
    for (Index j = 0; j < 3; ++j)
      for (Index a = 0; a < 3; ++a) c.positions(t, 3 * j + a) = 10.0 * double(j) + a + state(3 * j + a);
    const Eigen::VectorXd y = mix * state;
    for (Index j = 0; j < extra; ++j)
      for (Index a = 0; a < 3; ++a) c.positions(t, 3 * (3 + j) + a) = 50.0 + double(j) + y(3 * j + a) + noise * n(rng);
  }
  return c;
}
/// Squared errors on the rows of block `test` of the linear map on `sel` fitted on every row
/// outside the blocks in `out` -- the definition, one frame at a time.
inline double definition_block_sse(const EvaluationData& d, const std::vector<Index>& sel, Index test,
                            const std::vector<Index>& out) {
  std::vector<Index> train;
  for (Index t = 0; t < d.frame_count(); ++t) {
    bool keep = true;
    for (Index b : out) keep = keep && !(t >= d.fold_begin[std::size_t(b)] && t < d.fold_begin[std::size_t(b + 1)]);
    if (keep) train.push_back(t);
  }
  Eigen::MatrixXd x(Index(train.size()), 3 * Index(sel.size())), y(Index(train.size()), d.displacement.cols());
  for (std::size_t i = 0; i < train.size(); ++i) {
    y.row(Index(i)) = d.displacement.row(train[i]);
    for (std::size_t k = 0; k < sel.size(); ++k)
      x.block<1, 3>(Index(i), 3 * Index(k)) = d.displacement.block<1, 3>(train[i], 3 * sel[k]);
  }
  const LinearMap f = fit_linear_map(x, y, d.protocol.ridge);
  double sse = 0;
  for (Index t = d.fold_begin[std::size_t(test)]; t < d.fold_begin[std::size_t(test + 1)]; ++t) {
    Eigen::RowVectorXd xt(3 * Index(sel.size()));
    for (std::size_t k = 0; k < sel.size(); ++k) xt.segment<3>(3 * Index(k)) = d.displacement.block<1, 3>(t, 3 * sel[k]);
    sse += (d.displacement.row(t) - (xt * f.coefficients + f.intercept)).squaredNorm();
  }
  return sse;
}
}  // namespace eval_support
using eval_support::combination_capture;
using eval_support::definition_block_sse;
