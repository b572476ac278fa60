// Tests of fast/matrix_free.hpp and synth/dense.hpp: the matrix-free path gives exactly the
// clusters of the matrix path (several captures, sizes, strides, metrics, constant columns,
// duplicated markers for the tie rules), its rows and mean agree with R to rounding, and
// LayoutOptimizer switches to it above the threshold.
#include <optimark/layout.hpp>
#include <optimark/fast/matrix_free.hpp>
#include <optimark/synth/dense.hpp>

#include <cstdint>
#include <doctest/doctest.h>

#include "test_support.hpp"

using optimark::Index;

namespace {
/// Smallest |R_ij - tau| over i != j: clusters can only differ between the paths (rounding
/// ~1e-14) when this is tiny; the tests assert that it is not, then assert equality.
double threshold_margin(const optimark::Matrix<double>& R, double tau) {
  double margin = 1e300;
  for (Index j = 0; j < R.cols(); ++j)
    for (Index i = 0; i < R.rows(); ++i)
      if (i != j) margin = std::min(margin, std::abs(R(i, j) - tau));
  return margin;
}

/// synthesize_dense with a few markers frozen (constant on every axis, or on z only) and a few
/// duplicated (identical trajectories: equal displacements and equal rows, the tie rules).
optimark::Capture awkward_capture(Index m, Index n, std::uint64_t seed) {
  optimark::Capture c = optimark::synthesize_dense(m, n, seed);
  c.positions.col(3 * 3).setConstant(c.positions(0, 3 * 3));       // marker 3 frozen in x
  c.positions.col(3 * 3 + 1).setConstant(c.positions(0, 3 * 3 + 1));
  c.positions.col(3 * 3 + 2).setConstant(c.positions(0, 3 * 3 + 2));
  c.positions.col(3 * 8 + 2).setConstant(5.0);                      // marker 8: z constant
  for (int a = 0; a < 3; ++a) {
    c.positions.col(3 * 11 + a) = c.positions.col(3 * 10 + a);      // 11 duplicates 10
    c.positions.col(3 * (m - 1) + a) = c.positions.col(3 * 0 + a);   // last duplicates 0
  }
  return c;
}

template <typename Metric>
void compare_paths(const optimark::Capture& capture, Index stride, double f) {
  const auto regions = optimark::RegionMap::single(capture);
  optimark::LayoutParameters params;
  params.stride = stride;
  params.refinement = f;
  params.matrix_free_threshold = 0;  // matrix path
  const optimark::LayoutOptimizer<double, Metric> matrix(params);
  params.matrix_free_threshold = 1;  // every region of 2+ markers matrix-free
  const optimark::LayoutOptimizer<double, Metric> free(params);
  const auto resolved = optimark::resolve_regions(capture, regions);
  const auto analyses = matrix.analyze(capture, resolved);
  const double tau = f * analyses[0].mean_correlation;
  const double margin = threshold_margin(analyses[0].similarity, tau);
  CAPTURE(margin);
  REQUIRE(margin > 1e-9);  // no near-tie at the threshold: equality is the contract here
  const auto a = matrix.run(capture, regions);
  const auto b = free.run(capture, regions);
  REQUIRE(a.regions.size() == 1);
  REQUIRE(b.regions.size() == 1);
  CHECK(b.regions[0].mean_correlation == doctest::Approx(a.regions[0].mean_correlation).epsilon(1e-12));
  CHECK(b.regions[0].displacement == a.regions[0].displacement);
  CHECK(b.regions[0].frames_used == a.regions[0].frames_used);
  CHECK(b.regions[0].rest_frame == a.regions[0].rest_frame);
  CHECK(b.regions[0].clustering.assignment == a.regions[0].clustering.assignment);
  REQUIRE(b.regions[0].clustering.clusters.size() == a.regions[0].clustering.clusters.size());
  for (std::size_t k = 0; k < a.regions[0].clustering.clusters.size(); ++k)
    CHECK(b.regions[0].clustering.clusters[k].representative == a.regions[0].clustering.clusters[k].representative);
  REQUIRE(a.layout.size() == b.layout.size());
  for (std::size_t k = 0; k < a.layout.size(); ++k) CHECK(a.layout[k].name == b.layout[k].name);
}
}  // namespace

