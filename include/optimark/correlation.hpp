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
//
// A metric that needs more than the per-axis correlations (the cross-axis covariances, say)
// computes its matrix from the region sample itself instead of consolidate():
//
//   struct Metric {
//     static constexpr const char* name;
//     template <typename Scalar> using result_type = Matrix<Scalar>;
//     template <typename Scalar, typename Kernel>
//     Matrix<Scalar> similarity(const RegionSample<Scalar>& sample, Kernel& kernel) const;
//   };
//
// (is_sample_metric). RvCoefficient is one: Escoufier's RV of two markers' 3D trajectories.
//
// A consolidating metric that is a per-axis weighted sum, R = w_x r^x + w_y r^y + w_z r^z,
// says so with its weights:
//
//     std::array<double, 3> axis_weights() const;        // {w_x, w_y, w_z}
//
// (is_axis_weighted_metric). Only such a metric has a matrix-free path (fast/matrix_free.hpp):
// a row of R is then the weighted sum of rows of r^a, and the mean off-diagonal R follows from
// column sums, without the m x m matrix. Its consolidate() is also handed single rows (1 x m
// matrices, diagonal entry 1), so it must work entry by entry; the matrix-free path checks
// that it agrees with the weights it declares. PearsonSum and PearsonMean have weights;
// RvCoefficient (it needs the cross-axis covariances) and a non-linear consolidation (the
// minimum over axes of examples/custom_metric.cpp) do not, and LayoutOptimizer refuses them
// for a region above its matrix-free threshold (LayoutParameters::matrix_free_threshold).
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
  std::array<double, 3> axis_weights() const { return {1.0, 1.0, 1.0}; }
};

/// Mean over axes: R = (r^x + r^y + r^z) / 3, values in [-1, 1], diagonal 1. It is
/// PearsonSum scaled by 1/3, and tau = f * mu scales with it, so it gives the same clustering
/// as PearsonSum on every input (rounding aside, at exact ties): it shows the seam's plumbing
/// (a second consolidating metric), not a different method. RvCoefficient is the metric that
/// changes the clustering.
struct PearsonMean {
  static constexpr const char* name = "pearson-mean";
  template <typename Scalar>
  using result_type = Matrix<Scalar>;
  template <typename Scalar>
  result_type<Scalar> consolidate(AxisCorrelations<Scalar> r) const {
    return (r[0] + r[1] + r[2]) / Scalar(3);
  }
  std::array<double, 3> axis_weights() const { return {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0}; }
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

/// True when Metric consolidates to one matrix and declares it a per-axis weighted sum of the
/// Pearson correlations, `std::array<double, 3> axis_weights() const` (see the top of this
/// header): what the matrix-free path needs.
template <typename Metric, typename Scalar, typename = void>
struct is_axis_weighted_metric : std::false_type {};
template <typename Metric, typename Scalar>
struct is_axis_weighted_metric<Metric, Scalar, std::void_t<decltype(std::declval<const Metric&>().axis_weights())>>
    : std::bool_constant<is_consolidating_metric<Metric, Scalar>::value &&
                         std::is_convertible<decltype(std::declval<const Metric&>().axis_weights()),
                                             std::array<double, 3>>::value> {};

/// True when Metric computes its matrix from the region sample (see the top of this header).
template <typename Metric, typename Scalar, typename Kernel = RankUpdateCovariance, typename = void>
struct is_sample_metric : std::false_type {};
template <typename Metric, typename Scalar, typename Kernel>
struct is_sample_metric<Metric, Scalar, Kernel,
                        std::void_t<decltype(std::declval<const Metric&>().similarity(
                            std::declval<const RegionSample<Scalar>&>(), std::declval<Kernel&>()))>>
    : std::is_same<decltype(std::declval<const Metric&>().similarity(std::declval<const RegionSample<Scalar>&>(),
                                                                      std::declval<Kernel&>())),
                   Matrix<Scalar>> {};

/// True when a layout can cluster with Metric: one [m, m] matrix, by either route.
template <typename Metric, typename Scalar, typename Kernel = RankUpdateCovariance>
struct is_layout_metric
    : std::bool_constant<is_consolidating_metric<Metric, Scalar>::value ||
                         is_sample_metric<Metric, Scalar, Kernel>::value> {};

/// Escoufier's RV coefficient of two markers' 3D displacement trajectories over the kept
/// frames:
///   RV_ij = tr(C_ij C_ji) / sqrt(tr(C_ii^2) tr(C_jj^2)) = ||C_ij||_F^2 / (||C_ii||_F ||C_jj||_F)
/// with C_ij the 3x3 cross-covariance of markers i and j (C_ji = C_ij^T). Values in [0, 1],
/// diagonal 1. Reading: how well one marker's centred 3D motion is a rotation and scaling of
/// the other's, whatever the directions; two markers moving in step along perpendicular axes
/// have RV 1 where every per-axis correlation is 0. Unlike PearsonSum it uses the cross-axis
/// covariances (x of one marker with y of the other), so it changes the clustering.
/// Zero-variance rule (as method.md step 3): a marker whose three coordinates are each constant
/// over the kept frames (compared exactly, in Scalar) has RV 0 with every other marker and 1
/// with itself. Results are clamped to [0, 1]. Cost: the covariance of all 3m coordinates,
/// O(N (3m)^2) time and (3m)^2 memory; no matrix-free path.
struct RvCoefficient {
  static constexpr const char* name = "rv";
  template <typename Scalar>
  using result_type = Matrix<Scalar>;

