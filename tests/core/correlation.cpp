// Tests of correlation.hpp: per-axis Pearson, consolidation, mean correlation, the
// zero-variance rule; all against values derived by hand or from the definition.
#include <optimark/correlation.hpp>
#include <optimark/fast/default_kernel.hpp>
#include <optimark/regions.hpp>
#include <optimark/sample.hpp>

#include <cmath>
#include <type_traits>
#include <doctest/doctest.h>

#include "fixtures.hpp"

using optimark::Index;

namespace {
optimark::RegionSample<double> hand_sample() {
  const auto c = fixtures::hand_capture();
  return optimark::sample_region<double>(c, optimark::resolve_regions(c, optimark::RegionMap::single(c)).regions[0], 1);
}
}  // namespace

TEST_SUITE("correlation") {
  TEST_CASE("per-axis Pearson of the hand capture") {
    // x: a = 0 1 2 3 (deviations -1.5 -.5 .5 1.5, sum of squares 5), d = 0 1 0 1 (deviations
    // -.5 .5 -.5 .5, sum of squares 1); cross sum .75 - .25 - .25 + .75 = 1, so
    // r(a,d) = 1 / sqrt(5 * 1) = 1/sqrt(5). b = 2a so r(a,b) = 1; c = 3 - a so r(a,c) = -1.
    // y: a is constant (zero-variance rule: 0 off the diagonal, 1 on it); b = c = t + 1 and
    // d = 4 - t, so r(b,c) = 1, r(b,d) = r(c,d) = -1. z: all equal, every r = 1.
    const auto r = optimark::pearson_per_axis(hand_sample(), optimark::NaiveCovariance{});
    const double s5 = 1 / std::sqrt(5.0);
    const double ex[4][4] = {{1, 1, -1, s5}, {1, 1, -1, s5}, {-1, -1, 1, -s5}, {s5, s5, -s5, 1}};
    const double ey[4][4] = {{1, 0, 0, 0}, {0, 1, 1, -1}, {0, 1, 1, -1}, {0, -1, -1, 1}};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        CHECK(r[0](i, j) == doctest::Approx(ex[i][j]).epsilon(1e-14));
        CHECK(r[1](i, j) == doctest::Approx(ey[i][j]).epsilon(1e-14));
        CHECK(r[2](i, j) == doctest::Approx(1.0).epsilon(1e-14));
      }
  }

  TEST_CASE("PearsonSum - PearsonMean and the mean off-diagonal correlation by hand") {
    // Sums of the three matrices above: R(a,b) = 1+0+1 = 2, R(a,c) = -1+0+1 = 0,
    // R(a,d) = 1/sqrt5 + 0 + 1, R(b,c) = -1+1+1 = 1, R(b,d) = 1/sqrt5 - 1 + 1,
    // R(c,d) = -1/sqrt5 - 1 + 1. Mean over the 6 pairs: (4 + 1/sqrt5) / 6.
    const auto sample = hand_sample();
    const double s5 = 1 / std::sqrt(5.0);
    const auto R = optimark::correlation(sample, optimark::PearsonSum{}, optimark::NaiveCovariance{});
    const double e[4][4] = {{3, 2, 0, 1 + s5}, {2, 3, 1, s5}, {0, 1, 3, -s5}, {1 + s5, s5, -s5, 3}};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) CHECK(R(i, j) == doctest::Approx(e[i][j]).epsilon(1e-14));
    CHECK(optimark::mean_off_diagonal(R) == doctest::Approx((4 + s5) / 6).epsilon(1e-14));

    const auto Rm = optimark::correlation(sample, optimark::PearsonMean{}, optimark::RankUpdateCovariance{});
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) CHECK(Rm(i, j) == doctest::Approx(e[i][j] / 3).epsilon(1e-12));
    CHECK(optimark::mean_off_diagonal(Rm) == doctest::Approx((4 + s5) / 18).epsilon(1e-12));

    const auto per_axis = optimark::correlation(sample, optimark::PearsonPerAxis{}, optimark::NaiveCovariance{});
    CHECK(per_axis.size() == 3);
    CHECK(per_axis[1](0, 1) == 0.0);
  }

  TEST_CASE("mean correlation of one marker is 0") {
    optimark::Matrix<double> one(1, 1);
    one(0, 0) = 3;
    CHECK(optimark::mean_off_diagonal(one) == 0.0);
  }

  TEST_CASE_TEMPLATE("zero-variance rule and clamping", Scalar, float, double) {
    // Column 0 is constant far from the origin (1e6 mm): exactly 0 with the others, 1 with
    // itself, whatever rounding the centring would do. Columns 1 and 2 are exactly
    // proportional: the correlation must not leave [-1, 1].
    optimark::Matrix<Scalar> X(5, 3);
    X << 1e6, 0.1, 0.3, 1e6, 0.2, 0.6, 1e6, 0.7, 2.1, 1e6, 0.4, 1.2, 1e6, 0.9, 2.7;
    optimark::NaiveCovariance naive;
    optimark::RankUpdateCovariance fast;
    for (const auto& R : {optimark::pearson(X, naive), optimark::pearson(X, fast)}) {
      CHECK(R(0, 0) == Scalar(1));
      CHECK(R(0, 1) == Scalar(0));
      CHECK(R(2, 0) == Scalar(0));
      CHECK(R(1, 2) <= Scalar(1));
      CHECK(R(1, 2) == doctest::Approx(1.0).epsilon(1e-6));
    }
  }

  TEST_CASE("the metric trait tells which metrics can drive a layout") {
    CHECK(optimark::is_consolidating_metric<optimark::PearsonSum, double>::value);
    CHECK(optimark::is_consolidating_metric<optimark::PearsonMean, float>::value);
    CHECK_FALSE(optimark::is_consolidating_metric<optimark::PearsonPerAxis, double>::value);
  }

  TEST_CASE("the metric trait tells which metrics compute from the sample") {
    CHECK(optimark::is_sample_metric<optimark::RvCoefficient, double>::value);
    CHECK(optimark::is_sample_metric<optimark::RvCoefficient, float>::value);
    CHECK_FALSE(optimark::is_sample_metric<optimark::PearsonSum, double>::value);
    CHECK_FALSE(optimark::is_consolidating_metric<optimark::RvCoefficient, double>::value);
    CHECK(optimark::is_layout_metric<optimark::RvCoefficient, double>::value);
    CHECK(optimark::is_layout_metric<optimark::PearsonMean, double>::value);
    CHECK_FALSE(optimark::is_layout_metric<optimark::PearsonPerAxis, double>::value);
  }

  TEST_CASE("RV coefficient of the hand capture by hand") {
    // Centred (t' = t - 1.5): a = t'(1, 0, 1), b = t'(2, 1, 1), c = t'(-1, 1, 1), so C_ij = var(t')
    // u_i u_j^T for those three and RV = |u_i|^2 |u_j|^2 / (|u_i|^2 |u_j|^2) = 1: one signal, three
    // directions. d = (w, -t', t') with w = -.5 .5 -.5 .5: var t' = 5/4, var w = 1/4, cov(w, t') = 1/4,
    // ||C_dd||_F^2 = 105/16, ||C_id||_F^2 = |u_i|^2 (1/16 + 25/16 + 25/16) = |u_i|^2 51/16, and
    // ||C_ii||_F = 5/4 |u_i|^2, so RV_id = (51/16) / (5/4 sqrt(105)/4) = 51 / (5 sqrt(105)).
    const auto R = optimark::correlation(hand_sample(), optimark::RvCoefficient{});
    const double rv_d = 51.0 / (5.0 * std::sqrt(105.0));
    const double expected[4][4] = {{1, 1, 1, rv_d}, {1, 1, 1, rv_d}, {1, 1, 1, rv_d}, {rv_d, rv_d, rv_d, 1}};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) CHECK(R(i, j) == doctest::Approx(expected[i][j]).epsilon(1e-12));
    // PearsonSum on the same capture sees a-c as uncorrelated (x: -1, y: a constant, z: +1).
    CHECK(optimark::correlation(hand_sample())(0, 2) == doctest::Approx(0.0));
  }

  TEST_CASE_TEMPLATE("RV coefficient equals its naive definition (loops over frames)", Scalar, float, double) {
    const auto c = fixtures::random_capture(9, 60, 11);
    const auto sample = optimark::sample_region<Scalar>(
        c, optimark::resolve_regions(c, optimark::RegionMap::single(c)).regions[0], 2);
    const auto R = optimark::correlation(sample, optimark::RvCoefficient{});
    const Index m = sample.marker_count(), n = sample.frame_count();
    // C_ij(a, b) = 1/N sum_t (x_i^a(t) - mean) (x_j^b(t) - mean), in double from the sample.
    const auto cross = [&](Index i, Index j) {
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          double mi = 0, mj = 0;
          for (Index t = 0; t < n; ++t) {
            mi += double(sample.axis[std::size_t(a)](t, i));
            mj += double(sample.axis[std::size_t(b)](t, j));
          }
          mi /= double(n);
          mj /= double(n);
          for (Index t = 0; t < n; ++t)
            C(a, b) += (double(sample.axis[std::size_t(a)](t, i)) - mi) * (double(sample.axis[std::size_t(b)](t, j)) - mj);
          C(a, b) /= double(n);
        }
      return C;
    };
    const double tol = std::is_same<Scalar, float>::value ? 1e-4 : 1e-12;
    for (Index i = 0; i < m; ++i)
      for (Index j = 0; j < m; ++j) {
        const Eigen::Matrix3d Cij = cross(i, j), Cji = cross(j, i), Cii = cross(i, i), Cjj = cross(j, j);
        const double naive = (Cij * Cji).trace() / std::sqrt((Cii * Cii).trace() * (Cjj * Cjj).trace());
        CHECK(double(R(i, j)) == doctest::Approx(naive).epsilon(tol));
        CHECK(R(i, j) == R(j, i));
      }
  }

  TEST_CASE_TEMPLATE("RV zero-variance rule: a marker that does not move", Scalar, float, double) {
    // b stands still; a and c move (c along y only: one moving axis is enough).
    const auto c = fixtures::capture_from({"a", "b", "c"}, {{{{0, 1, 3, 2}, {1, 0, 1, 0}, {2, 2, 2, 2}}},
                                                            {{{7, 7, 7, 7}, {8, 8, 8, 8}, {9, 9, 9, 9}}},
                                                            {{{4, 4, 4, 4}, {0, 2, 1, 3}, {5, 5, 5, 5}}}});
    const auto sample = optimark::sample_region<Scalar>(
        c, optimark::resolve_regions(c, optimark::RegionMap::single(c)).regions[0], 1);
    const auto R = optimark::correlation(sample, optimark::RvCoefficient{});
    CHECK(R(1, 1) == Scalar(1));
    CHECK(R(0, 1) == Scalar(0));
    CHECK(R(1, 0) == Scalar(0));
    CHECK(R(2, 1) == Scalar(0));
    CHECK(R(2, 2) == Scalar(1));
    CHECK(R(0, 2) > Scalar(0));
    CHECK(R(0, 2) <= Scalar(1));
  }
}
