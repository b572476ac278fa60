// Tests of layout.hpp (and sample.hpp, regions.hpp, displacement.hpp through it): the whole
// method on the hand capture, the gap and stride rules, invariances, validation errors and
// the target-count search.
#include <optimark/optimark.hpp>

#include <algorithm>
#include <cmath>
#include <doctest/doctest.h>
#include <limits>
#include <set>

#include "fixtures.hpp"

using optimark::Index;

namespace {
/// Clusters as sets of marker names with their representative: order-free comparison.
std::set<std::pair<std::string, std::set<std::string>>> cluster_sets(const optimark::LayoutResult& r) {
  std::set<std::pair<std::string, std::set<std::string>>> out;
  for (const auto& region : r.regions)
    for (const auto& c : region.clustering.clusters) {
      std::set<std::string> names;
      for (Index m : c.members) names.insert(region.markers[std::size_t(m)]);
      out.emplace(region.markers[std::size_t(c.representative)], names);
    }
  return out;
}
optimark::LayoutParameters every_frame(double f = 1.0) {
  optimark::LayoutParameters p;
  p.stride = 1;
  p.refinement = f;
  return p;
}
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

TEST_SUITE("layout") {
  TEST_CASE("the hand capture end to end") {
    // From tests/core/correlation.cpp: R(a,b) = 2, R(a,c) = 0, R(a,d) = 1 + 1/sqrt5,
    // R(b,c) = 1, R(b,d) = 1/sqrt5, R(c,d) = -1/sqrt5; mu = (4 + 1/sqrt5) / 6 = 0.7412.
    // Displacements from frame 0 (largest at frame 3): a sqrt(3^2 + 0 + 3^2) = 4.24,
    // b sqrt(6^2 + 3^2 + 3^2) = 7.35, c sqrt(3^2 + 3^2 + 3^2) = 5.20, d sqrt(1 + 3^2 + 3^2) = 4.36.
    // f = 1: rep b takes a (2) and c (1), not d (.447); then d alone. Reallocation keeps a
    // (2 vs 1.447) and c (1 vs -.447) with b. Layout: b, d.
    const auto capture = fixtures::hand_capture();
    const auto r = optimark::compute_layout(capture, optimark::RegionMap::single(capture, "face"), every_frame());
    REQUIRE(r.regions.size() == 1);
    const auto& region = r.regions[0];
    CHECK(region.frames_used == 4);
    CHECK(region.mean_correlation == doctest::Approx((4 + 1 / std::sqrt(5.0)) / 6));
    CHECK(region.threshold == doctest::Approx(region.mean_correlation));
    CHECK(region.displacement(0) == doctest::Approx(std::sqrt(18.0)));
    CHECK(region.displacement(1) == doctest::Approx(std::sqrt(54.0)));
    CHECK(region.displacement(2) == doctest::Approx(std::sqrt(27.0)));
    CHECK(region.displacement(3) == doctest::Approx(std::sqrt(19.0)));
    REQUIRE(r.layout.size() == 2);
    CHECK(r.layout[0].name == "b");
    CHECK(r.layout[1].name == "d");
    CHECK(r.layout[0].region == "face");
    CHECK(r.layout[0].position == Eigen::Vector3d(0, 1, 0));  // b at frame 0
    CHECK(region.clustering.clusters[0].members == std::vector<Index>{0, 1, 2});

    // f = 1.5, tau = 1.112: rep b takes only a (2); then c (5.20) alone (R(c,d) < tau), then d.
    // Reallocation: a has 2 with b, 0 with c, 1.447 with d: stays. Layout b, c, d.
    const auto strict = optimark::compute_layout(capture, optimark::RegionMap::single(capture), every_frame(1.5));
    REQUIRE(strict.layout.size() == 3);
    CHECK(strict.layout[1].name == "c");
  }

  TEST_CASE("regions never mix - keep their order - and unlisted markers are excluded") {
    const auto capture = fixtures::random_capture(9, 50, 3);
    optimark::RegionMap map;
    map.regions = {{"second", {"m5", "m1", "m4"}}, {"first", {"m0", "m2", "m3"}}};
    const auto r = optimark::compute_layout(capture, map, every_frame());
    REQUIRE(r.regions.size() == 2);
    CHECK(r.regions[0].name == "second");
    CHECK(r.regions[0].markers == std::vector<std::string>{"m5", "m1", "m4"});
    CHECK(r.excluded == std::vector<std::string>{"m6", "m7", "m8"});
    for (const auto& m : r.layout) {
      const auto& region = m.region == "second" ? r.regions[0] : r.regions[1];
      CHECK(std::find(region.markers.begin(), region.markers.end(), m.name) != region.markers.end());
    }
  }

  TEST_CASE("stride and listwise gap deletion (method steps 1-2)") {
    auto capture = fixtures::random_capture(4, 20, 5);
    optimark::RegionMap map;
    map.regions = {{"r1", {"m0", "m1"}}, {"r2", {"m2", "m3"}}};
    // A gap in sampled frame 10 of m1 drops frame 10 for r1 only; a gap in frame 7 (not
    // sampled with stride 5) changes nothing.
    capture.positions.block(10, 3, 1, 3).setConstant(kNaN);
    capture.positions.block(7, 0, 1, 3).setConstant(kNaN);
    optimark::LayoutParameters p;
    p.stride = 5;  // frames 0, 5, 10, 15
    const auto r = optimark::compute_layout(capture, map, p);
    CHECK(r.regions[0].frames_sampled == 4);
    CHECK(r.regions[0].frames_used == 3);
    CHECK(r.regions[1].frames_used == 4);
    const auto sample = optimark::sample_region<double>(capture, optimark::resolve_regions(capture, map).regions[0], 5);
    CHECK(sample.frames == std::vector<Index>{0, 5, 15});
    CHECK(sample.axis[1](2, 0) == capture.positions(15, 1));

    // A gap in frame 0 moves the rest frame t_0 to the first complete sampled frame.
    capture.positions.block(0, 6, 1, 3).setConstant(kNaN);
    const auto moved = optimark::compute_layout(capture, map, p);
    CHECK(moved.regions[1].rest_frame == 5);
    for (const auto& m : moved.layout)
      if (m.region == "r2") CHECK(m.position == capture.point(5, m.marker));
  }

  TEST_CASE("invariant under translation and positive scaling of the coordinates") {
    const auto capture = fixtures::random_capture(30, 300, 11);
    const auto base = optimark::compute_layout(capture, optimark::RegionMap::single(capture), every_frame(1.2));
    auto moved = capture;
    for (Index c = 0; c < moved.positions.cols(); ++c) moved.positions.col(c).array() += 250.0 * double(c % 3 + 1);
    auto scaled = capture;
    scaled.positions *= 2.5;
    CHECK(cluster_sets(optimark::compute_layout(moved, optimark::RegionMap::single(moved), every_frame(1.2))) ==
          cluster_sets(base));
    CHECK(cluster_sets(optimark::compute_layout(scaled, optimark::RegionMap::single(scaled), every_frame(1.2))) ==
          cluster_sets(base));
    CHECK(base.layout.size() > 1);
  }

  TEST_CASE("permuting the marker order within a region gives the same clusters") {
    // With no ties in displacement or correlation (random data), the order only breaks ties.
    const auto capture = fixtures::random_capture(25, 200, 17, 4);
    optimark::RegionMap forward = optimark::RegionMap::single(capture), reversed = forward;
    std::reverse(reversed.regions[0].markers.begin(), reversed.regions[0].markers.end());
    const auto a = optimark::compute_layout(capture, forward, every_frame());
    const auto b = optimark::compute_layout(capture, reversed, every_frame());
    CHECK(cluster_sets(a) == cluster_sets(b));
  }

  TEST_CASE("float and double correlation give the same layout on well-separated data") {
    const auto capture = fixtures::random_capture(40, 400, 23, 5);
    const auto map = optimark::RegionMap::single(capture);
    const auto d = optimark::LayoutOptimizer<double>(every_frame()).run(capture, map);
    const auto f = optimark::LayoutOptimizer<float>(every_frame()).run(capture, map);
    CHECK(cluster_sets(d) == cluster_sets(f));
    CHECK(f.regions[0].mean_correlation == doctest::Approx(d.regions[0].mean_correlation).epsilon(1e-5));
  }

  TEST_CASE("PearsonMean gives the clusters of PearsonSum - and the naive kernel those of the fast one") {
    const auto capture = fixtures::random_capture(30, 300, 29);
    const auto map = optimark::RegionMap::single(capture);
    const auto sum = optimark::compute_layout(capture, map, every_frame());
    const auto mean = optimark::LayoutOptimizer<double, optimark::PearsonMean>(every_frame()).run(capture, map);
    const auto naive = optimark::LayoutOptimizer<double, optimark::PearsonSum, optimark::SeedClustering,
                                                 optimark::NaiveCovariance>(every_frame())
                           .run(capture, map);
    CHECK(mean.metric == "pearson-mean");
    CHECK(cluster_sets(mean) == cluster_sets(sum));
    CHECK(cluster_sets(naive) == cluster_sets(sum));
  }

  TEST_CASE("the RV metric changes the clustering where PearsonMean cannot") {
    // s and u: two orthogonal zero-mean signals. a = 3s along x, b = s along y, c = 2u along x,
    // d = u along y, e = s along x and y. Per axis, a-b and c-d never move on a shared axis, so
    // PearsonSum is 1 for e-a and e-b and 0 elsewhere: mu = 2/10, tau = 0.2. Greedy by
    // displacement (a 6, c 4, e 2.83, b 2, d 2 mm): {a, e}, {c}, {b}, {d}. RV sees one signal
    // per pair whatever the direction: a-b, a-e, b-e and c-d are 1, the rest 0, mu = 4/10:
    // {a, b, e}, {c, d}. PearsonMean is PearsonSum / 3 (tau too): PearsonSum's clusters.
    const std::vector<double> s{1, -1, 1, -1}, u{1, 1, -1, -1};
    const auto add = [](const std::vector<double>& v, double k, double offset) {
      std::vector<double> out;
      for (double x : v) out.push_back(k * x + offset);
      return out;
    };
    const std::vector<double> rest(4, 0.0);
    const auto capture = fixtures::capture_from(
        {"a", "b", "c", "d", "e"}, {{{add(s, 3, 10), add(rest, 0, 20), add(rest, 0, 30)}},
                                    {{add(rest, 0, 40), add(s, 1, 50), add(rest, 0, 60)}},
                                    {{add(u, 2, 70), add(rest, 0, 80), add(rest, 0, 90)}},
                                    {{add(rest, 0, 100), add(u, 1, 110), add(rest, 0, 120)}},
                                    {{add(s, 1, 130), add(s, 1, 140), add(rest, 0, 150)}}});
    const auto map = optimark::RegionMap::single(capture);
    using Set = std::set<std::pair<std::string, std::set<std::string>>>;
    const auto sum = optimark::compute_layout(capture, map, every_frame());
    CHECK(sum.regions[0].mean_correlation == doctest::Approx(0.2));
    CHECK(cluster_sets(sum) == Set{{"a", {"a", "e"}}, {"c", {"c"}}, {"b", {"b"}}, {"d", {"d"}}});
    const auto mean = optimark::LayoutOptimizer<double, optimark::PearsonMean>(every_frame()).run(capture, map);
    CHECK(cluster_sets(mean) == cluster_sets(sum));
    const auto rv = optimark::LayoutOptimizer<double, optimark::RvCoefficient>(every_frame()).run(capture, map);
    CHECK(rv.metric == "rv");
    CHECK(rv.regions[0].mean_correlation == doctest::Approx(0.4));
    CHECK(cluster_sets(rv) == Set{{"a", {"a", "b", "e"}}, {"c", {"c", "d"}}});
    const auto rv_float = optimark::LayoutOptimizer<float, optimark::RvCoefficient>(every_frame()).run(capture, map);
    CHECK(cluster_sets(rv_float) == cluster_sets(rv));
    // A sample metric needs complete frames: no pairwise-complete mode.
    auto pairwise = every_frame();
    pairwise.pairwise_complete = true;
    using Rv = optimark::LayoutOptimizer<double, optimark::RvCoefficient>;
    CHECK_THROWS_WITH_AS(Rv{pairwise},
                         doctest::Contains("[optimark.parameters.pairwise_metric]"), optimark::invalid_input);
  }

  TEST_CASE("a constant marker stands alone") {
    // The zero-variance rule makes a marker that never moves correlate 0 with everything:
    // with a positive threshold it joins no cluster and no cluster joins it.
    auto capture = fixtures::random_capture(6, 100, 31, 1);
    for (Index t = 0; t < capture.frames(); ++t) capture.positions.block(t, 6, 1, 3) = capture.positions.block(0, 6, 1, 3);
    const auto r = optimark::compute_layout(capture, optimark::RegionMap::single(capture), every_frame());
    const auto& region = r.regions[0];
    const Index k = region.clustering.assignment[2];
    CHECK(region.clustering.clusters[std::size_t(k)].members == std::vector<Index>{2});
    CHECK(region.displacement(2) == 0.0);
  }

  TEST_CASE("a one-marker region is one cluster with mean correlation 0") {
    const auto capture = fixtures::random_capture(3, 10, 37);
    optimark::RegionMap map;
    map.regions = {{"solo", {"m1"}}, {"pair", {"m0", "m2"}}};
    const auto r = optimark::compute_layout(capture, map, every_frame());
    CHECK(r.regions[0].mean_correlation == 0.0);
    CHECK(r.regions[0].clustering.clusters.size() == 1);
  }

  TEST_CASE("validation errors name the problem") {
    const auto capture = fixtures::random_capture(4, 10, 41);
    const auto all = optimark::RegionMap::single(capture);
    auto p = every_frame();
    optimark::RegionMap map;

    map.regions = {{"r", {"m0", "nope"}}};
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, map, p),
                         doctest::Contains("[optimark.regions.unknown_marker] region 'r' lists marker 'nope'"),
                         optimark::invalid_input);
    map.regions = {{"r", {"m0", "m1"}}, {"s", {"m1"}}};
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, map, p),
                         doctest::Contains("marker 'm1' is listed in region 'r' and again in region 's'"),
                         optimark::invalid_input);
    map.regions = {{"r", {"m0", "m0"}}};
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, map, p), doctest::Contains("[optimark.regions.duplicate_marker]"),
                         optimark::invalid_input);
    map.regions = {{"r", {"m0"}}, {"r", {"m1"}}};
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, map, p), doctest::Contains("[optimark.regions.duplicate_region]"),
                         optimark::invalid_input);
    map.regions = {{"r", {}}};
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, map, p), doctest::Contains("[optimark.regions.empty_region]"),
                         optimark::invalid_input);

    auto dup = capture;
    dup.marker_names[2] = "m0";
    CHECK_THROWS_WITH_AS(optimark::compute_layout(dup, optimark::RegionMap::single(dup), p),
                         doctest::Contains("[optimark.capture.duplicate_name] capture 'random': marker name 'm0' is used by markers 0 and 2"),
                         optimark::invalid_input);
    auto inf = capture;
    inf.positions(3, 4) = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH_AS(optimark::compute_layout(inf, all, p), doctest::Contains("[optimark.capture.infinite]"),
                         optimark::invalid_input);

    auto gappy = capture;
    gappy.positions.block(1, 0, 9, 3).setConstant(kNaN);  // m0 present only in frame 0
    CHECK_THROWS_WITH_AS(optimark::compute_layout(gappy, all, p),
                         doctest::Contains("[optimark.region.too_few_frames] region 'all': 1 usable frame(s) of 10 sampled"),
                         optimark::invalid_input);
    p.stride = 10;  // only frame 0 is sampled
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, all, p), doctest::Contains("1 usable frame(s) of 1 sampled"),
                         optimark::invalid_input);

    for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      auto q = every_frame(bad);
      CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, all, q), doctest::Contains("[optimark.parameters.refinement]"),
                           optimark::invalid_input);
    }
    auto s = every_frame();
    s.stride = 0;
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, all, s),
                         doctest::Contains("[optimark.parameters.stride] stride must be at least 1"),
                         optimark::invalid_input);
    auto k = every_frame();
    k.target_count = 5;
    CHECK_THROWS_WITH_AS(optimark::compute_layout(capture, all, k),
                         doctest::Contains("target count 5 exceeds the 4 markers in the regions"), optimark::invalid_input);
    k.target_count = -1;
    CHECK_THROWS_AS(optimark::compute_layout(capture, all, k), optimark::invalid_input);
  }

  TEST_CASE("target count finds every count a fine scan of the factor finds") {
    const auto capture = fixtures::random_capture(40, 300, 43, 20);
    optimark::RegionMap map;
    map.regions = {{"a", {}}, {"b", {}}};
    for (Index m = 0; m < capture.markers(); ++m)
      map.regions[std::size_t(m % 2)].markers.push_back(capture.marker_names[std::size_t(m)]);
    std::set<std::size_t> scanned;
    // mu is small here (~0.014: cross-group correlations of random walks average out), so the
    // factor spans a wide range: tau from ~0 to ~3.
    for (double f = 0.05; f < 250.0; f *= 1.01)
      scanned.insert(optimark::compute_layout(capture, map, every_frame(f)).layout.size());
    REQUIRE(scanned.size() > 5);
    for (std::size_t count : scanned) {
      auto p = every_frame();
      p.target_count = Index(count);
      const auto r = optimark::compute_layout(capture, map, p);
      CAPTURE(count);
      CHECK(r.target.exact);
      CHECK(r.layout.size() == count);
      // Rerunning at the reported factor reproduces the layout.
      CHECK(optimark::compute_layout(capture, map, every_frame(r.refinement)).layout.size() == count);
    }
  }

  TEST_CASE("target count reports the closest reachable count") {
    // Two one-marker regions always give 2 markers: asking for 1 gives 2, reported inexact.
    const auto capture = fixtures::random_capture(2, 10, 47);
    optimark::RegionMap map;
    map.regions = {{"x", {"m0"}}, {"y", {"m1"}}};
    auto p = every_frame();
    p.target_count = 1;
    const auto r = optimark::compute_layout(capture, map, p);
    CHECK(r.layout.size() == 2);
    CHECK(r.target.requested == 1);
    CHECK(r.target.achieved == 2);
    CHECK_FALSE(r.target.exact);
  }

  TEST_CASE("deterministic: the same input gives the same result") {
    const auto capture = fixtures::random_capture(50, 500, 53);
    const auto a = optimark::compute_layout(capture, optimark::RegionMap::single(capture));
    const auto b = optimark::compute_layout(capture, optimark::RegionMap::single(capture));
    REQUIRE(a.layout.size() == b.layout.size());
    for (std::size_t i = 0; i < a.layout.size(); ++i) CHECK(a.layout[i].name == b.layout[i].name);
    CHECK(a.regions[0].mean_correlation == b.regions[0].mean_correlation);
  }
}