TEST_SUITE("matrix_free") {
  TEST_CASE("matrix-free clusters equal the matrix path on random captures") {
    for (std::uint64_t seed : {1u, 2u, 3u, 4u})
      for (Index m : {40, 300, 900})
        for (Index n : {60, 300}) {
          CAPTURE(seed);
          CAPTURE(m);
          CAPTURE(n);
          const auto capture = awkward_capture(m, n, seed);
          compare_paths<optimark::PearsonSum>(capture, 1, 1.0);
        }
  }

  TEST_CASE("matrix-free clusters equal the matrix path at other strides factors and metrics") {
    const auto capture = awkward_capture(500, 400, 9);
    for (Index stride : {2, 5})
      for (double f : {0.8, 1.1, 1.3}) {
        CAPTURE(stride);
        CAPTURE(f);
        compare_paths<optimark::PearsonSum>(capture, stride, f);
        compare_paths<optimark::PearsonMean>(capture, stride, f);
      }
  }

  TEST_CASE("missing samples: listwise deletion on the copied path") {
    auto capture = awkward_capture(200, 300, 5);
    for (Index t : {7, 8, 50, 299}) capture.positions(t, 3 * 17 + 1) = std::nan("");
    compare_paths<optimark::PearsonSum>(capture, 1, 1.0);
  }

  TEST_CASE("rows and mean agree with the correlation matrix to rounding") {
    const auto capture = awkward_capture(150, 200, 3);
    const auto resolved = optimark::resolve_regions(capture, optimark::RegionMap::single(capture));
    optimark::LayoutParameters params;
    params.stride = 1;
    const auto analyses = optimark::LayoutOptimizer<>(params).analyze(capture, resolved);
    const optimark::MatrixFreeCorrelation<double> mf(capture, resolved.regions[0], 1);
    CHECK(mf.mean_correlation() == doctest::Approx(analyses[0].mean_correlation).epsilon(1e-12));
    CHECK(mf.displacement() == analyses[0].displacement);
    std::vector<double> row(150);
    for (Index i : {0, 3, 8, 10, 11, 149}) {
      mf.row(i, row.data());
      for (Index j = 0; j < 150; ++j) CHECK(std::abs(row[std::size_t(j)] - analyses[0].similarity(i, j)) <= 1e-12);
      // zero-variance rule: frozen marker 3 correlates 0 off the diagonal on every axis
      if (i != 3) CHECK(row[3] == 0.0);
    }
  }

  TEST_CASE("LayoutOptimizer switches to the matrix-free path above the threshold") {
    const auto capture = optimark::synthesize_dense(600, 120, 2);
    optimark::RegionMap map;
    optimark::Region big{"big", {}}, small{"small", {}};
    for (Index m = 0; m < 600; ++m) (m < 500 ? big : small).markers.push_back(capture.marker_names[std::size_t(m)]);
    map.regions = {big, small};
    optimark::LayoutParameters params;
    params.stride = 1;
    params.matrix_free_threshold = 0;
    const auto a = optimark::LayoutOptimizer<>(params).run(capture, map);
    params.matrix_free_threshold = 200;  // "big" matrix-free, "small" matrix path
    const auto b = optimark::LayoutOptimizer<>(params).run(capture, map);
    REQUIRE(b.regions.size() == 2);
    for (std::size_t r = 0; r < 2; ++r) {
      CHECK(a.regions[r].name == b.regions[r].name);
      CHECK(a.regions[r].clustering.assignment == b.regions[r].clustering.assignment);
    }
    CHECK(a.layout.size() == b.layout.size());
    params.matrix_free_threshold = -1;
    CHECK_THROWS_WITH_AS(optimark::LayoutOptimizer<>{params}, doctest::Contains("parameters.matrix_free_threshold"),
                         optimark::invalid_input);
  }

  TEST_CASE("synthesize_dense is deterministic and well formed") {
    const auto a = optimark::synthesize_dense(300, 50, 7), b = optimark::synthesize_dense(300, 50, 7);
    const auto c = optimark::synthesize_dense(300, 50, 8);
    CHECK(a.positions == b.positions);
    CHECK(a.marker_names == b.marker_names);
    CHECK(a.positions != c.positions);
    CHECK(a.positions.rows() == 50);
    CHECK(a.positions.cols() == 900);
    CHECK(a.markers() == 300);
    CHECK(a.positions.allFinite());
    CHECK_NOTHROW(optimark::validate_capture(a));
    const auto layout = optimark::compute_layout(a, optimark::RegionMap::single(a));
    CHECK(layout.layout.size() > 1);  // clusters exist
    CHECK(layout.layout.size() < 300);
    CHECK_THROWS_WITH_AS(optimark::synthesize_dense(0, 10, 1), doctest::Contains("synth.size"), optimark::invalid_input);
    CHECK_THROWS_AS(optimark::synthesize_dense(10, 1, 1), optimark::invalid_input);
  }
}
