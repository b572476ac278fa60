// Covariance kernels (method.md step 3, the product part), behind one interface:
//
//   struct Kernel {
//     static constexpr const char* name;
//     template <typename Derived>   // X: size = [N, m], one axis, column j = marker j
//     void compute(const Eigen::MatrixBase<Derived>& X, Matrix<typename Derived::Scalar>& C);
//   };                              // C: size = [m, m], population covariance (divided by N),
//                                   //    both triangles filled
//
// NaiveCovariance is the definition, kept as the reference every optimised kernel is tested
// against; NaiveFullCovariance is the textbook loop without symmetry, the benchmarks' naive
// speed baseline. RankUpdateCovariance centres once and forms the symmetric rank-N product with
// Eigen's selfadjointView().rankUpdate (one triangle, then mirrored); it keeps its centred
// copy as a workspace between calls, because allocation dominated at face-region sizes
// (the workplace's ../shared/docs/perf-notes.md, "Allocate once").
#pragma once

#include <Eigen/Core>
#include <type_traits>

#include "sample.hpp"

namespace optimark {

namespace detail {
/// Column means of X, accumulated in double whatever the scalar (a float sum of 6000 samples
/// of ~100 mm would lose three digits).
template <typename Derived>
Eigen::VectorXd column_means(const Eigen::MatrixBase<Derived>& X) {
  Eigen::VectorXd mean(X.cols());
  for (Index j = 0; j < X.cols(); ++j) {
    double s = 0;
    for (Index i = 0; i < X.rows(); ++i) s += double(X(i, j));
    mean(j) = s / double(X.rows());
  }
  return mean;
}

/// X with each column's mean subtracted, in double: size = [N, m].
template <typename Derived>
Eigen::MatrixXd centred(const Eigen::MatrixBase<Derived>& X) {
  const Eigen::VectorXd mean = column_means(X);
  Eigen::MatrixXd xc(X.rows(), X.cols());
  for (Index j = 0; j < X.cols(); ++j)
    for (Index t = 0; t < X.rows(); ++t) xc(t, j) = double(X(t, j)) - mean(j);
  return xc;
}
}  // namespace detail

/// The definition: two passes (means, then every pairwise centred dot product), accumulated
/// in double. O(N m^2) scalar work; the reference, not the fast path.
struct NaiveCovariance {
  static constexpr const char* name = "naive";

  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& X, Matrix<typename Derived::Scalar>& C) const {
    using Scalar = typename Derived::Scalar;
    const Index n = X.rows(), m = X.cols();
    const Eigen::VectorXd mean = detail::column_means(X);
    C.resize(m, m);
    for (Index i = 0; i < m; ++i)
      for (Index j = i; j < m; ++j) {
        double s = 0;
        for (Index t = 0; t < n; ++t) s += (double(X(t, i)) - mean(i)) * (double(X(t, j)) - mean(j));
        C(i, j) = C(j, i) = Scalar(s / double(n));
      }
  }
};

/// The textbook loop -- the "naive scalar loop" that the workplace's performance notes
/// (../shared/docs/perf-notes.md) measured (267 ms at 141 x 6000 x 3 axes): centre a copy,
/// then every entry of C its own dot product, both triangles, no symmetry used. It is the
/// speed baseline of bench_correlation's BM_CorrelationNaive, kept beside NaiveCovariance
/// (which already halves the work by symmetry, so would understate what a plain
/// implementation costs). Tested against the definition like every kernel.
struct NaiveFullCovariance {
  static constexpr const char* name = "naive-full";

  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& X, Matrix<typename Derived::Scalar>& C) const {
    const Eigen::MatrixXd xc = detail::centred(X);  // the copy, centred
    const Index n = xc.rows(), m = xc.cols();
    C.resize(m, m);
    for (Index i = 0; i < m; ++i)
      for (Index j = 0; j < m; ++j) {
        double s = 0;
        for (Index t = 0; t < n; ++t) s += xc(t, i) * xc(t, j);
        C(i, j) = typename Derived::Scalar(s / double(n));
      }
  }
};

/// Centre once, then one symmetric rank-N update (Eigen SYRK): C = Xc^T Xc / N, lower
/// triangle computed, upper mirrored. Works in Scalar (float stays float: the centring removes
/// the large offsets that would otherwise cost float its digits).
template <typename Scalar>
class RankUpdateCovarianceT {
 public:
  static constexpr const char* name = "rank-update";

  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& X, Matrix<Scalar>& C) {
    static_assert(std::is_same<typename Derived::Scalar, Scalar>::value,
                  "RankUpdateCovariance: the kernel's Scalar must match the data's Scalar");
    const Index n = X.rows(), m = X.cols();
    const Eigen::VectorXd mean = detail::column_means(X);
    centred_.resize(n, m);
    for (Index j = 0; j < m; ++j) centred_.col(j) = X.col(j).array() - Scalar(mean(j));
    C.setZero(m, m);
    C.template selfadjointView<Eigen::Lower>().rankUpdate(centred_.transpose(), Scalar(1) / Scalar(n));
    C.template triangularView<Eigen::StrictlyUpper>() = C.transpose();
  }

 private:
  Matrix<Scalar> centred_;  // workspace, size = [N, m]
};

/// Tag that picks RankUpdateCovarianceT<Scalar> for whatever scalar the data has.
struct RankUpdateCovariance {
  static constexpr const char* name = "rank-update";
  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& X, Matrix<typename Derived::Scalar>& C) {
    using Scalar = typename Derived::Scalar;
    static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                  "RankUpdateCovariance supports float and double data");
    if constexpr (std::is_same<Scalar, float>::value) f_.compute(X, C);
    else d_.compute(X, C);
  }

 private:
  RankUpdateCovarianceT<float> f_;
  RankUpdateCovarianceT<double> d_;
};

}  // namespace optimark
