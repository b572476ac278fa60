// Tests of fast/matrix_free.hpp and synth/dense.hpp: the matrix-free path gives exactly the
// clusters of the matrix path (several captures, sizes, strides, metrics, constant columns,
// duplicated markers for the tie rules), also for a cluster policy and a per-axis weighted
// metric written here, outside the library; its rows and mean agree with R to rounding, it
// keeps only the rows a policy asks for, and LayoutOptimizer switches to it above the
// threshold, refusing a metric without axis weights there.
#include <optimark/layout.hpp>
#include <optimark/fast/matrix_free.hpp>
#include <optimark/synth/dense.hpp>

#include <array>
#include <cmath>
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

/// A cluster policy written outside the library (farthest first): the first representative
/// is the marker of largest displacement (ties: lowest index); each next one is the
/// unclustered marker least similar to the representatives so far (smallest max_k R[rep_k, j];
/// ties: lowest index); a representative takes the unclustered markers with R >= tau. Then
/// every other marker joins its most similar representative (ties: the earliest), read
/// entry by entry as similarity(j, rep), not from rows: the entry form of the API.
struct FarthestFirst {
  static constexpr const char* name = "farthest-first";
  template <typename Scalar>
  void operator()(const optimark::ClusterProblem<Scalar>& p, optimark::Clustering& c) const {
    const Index m = p.size();
    c.clusters.clear();
    c.assignment.assign(std::size_t(m), -1);
    std::vector<double> closest(std::size_t(m), -1e300);  // max over representatives of R[rep, j]
    Index rep = 0;
    for (Index j = 1; j < m; ++j)
      if (p.displacement(j) > p.displacement(rep)) rep = j;
    for (Index left = m; left > 0;) {
      const Index k = Index(c.clusters.size());
      c.clusters.push_back(optimark::Cluster{rep, {}});
      const auto row = p.row(rep);
      for (Index j = 0; j < m; ++j) {
        closest[std::size_t(j)] = std::max(closest[std::size_t(j)], double(row(j)));
        if (c.assignment[std::size_t(j)] < 0 && (j == rep || double(row(j)) >= p.threshold)) {
          c.assignment[std::size_t(j)] = k;
          --left;
        }
      }
      rep = -1;
      for (Index j = 0; j < m; ++j)
        if (c.assignment[std::size_t(j)] < 0 && (rep < 0 || closest[std::size_t(j)] < closest[std::size_t(rep)]))
          rep = j;
    }
    std::vector<bool> is_rep(std::size_t(m), false);
    for (const auto& cl : c.clusters) is_rep[std::size_t(cl.representative)] = true;
    for (Index j = 0; j < m; ++j) {
      if (is_rep[std::size_t(j)]) continue;
      std::size_t best = 0;
      for (std::size_t q = 1; q < c.clusters.size(); ++q)
        if (p.similarity(j, c.clusters[q].representative) > p.similarity(j, c.clusters[best].representative))
          best = q;
      c.assignment[std::size_t(j)] = Index(best);
    }
    c.rebuild_members();
  }
};

/// A per-axis weighted metric written outside the library: depth (z, the axis a frontal
/// camera rig resolves worst) counts z_weight as much as x and y, R = r^x + r^y + w_z r^z.
/// Stateful, so the path must use the instance given to the optimizer.
struct DepthDamped {
  static constexpr const char* name = "depth-damped";
  double z_weight = 0.25;
  template <typename Scalar>
  using result_type = optimark::Matrix<Scalar>;
  template <typename Scalar>
  result_type<Scalar> consolidate(optimark::AxisCorrelations<Scalar> r) const {
    return r[0] + r[1] + Scalar(z_weight) * r[2];
  }
  std::array<double, 3> axis_weights() const { return {1.0, 1.0, z_weight}; }
};
static_assert(optimark::is_axis_weighted_metric<DepthDamped, double>::value, "runs matrix-free");

