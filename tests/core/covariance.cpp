// Tests of covariance.hpp: the optimised kernel against the naive reference, and both
// against the definition evaluated in long double, on seeded random data of awkward sizes.
#include <optimark/correlation.hpp>
#include <optimark/covariance.hpp>

#include <cmath>
#include <doctest/doctest.h>

#include "fixtures.hpp"

using optimark::Index;

namespace {
/// Random [n, m] data: a shared random walk plus per-column noise, offset ~1000 mm.
template <typename Scalar>
optimark::Matrix<Scalar> random_axis(Index n, Index m, std::uint64_t seed) {
  fixtures::Rng rng(seed);
  optimark::Matrix<Scalar> X(n, m);
  std::vector<double> walk(static_cast<std::size_t>(n));
  double v = 0;
  for (auto& w : walk) w = (v += rng.uniform() - 0.5);
  for (Index j = 0; j < m; ++j) {
    const double offset = 2000 * (rng.uniform() - 0.5), gain = rng.uniform() * 2 - 1;
    for (Index i = 0; i < n; ++i) X(i, j) = Scalar(offset + gain * walk[std::size_t(i)] + (rng.uniform() - 0.5));
  }
  return X;
}

/// Population covariance by the definition, in long double.
template <typename Scalar>
long double definition(const optimark::Matrix<Scalar>& X, Index i, Index j) {
  long double mi = 0, mj = 0;
  for (Index t = 0; t < X.rows(); ++t) {
    mi += X(t, i);
    mj += X(t, j);
  }
  mi /= X.rows();
  mj /= X.rows();
  long double s = 0;
  for (Index t = 0; t < X.rows(); ++t) s += (X(t, i) - mi) * (X(t, j) - mj);
  return s / X.rows();
}
}  // namespace

TEST_SUITE("covariance") {
  TEST_CASE_TEMPLATE("naive and rank-update and naive-full kernels agree with the definition", Scalar, float, double) {
    // Tolerances: relative to the product of the columns' standard deviations (the scale of
    // a covariance entry); double loses nothing measurable, float keeps ~6 digits after the
    // centring.
    const double tol = std::is_same<Scalar, double>::value ? 1e-12 : 2e-5;
    for (Index m : {1, 2, 7, 141})
      for (Index n : {2, 3, 601}) {
        CAPTURE(m);
        CAPTURE(n);
        const auto X = random_axis<Scalar>(n, m, std::uint64_t(1000 * m + n));
        optimark::Matrix<Scalar> Cn, Cf, Cb;
        optimark::NaiveCovariance{}.compute(X, Cn);
        optimark::NaiveFullCovariance{}.compute(X, Cb);  // the benchmarks' baseline
        optimark::RankUpdateCovariance fast;
        fast.compute(X, Cf);
        fast.compute(X, Cf);  // a second call reuses the workspace and must give the same
        REQUIRE(Cn.rows() == m);
        REQUIRE(Cf.rows() == m);
        REQUIRE(Cb.rows() == m);
        REQUIRE(Cb.cols() == m);
        double worst_naive = 0, worst_fast = 0, worst_full = 0;
        for (Index i = 0; i < m; ++i)
          for (Index j = 0; j < m; ++j) {
            const long double d = definition(X, i, j);
            const double scale = std::sqrt(double(definition(X, i, i) * definition(X, j, j))) + 1e-30;
            worst_naive = std::max(worst_naive, std::abs(double(Cn(i, j) - d)) / scale);
            worst_fast = std::max(worst_fast, std::abs(double(Cf(i, j) - d)) / scale);
            worst_full = std::max(worst_full, std::abs(double(Cb(i, j) - d)) / scale);
            CHECK(Cf(i, j) == Cf(j, i));
          }
        CHECK(worst_naive < tol);
        CHECK(worst_fast < tol);
        CHECK(worst_full < tol);
      }
  }

  TEST_CASE_TEMPLATE("correlation through either kernel agrees", Scalar, float, double) {
    const double tol = std::is_same<Scalar, double>::value ? 1e-12 : 1e-4;
    for (Index m : {1, 7, 141})
      for (Index n : {2, 3, 601}) {
        const auto X = random_axis<Scalar>(n, m, std::uint64_t(7 * m + n));
        optimark::NaiveCovariance naive;
        optimark::RankUpdateCovariance fast;
        const auto Rn = optimark::pearson(X, naive);
        const auto Rf = optimark::pearson(X, fast);
        CHECK(double((Rn - Rf).cwiseAbs().maxCoeff()) < tol);
        CHECK(double(Rf.maxCoeff()) <= 1.0);
        CHECK(double(Rf.minCoeff()) >= -1.0);
      }
  }

  TEST_CASE("far from the origin the centred kernels keep their digits") {
    // 1e6 mm offset, 1 mm motion: the raw sum-of-products formula would cancel away ~12 of
    // double's 16 digits; centring first must not.
    auto X = random_axis<double>(601, 5, 99);
    optimark::Matrix<double> Y = X.array() + 1e6;
    optimark::RankUpdateCovariance fast;
    optimark::Matrix<double> C0, C1;
    fast.compute(X, C0);
    fast.compute(Y, C1);
    CHECK(double((C0 - C1).cwiseAbs().maxCoeff() / C0.diagonal().maxCoeff()) < 1e-9);
  }
}
