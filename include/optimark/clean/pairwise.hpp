// Gaps (missing samples), kept: pairwise-complete correlation, the second explicit, reported
// alternative to method.md's listwise deletion (the first is clean/gap_fill.hpp). Each pair's
// correlation is taken over the frames where both are present (pandas' and R's
// "pairwise.complete.obs"), centred on that pair's own means.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "../types.hpp"

namespace optimark {

/// Pearson correlation of the columns of X (size = [N, m], NaN = missing), each pair over the
/// rows where both are present, centred on that pair's means. A pair with fewer than 2 common
/// rows, or constant over them, correlates 0 (the zero-variance rule); the diagonal is 1;
/// results are clamped to [-1, 1]. O(N m^2), accumulated in double.
template <typename Derived>
Matrix<typename Derived::Scalar> pearson_pairwise_complete(const Eigen::MatrixBase<Derived>& X,
                                                           Index* min_common_rows = nullptr) {
  using Scalar = typename Derived::Scalar;
  const Index n = X.rows(), m = X.cols();
  Matrix<Scalar> R = Matrix<Scalar>::Identity(m, m);
  Index fewest = n;
  for (Index i = 0; i < m; ++i)
    for (Index j = i + 1; j < m; ++j) {
      double si = 0, sj = 0;
      Index k = 0;
      bool vary_i = false, vary_j = false;  // exact zero-variance test, as in pearson()
      double first_i = 0, first_j = 0;
      for (Index t = 0; t < n; ++t)
        if (std::isfinite(double(X(t, i))) && std::isfinite(double(X(t, j)))) {
          if (k == 0) {
            first_i = double(X(t, i));
            first_j = double(X(t, j));
          }
          vary_i = vary_i || double(X(t, i)) != first_i;
          vary_j = vary_j || double(X(t, j)) != first_j;
          si += double(X(t, i));
          sj += double(X(t, j));
          ++k;
        }
      fewest = std::min(fewest, k);
      double r = 0;
      if (k >= 2 && vary_i && vary_j) {
        const double mi = si / double(k), mj = sj / double(k);
        double cij = 0, cii = 0, cjj = 0;
        for (Index t = 0; t < n; ++t)
          if (std::isfinite(double(X(t, i))) && std::isfinite(double(X(t, j)))) {
            const double di = double(X(t, i)) - mi, dj = double(X(t, j)) - mj;
            cij += di * dj;
            cii += di * di;
            cjj += dj * dj;
          }
        if (cii > 0 && cjj > 0) r = std::clamp(cij / std::sqrt(cii * cjj), -1.0, 1.0);
      }
      R(i, j) = R(j, i) = Scalar(r);
    }
  if (min_common_rows) *min_common_rows = m > 1 ? fewest : n;
  return R;
}

}  // namespace optimark