/// The minimum over axes (examples/custom_metric.cpp): consolidating, not a weighted sum.
struct MinAxis {
  static constexpr const char* name = "min-axis";
  template <typename Scalar> using result_type = optimark::Matrix<Scalar>;
  template <typename Scalar>
  result_type<Scalar> consolidate(optimark::AxisCorrelations<Scalar> r) const { return r[0].cwiseMin(r[1]).cwiseMin(r[2]); }
};
static_assert(!optimark::is_axis_weighted_metric<MinAxis, double>::value, "no weights, no matrix-free path");
static_assert(!optimark::is_axis_weighted_metric<optimark::RvCoefficient, double>::value, "a sample metric");

/// MinAxis claiming the weights of PearsonSum: the matrix-free path must not believe it.
struct MinAxisClaimingWeights : MinAxis {
  static constexpr const char* name = "min-axis-claiming-weights";
  std::array<double, 3> axis_weights() const { return {1.0, 1.0, 1.0}; }
};

template <typename Metric, typename Policy = optimark::SeedClustering>
void compare_paths(const optimark::Capture& capture, Index stride, double f, const Metric& metric = {}) {
  const auto regions = optimark::RegionMap::single(capture);
  optimark::LayoutParameters params;
  params.stride = stride;
  params.refinement = f;
  params.matrix_free_threshold = 0;  // matrix path
  const optimark::LayoutOptimizer<double, Metric, Policy> matrix(params, metric);
  params.matrix_free_threshold = 1;  // every region of 2+ markers matrix-free
  const optimark::LayoutOptimizer<double, Metric, Policy> free(params, metric);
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

namespace {
/// Regions "big" (the first 500 markers) and "small" (the other 100) of a 600-marker capture:
/// one above a matrix-free threshold of 200, one below.
optimark::RegionMap big_and_small(const optimark::Capture& capture) {
  optimark::RegionMap map;
  optimark::Region big{"big", {}}, small{"small", {}};
  for (Index m = 0; m < 600; ++m) (m < 500 ? big : small).markers.push_back(capture.marker_names[std::size_t(m)]);
  map.regions = {big, small};
  return map;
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
      mf.compute_row(i, row.data());
      for (Index j = 0; j < 150; ++j) CHECK(std::abs(row[std::size_t(j)] - analyses[0].similarity(i, j)) <= 1e-12);
      // zero-variance rule: frozen marker 3 correlates 0 off the diagonal on every axis
      if (i != 3) CHECK(row[3] == 0.0);
    }
  }

  TEST_CASE("a cluster policy written outside the library: the same clusters on both paths") {
    int differs_from_seed = 0;  // the policy must matter, or equality would prove nothing
    for (std::uint64_t seed : {1u, 2u})
      for (Index m : {60, 400}) {
        CAPTURE(seed);
        CAPTURE(m);
        const auto capture = awkward_capture(m, 200, seed);
        for (double f : {0.9, 1.2}) {
          CAPTURE(f);
          compare_paths<optimark::PearsonSum, FarthestFirst>(capture, 1, f);
          compare_paths<optimark::PearsonSum, FarthestFirst>(capture, 3, f);  // copied frames
          optimark::LayoutParameters params;
          params.stride = 1;
          params.refinement = f;
          params.matrix_free_threshold = 1;
          const auto regions = optimark::RegionMap::single(capture);
          const auto ff =
              optimark::LayoutOptimizer<double, optimark::PearsonSum, FarthestFirst>(params).run(capture, regions);
          const auto seed_layout = optimark::LayoutOptimizer<>(params).run(capture, regions);
          differs_from_seed += ff.regions[0].clustering.assignment != seed_layout.regions[0].clustering.assignment;
        }
        // Composed with the library's policies, after them.
        using Then = optimark::Compose<optimark::GreedyMaxDisplacement, optimark::Reallocation, FarthestFirst>;
        compare_paths<optimark::PearsonSum, Then>(capture, 1, 1.0);
      }
    CHECK(differs_from_seed >= 4);
  }

  TEST_CASE("matrix-free keeps only the rows a policy reads") {
    const auto capture = awkward_capture(300, 150, 4);
    const auto resolved = optimark::resolve_regions(capture, optimark::RegionMap::single(capture));
    {
      const optimark::MatrixFreeCorrelation<double> mf(capture, resolved.regions[0], 1);
      CHECK(mf.rows_kept() == 0);  // nothing computed up front
      const auto seed = optimark::cluster_matrix_free(mf, 1.2 * mf.mean_correlation());
      REQUIRE(seed.clusters.size() > 3);
      CHECK(mf.rows_kept() == Index(seed.clusters.size()));  // greedy reads K rows; reallocation rereads them
    }
    {
      // FarthestFirst reads every non-representative marker through similarity(j, rep): served
      // from the representative's row (R symmetric), so no row beyond the K representatives'.
      const optimark::MatrixFreeCorrelation<double> mf(capture, resolved.regions[0], 1);
      const auto ff = optimark::cluster_matrix_free(mf, 1.2 * mf.mean_correlation(), FarthestFirst{});
      REQUIRE(ff.clusters.size() > 3);
      CHECK(mf.rows_kept() == Index(ff.clusters.size()));
      // A kept row is served again, not recomputed, and the entry form agrees with it.
      const Index rep = ff.clusters[1].representative;
      const auto row = mf.row(rep);
      CHECK(mf.rows_kept() == Index(ff.clusters.size()));
      for (Index j : {Index(0), Index(5), Index(299)}) {
        CHECK(mf.similarity(rep, j) == row(j));
        CHECK(mf.similarity(j, rep) == row(j));  // j's row is not kept: read from rep's
      }
      CHECK(row(rep) == 3.0);  // PearsonSum's diagonal
    }
  }

  TEST_CASE("a per-axis weighted metric written outside the library: rows - mean and clusters") {
    const auto capture = awkward_capture(150, 200, 3);
    const auto resolved = optimark::resolve_regions(capture, optimark::RegionMap::single(capture));
    optimark::LayoutParameters params;
    params.stride = 1;
    for (double z_weight : {0.25, 0.0, 2.0}) {
      CAPTURE(z_weight);
      const DepthDamped metric{z_weight};
      const auto analyses = optimark::LayoutOptimizer<double, DepthDamped>(params, metric).analyze(capture, resolved);
      const optimark::MatrixFreeCorrelation<double, DepthDamped> mf(capture, resolved.regions[0], 1, metric);
      // Unequal weights take the weighted column-sum formula for mu: it must still be the
      // mean off-diagonal of the weighted matrix.
      CHECK(mf.mean_correlation() == doctest::Approx(analyses[0].mean_correlation).epsilon(1e-12));
      for (Index i : {0, 3, 8, 10, 149}) {
        const auto row = mf.row(i);
        CHECK(row(i) == doctest::Approx(2.0 + z_weight));  // the diagonal: 1 + 1 + w_z
        for (Index j = 0; j < 150; ++j) CHECK(std::abs(row(j) - analyses[0].similarity(i, j)) <= 1e-12);
      }
      // z-frozen marker 8 (method.md step 3: r^z = 0 off the diagonal): R_8j = r^x + r^y only.
      const auto sum = optimark::LayoutOptimizer<double, optimark::PearsonSum>(params).analyze(capture, resolved);
      CHECK(std::abs(mf.row(8)(20) - sum[0].similarity(8, 20)) <= 1e-12);
    }
    const auto big = awkward_capture(400, 300, 6);
    for (double f : {0.9, 1.1}) {
      CAPTURE(f);
      compare_paths<DepthDamped>(big, 1, f, DepthDamped{0.25});
      compare_paths<DepthDamped>(big, 2, f, DepthDamped{3.0});
      compare_paths<DepthDamped, FarthestFirst>(big, 1, f, DepthDamped{0.5});
    }
  }

  TEST_CASE("above the threshold a metric without axis weights is refused - never formed densely") {
    const auto capture = awkward_capture(60, 80, 2);
    const auto regions = optimark::RegionMap::single(capture);
    optimark::LayoutParameters params;
    params.stride = 1;
    params.matrix_free_threshold = 50;  // the one region (60 markers) is above it
    using Rv = optimark::LayoutOptimizer<double, optimark::RvCoefficient>;
    using Min = optimark::LayoutOptimizer<double, MinAxis>;
    using Claiming = optimark::LayoutOptimizer<double, MinAxisClaimingWeights>;
    using Damped = optimark::LayoutOptimizer<double, DepthDamped>;
    CHECK_THROWS_WITH_AS(Rv(params).run(capture, regions),
                         doctest::Contains("[optimark.parameters.matrix_free_metric] metric 'rv'"),
                         optimark::invalid_input);
    CHECK_THROWS_WITH_AS(Min(params).run(capture, regions),
                         doctest::Contains("[optimark.parameters.matrix_free_metric] metric 'min-axis'"),
                         optimark::invalid_input);
    // A metric whose consolidate() is not the weighted sum it declares.
    CHECK_THROWS_WITH_AS(Claiming(params).run(capture, regions),
                         doctest::Contains("[optimark.metric.axis_weights]"), optimark::invalid_input);
    CHECK_THROWS_WITH_AS(Damped(params, DepthDamped{std::nan("")})
                             .run(capture, regions),
                         doctest::Contains("[optimark.metric.axis_weights]"), optimark::invalid_input);
    // The documented ways through: threshold 0 (form R), or a mode that always forms R.
    params.matrix_free_threshold = 0;
    CHECK(Rv(params).run(capture, regions).layout.size() > 0);
    params.matrix_free_threshold = 50;
    params.target_count = 5;
    CHECK(Min(params).run(capture, regions).layout.size() > 0);
    // At or below the threshold nothing changes.
    params.target_count = 0;
    params.matrix_free_threshold = 60;
    CHECK(Rv(params).run(capture, regions).layout.size() > 0);
  }

  TEST_CASE("LayoutOptimizer switches to the matrix-free path above the threshold") {
    const auto capture = optimark::synthesize_dense(600, 120, 2);
    const optimark::RegionMap map = big_and_small(capture);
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

TEST_SUITE("matrix_free") {
  TEST_CASE("target count above the threshold: a bisection on f whose layout is the matrix path's at that f") {
    const auto capture = optimark::synthesize_dense(600, 120, 2);
    const optimark::RegionMap map = big_and_small(capture);
    for (Index k : {8, 25, 60}) {
      CAPTURE(k);
      optimark::LayoutParameters params;
      params.stride = 1;
      params.target_count = k;
      params.matrix_free_threshold = 200;  // "big" matrix-free
      const auto mf = optimark::LayoutOptimizer<>(params).run(capture, map);
      params.matrix_free_threshold = 0;    // the breakpoint search on the matrices
      const auto full = optimark::LayoutOptimizer<>(params).run(capture, map);
      CHECK(mf.target.requested == k);
      CHECK(mf.target.achieved == optimark::Index(mf.layout.size()));
      CHECK(std::abs(mf.target.achieved - k) <= std::abs(full.target.achieved - k) + 2);
      CHECK(mf.target.candidates <= 1 + 30 + 30 + 48);
      // The matrix path at the factor found gives the same layout.
      params.target_count = 0;
      params.refinement = mf.refinement;
      const auto at = optimark::LayoutOptimizer<>(params).run(capture, map);
      REQUIRE(at.layout.size() == mf.layout.size());
      for (std::size_t i = 0; i < at.layout.size(); ++i) CHECK(at.layout[i].name == mf.layout[i].name);
    }
  }
}
