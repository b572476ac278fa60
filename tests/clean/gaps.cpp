// Tests of clean/gap_fill.hpp and clean/pairwise.hpp: gap filling (linear, cubic, limits) and pairwise-complete correlation,
// and the pairwise mode of the layout.
#include <optimark/clean/gap_fill.hpp>
#include <optimark/clean/pairwise.hpp>
#include <optimark/layout.hpp>

#include <cmath>
#include <doctest/doctest.h>

#include "fixtures.hpp"

using optimark::Index;
namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}

TEST_SUITE("gaps") {
  TEST_CASE("linear filling of an interior gap - ends and long gaps left alone") {
    // x of marker a: 0 1 _ _ 4 5 _ ; the interior gap (frames 2-3) lies on the line x = t.
    auto c = fixtures::capture_from({"a"}, {{{{0, 1, kNaN, kNaN, 4, 5, kNaN}, {0, 0, kNaN, kNaN, 0, 0, kNaN}, {1, 1, kNaN, kNaN, 1, 1, kNaN}}}});
    const auto r = optimark::fill_gaps(c, 2);
    CHECK(r.capture.point(2, 0) == Eigen::Vector3d(2, 0, 1));
    CHECK(r.capture.point(3, 0) == Eigen::Vector3d(3, 0, 1));
    CHECK_FALSE(r.capture.present(6, 0));  // the end is not extrapolated
    CHECK(r.report.gaps_filled == 1);
    CHECK(r.report.samples_filled == 2);
    CHECK(r.report.gaps_left == 1);
    CHECK(r.report.filled_per_marker == std::vector<Index>{2});
    const auto short_only = optimark::fill_gaps(c, 1);
    CHECK_FALSE(short_only.capture.present(2, 0));  // 2 frames > 1
    CHECK_THROWS_AS(optimark::fill_gaps(c, 0), optimark::invalid_input);
  }

  TEST_CASE("cubic filling reproduces a cubic's neighbourhood better than linear") {
    // x = t^2 sampled at t = 0..7 with frames 3-4 missing. Hermite with finite-difference
    // tangents: at t = 3 the truth is 9; linear between (2, 4) and (5, 25) gives 11.
    std::vector<double> x, zero(8, 0.0);
    for (int t = 0; t < 8; ++t) x.push_back(t == 3 || t == 4 ? kNaN : double(t * t));
    std::vector<double> z = zero;
    z[3] = z[4] = kNaN;
    auto c = fixtures::capture_from({"a"}, {{{x, z, z}}});
    const auto lin = optimark::fill_gaps(c, 2, optimark::GapFill::linear);
    const auto cub = optimark::fill_gaps(c, 2, optimark::GapFill::cubic);
    CHECK(lin.capture.positions(3, 0) == doctest::Approx(11.0));
    CHECK(std::abs(cub.capture.positions(3, 0) - 9.0) < std::abs(lin.capture.positions(3, 0) - 9.0));
    CHECK(std::abs(cub.capture.positions(4, 0) - 16.0) < 1.0);
  }

  TEST_CASE("pairwise-complete correlation uses each pair's common rows") {
    // a = 1 2 3 4 _, b = 2 4 6 _ 1, c = _ 1 0 1 0. a,b common rows 0-2: r = 1.
    // b,c common rows 1, 2, 4: b = 4 6 1, c = 1 0 0: means 11/3, 1/3; deviations
    // b: 1/3 7/3 -8/3, c: 2/3 -1/3 -1/3; cross = 2/9 - 7/9 + 8/9 = 3/9 = 1/3;
    // ss_b = (1 + 49 + 64)/9 = 114/9, ss_c = (4 + 1 + 1)/9 = 6/9; r = (1/3) / sqrt(114*6/81)
    //      = 3 / sqrt(684) = 0.11471.
    optimark::Matrix<double> X(5, 3);
    X << 1, 2, kNaN, 2, 4, 1, 3, 6, 0, 4, kNaN, 1, kNaN, 1, 0;
    Index fewest = -1;
    const auto R = optimark::pearson_pairwise_complete(X, &fewest);
    CHECK(R(0, 1) == doctest::Approx(1.0));
    CHECK(R(1, 2) == doctest::Approx(3 / std::sqrt(684.0)));
    CHECK(R(2, 1) == R(1, 2));
    CHECK(R(2, 2) == 1.0);
    CHECK(fewest == 3);
    // Without gaps it is the ordinary correlation.
    const auto capture = fixtures::random_capture(6, 50, 3);
    const auto& full = capture.positions;
    optimark::Matrix<double> Xa(50, 6);
    for (Index m = 0; m < 6; ++m) Xa.col(m) = full.col(3 * m);
    optimark::NaiveCovariance naive;
    CHECK(double((optimark::pearson_pairwise_complete(Xa) - optimark::pearson(Xa, naive)).cwiseAbs().maxCoeff()) < 1e-12);
  }

  TEST_CASE("pairwise mode of the layout keeps frames listwise deletion drops") {
    auto capture = fixtures::random_capture(6, 60, 5);
    for (Index t = 5; t < 60; t += 3) capture.positions.block<1, 3>(t, 3 * (t % 6)).setConstant(kNaN);
    optimark::LayoutParameters p;
    p.stride = 1;
    const auto listwise = optimark::compute_layout(capture, optimark::RegionMap::single(capture), p);
    p.pairwise_complete = true;
    const auto pairwise = optimark::compute_layout(capture, optimark::RegionMap::single(capture), p);
    CHECK(listwise.regions[0].frames_used < pairwise.regions[0].frames_used);
    CHECK(pairwise.regions[0].frames_used == 60);
    CHECK(pairwise.layout.size() >= 1);
    // No complete frame at all: the rest pose is missing, a clear error.
    for (Index t = 0; t < 60; ++t) capture.positions.block<1, 3>(t, 3 * (t % 6)).setConstant(kNaN);
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, optimark::RegionMap::single(capture), p),
                         doctest::Contains("[optimark.region.no_complete_frame]"), optimark::invalid_input);
  }
}
