// Method steps 3-5: per-axis Pearson correlation, its consolidation by a metric policy, and
// the mean off-diagonal correlation.
//
// A metric policy consolidates the three per-axis correlation matrices of a region:
//
//   struct Metric {
//     static constexpr const char* name;              // as written in reports / on the CLI
//     template <typename Scalar> using result_type = ...;
//     template <typename Scalar>
//     result_type<Scalar> consolidate(AxisCorrelations<Scalar> r) const;
//   };
//
// PearsonSum (the paper's, default) gives R = r^x + r^y + r^z (diagonal 3), PearsonMean the
// mean over axes (diagonal 1), PearsonPerAxis the three matrices themselves. Clustering needs
// one matrix, so layouts accept metrics whose result_type is Matrix<Scalar>
// (is_consolidating_metric).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "covariance.hpp"
#include "sample.hpp"

namespace optimark {

/// r^x, r^y, r^z of a region: each size = [m, m], entries in [-1, 1], diagonal 1.
template <typename Scalar>
using AxisCorrelations = std::array<Matrix<Scalar>, 3>;

/// Pearson correlation of the columns of one axis matrix X (size = [N, m], mm) through a
/// covariance kernel. Zero-variance rule (method.md step 3): a column whose samples are all
/// equal (compared exactly, in Scalar) correlates 0 with every other column and 1 with itself.
/// Results are clamped to [-1, 1].
template <typename Derived, typename Kernel>
Matrix<typename Derived::Scalar> pearson(const Eigen::MatrixBase<Derived>& X, Kernel& kernel) {
  using Scalar = typename Derived::Scalar;
  const Index m = X.cols();
  Matrix<Scalar> C;
  kernel.compute(X, C);
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> inv_sigma(m);
  for (Index j = 0; j < m; ++j) {
    const bool constant = X.rows() == 0 || X.col(j).maxCoeff() == X.col(j).minCoeff();
    inv_sigma(j) = (constant || !(C(j, j) > Scalar(0))) ? Scalar(0) : Scalar(1) / std::sqrt(C(j, j));
  }
  for (Index j = 0; j < m; ++j)
    for (Index i = 0; i < m; ++i)
      C(i, j) = std::clamp(C(i, j) * inv_sigma(i) * inv_sigma(j), Scalar(-1), Scalar(1));
  C.diagonal().setOnes();
  return C;
}

/// True when Kernel offers a fused three-axis path,
/// `AxisCorrelations<Scalar> fused_correlation(const RegionSample<Scalar>&)` (same rules as
/// pearson(): zero-variance rule, clamping), which pearson_per_axis then uses.
template <typename Kernel, typename Scalar, typename = void>
struct has_fused_correlation : std::false_type {};
template <typename Kernel, typename Scalar>
struct has_fused_correlation<
    Kernel, Scalar,
    std::void_t<decltype(std::declval<Kernel&>().fused_correlation(std::declval<const RegionSample<Scalar>&>()))>>
    : std::is_same<decltype(std::declval<Kernel&>().fused_correlation(std::declval<const RegionSample<Scalar>&>())),
                   AxisCorrelations<Scalar>> {};

/// The three per-axis correlation matrices of a region sample, through `kernel` (any kernel of
/// covariance.hpp or fast/; the form without a kernel, which uses SimdCovariance, is declared
/// in fast/default_kernel.hpp because the core stage cannot see the fast kernel).
template <typename Scalar, typename Kernel>
AxisCorrelations<Scalar> pearson_per_axis(const RegionSample<Scalar>& sample, Kernel&& kernel) {
  if constexpr (has_fused_correlation<std::remove_reference_t<Kernel>, Scalar>::value) {
    return kernel.fused_correlation(sample);
  } else {
    AxisCorrelations<Scalar> r;
    for (std::size_t a = 0; a < 3; ++a) r[a] = pearson(sample.axis[a], kernel);
    return r;
  }
}

/// The three matrices, unconsolidated (for analysis; a layout needs one matrix).
struct PearsonPerAxis {
  static constexpr const char* name = "pearson-per-axis";
  template <typename Scalar>
  using result_type = AxisCorrelations<Scalar>;
  template <typename Scalar>
  result_type<Scalar> consolidate(AxisCorrelations<Scalar> r) const { return r; }
};

/// The paper's consolidation: R = r^x + r^y + r^z, values in [-3, 3], diagonal 3.
struct PearsonSum {
  static constexpr const char* name = "pearson-sum";
  template <typename Scalar>
  using result_type = Matrix<Scalar>;
  template <typename Scalar>
  result_type<Scalar> consolidate(AxisCorrelations<Scalar> r) const { return r[0] + r[1] + r[2]; }
};

/// Mean over axes: R = (r^x + r^y + r^z) / 3, values in [-1, 1], diagonal 1. Gives the same
/// clusters as PearsonSum (a positive scaling of R and of its mean; rounding aside, at exact
/// ties), on the familiar [-1, 1] scale. It exists to keep the metric seam honest.
struct PearsonMean {
  static constexpr const char* name = "pearson-mean";
  template <typename Scalar>
  using result_type = Matrix<Scalar>;
  template <typename Scalar>
  result_type<Scalar> consolidate(AxisCorrelations<Scalar> r) const {
    return (r[0] + r[1] + r[2]) / Scalar(3);
  }
};

/// True when Metric consolidates to one [m, m] matrix, which is what clustering needs.
template <typename Metric, typename Scalar, typename = void>
struct is_consolidating_metric : std::false_type {};
template <typename Metric, typename Scalar>
struct is_consolidating_metric<
    Metric, Scalar,
    std::void_t<decltype(std::declval<const Metric&>().consolidate(std::declval<AxisCorrelations<Scalar>>()))>>
    : std::is_same<decltype(std::declval<const Metric&>().consolidate(std::declval<AxisCorrelations<Scalar>>())),
                   Matrix<Scalar>> {};

/// A region's consolidated correlation under `metric`, through `kernel`. The forms
/// correlation(sample) and correlation(sample, metric), with PearsonSum and the default kernel
/// (SimdCovariance), are declared in fast/default_kernel.hpp (see there why).
template <typename Metric, typename Scalar, typename Kernel>
typename Metric::template result_type<Scalar> correlation(const RegionSample<Scalar>& sample,
                                                          const Metric& metric, Kernel&& kernel) {
  return metric.consolidate(pearson_per_axis(sample, kernel));
}

/// Method step 5: the mean of R_ij over i != j, accumulated in double. 0 when m = 1.
template <typename Derived>
double mean_off_diagonal(const Eigen::MatrixBase<Derived>& R) {
  const Index m = R.rows();
  if (m < 2) return 0.0;
  double s = 0;
  for (Index j = 0; j < m; ++j)
    for (Index i = 0; i < m; ++i)
      if (i != j) s += double(R(i, j));
  return s / (double(m) * double(m - 1));
}

}  // namespace optimark