  template <typename Scalar, typename Kernel>
  Matrix<Scalar> similarity(const RegionSample<Scalar>& sample, Kernel& kernel) const {
    const Index m = sample.marker_count(), n = sample.frame_count();
    // All coordinates side by side: column a*m + j = marker j's axis a.
    Matrix<Scalar> all(n, 3 * m);
    for (Index a = 0; a < 3; ++a) all.middleCols(a * m, m) = sample.axis[std::size_t(a)];
    Matrix<Scalar> C;
    kernel.compute(all, C);
    // ||C_ij||_F^2 accumulated in double: nine products, but float covariances of mm^2 values.
    const auto block_sq = [&](Index i, Index j) {
      double s = 0;
      for (Index a = 0; a < 3; ++a)
        for (Index b = 0; b < 3; ++b) {
          const double c = double(C(a * m + i, b * m + j));
          s += c * c;
        }
      return s;
    };
    Eigen::VectorXd norm(m);  // ||C_ii||_F, 0 for a marker that does not move
    for (Index j = 0; j < m; ++j) {
      bool constant = n == 0;
      if (!constant) {
        constant = true;
        for (Index a = 0; a < 3; ++a) {
          const auto col = sample.axis[std::size_t(a)].col(j);
          constant = constant && col.maxCoeff() == col.minCoeff();
        }
      }
      norm(j) = constant ? 0.0 : std::sqrt(block_sq(j, j));
    }
    Matrix<Scalar> R(m, m);
    for (Index j = 0; j < m; ++j) {
      R(j, j) = Scalar(1);
      for (Index i = 0; i < j; ++i) {  // one triangle, mirrored: R is exactly symmetric
        const double d = norm(i) * norm(j);
        R(i, j) = R(j, i) = d > 0 ? Scalar(std::clamp(block_sq(i, j) / d, 0.0, 1.0)) : Scalar(0);
      }
    }
    return R;
  }
};

/// A region's similarity matrix under `metric`, through `kernel`: the consolidated per-axis
/// correlations, or the metric's own matrix for a sample metric. The forms correlation(sample)
/// and correlation(sample, metric), with PearsonSum and the default kernel (SimdCovariance),
/// are declared in fast/default_kernel.hpp (see there why).
template <typename Metric, typename Scalar, typename Kernel>
typename Metric::template result_type<Scalar> correlation(const RegionSample<Scalar>& sample,
                                                          const Metric& metric, Kernel&& kernel) {
  if constexpr (is_sample_metric<Metric, Scalar, std::remove_reference_t<Kernel>>::value)
    return metric.similarity(sample, kernel);
  else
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
