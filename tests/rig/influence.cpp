// rig/influence.hpp, rig/drive.hpp, io/weights.hpp and the layout report reader of io/json.hpp:
// weights derived by hand on two or three markers, the no-neighbour rule, mirrored twins,
// driving, weights files, and every error.
#include <doctest/doctest.h>

#include <optimark/rig/drive.hpp>
#include <optimark/rig/influence.hpp>
#include <optimark/io/weights.hpp>
#include <optimark/io/json.hpp>

#include <random>

#include "test_support.hpp"

using namespace optimark;

namespace {
/// Dense markers on the x axis, each its own cluster unless `owner` says otherwise.
InfluenceSources line_sources(const std::vector<double>& x, const std::vector<Index>& owner,
                              const std::vector<std::string>& layout) {
  InfluenceSources s;
  s.layout = layout;
  s.positions = Eigen::MatrixXd::Zero(Index(x.size()), 3);
  for (std::size_t i = 0; i < x.size(); ++i) {
    s.positions(Index(i), 0) = x[i];
    s.names.push_back("d" + std::to_string(i));
  }
  s.owner = owner;
  s.reflected.assign(x.size(), false);
  return s;
}

Eigen::MatrixXd point(double x, double y = 0, double z = 0) {
  Eigen::MatrixXd p(1, 3);
  p << x, y, z;
  return p;
}

/// A user kernel: the hat 1 - d/h.
struct Hat {
  static constexpr const char* name = "hat";
  double operator()(double d, double h) const { return d < h ? 1 - d / h : 0.0; }
};
struct Negative {
  static constexpr const char* name = "negative";
  double operator()(double d, double h) const { return d < h ? -1.0 : 0.0; }
};

Capture small_capture() {
  // Four markers, 4 frames: a and b move together in x, c and d in y.
  Capture c;
  c.marker_names = {"a", "b", "c", "d"};
  c.source = "small";
  c.positions.resize(4, 12);
  for (Index t = 0; t < 4; ++t) {
    const double s = double(t);
    c.positions.row(t) << 0 + s, 0, 0, 10 + s, 0, 0, 0, 20 + s * s, 0, 10, 20 + s * s, 0;
  }
  return c;
}
}  // namespace

namespace {
/// Non-zero up to 3 radii: not a fall-off kernel of the rule (phi = 0 beyond the radius).
struct Wide {
  static constexpr const char* name = "wide";
  double operator()(double dist, double h) const { return dist < 3 * h ? 1.0 : 0.0; }
};
}  // namespace

TEST_SUITE("eval") {
  TEST_CASE_TEMPLATE("a vertex equidistant from two clusters gets 0.5 and 0.5", K, WendlandC2, Gaussian, Hat) {
    const auto s = line_sources({0, 10}, {0, 1}, {"a", "b"});
    InfluenceParameters p;
    p.radius_mm = 20;
    const auto w = compute_influence<K>(s, point(5), p);
    CHECK(w.weights.coeff(0, 0) == doctest::Approx(0.5));
    CHECK(w.weights.coeff(0, 1) == doctest::Approx(0.5));
    CHECK(w.kernel == std::string(K::name));
    CHECK(w.fallback == 0);
  }

  TEST_CASE("Wendland weights derived by hand") {
    // Vertex at x = 2, markers at 0 and 10, radius 10: q = 0.2 and 0.8.
    // phi(0.2) = 0.8^4 * 1.8 = 0.73728, phi(0.8) = 0.2^4 * 4.2 = 0.00672.
    CHECK(WendlandC2{}(2, 10) == doctest::Approx(0.73728));
    CHECK(WendlandC2{}(8, 10) == doctest::Approx(0.00672));
    CHECK(WendlandC2{}(10, 10) == 0.0);
    CHECK(WendlandC2{}(0, 10) == 1.0);
    const auto s = line_sources({0, 10}, {0, 1}, {"a", "b"});
    InfluenceParameters p;
    p.radius_mm = 10;
    const auto w = compute_influence(s, point(2), p);
    CHECK(w.weights.coeff(0, 0) == doctest::Approx(0.73728 / 0.744));
    CHECK(w.weights.coeff(0, 1) == doctest::Approx(0.00672 / 0.744));
    // Summed per cluster: two dense markers of cluster a at 0 and 4 (q 0.2 each), b at 10.
    const auto s2 = line_sources({0, 4, 10}, {0, 0, 1}, {"a", "b"});
    const auto w2 = compute_influence(s2, point(2), p);
    CHECK(w2.weights.coeff(0, 0) == doctest::Approx(2 * 0.73728 / (2 * 0.73728 + 0.00672)));
  }

  TEST_CASE("partition of unity and non-negativity on random points - the k-limit renormalises") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-20, 20);
    InfluenceSources s;
    s.layout = {"k0", "k1", "k2", "k3", "k4"};
    s.positions.resize(37, 3);
    for (Index i = 0; i < 37; ++i) {
      s.positions.row(i) << u(rng), u(rng), u(rng);
      s.owner.push_back(i % 5);
      s.names.push_back("d" + std::to_string(i));
      s.reflected.push_back(false);
    }
    Eigen::MatrixXd v(53, 3);
    for (Index i = 0; i < 53; ++i) v.row(i) << u(rng), u(rng), u(rng);
    for (Index k : {Index(0), Index(2), Index(4)}) {
      InfluenceParameters p;
      p.max_influences = k;
      const auto w = compute_influence(s, v, p);
      const Eigen::MatrixXd dense(w.weights);
      CHECK(w.radius_mm > 0);
      CHECK((dense.array() >= 0).all());
      for (Index i = 0; i < 53; ++i) {
        CHECK(dense.row(i).sum() == doctest::Approx(1.0));
        if (k > 0) CHECK((dense.row(i).array() > 0).count() <= k);
      }
    }
    // Three clusters at 0, 4, 9 (radius 10) seen from 3: keep the two largest, renormalised.
    const auto s3 = line_sources({0, 4, 9}, {0, 1, 2}, {"a", "b", "c"});
    InfluenceParameters p;
    p.radius_mm = 10;
    p.max_influences = 2;
    const auto w = compute_influence(s3, point(3), p);
    const double a = WendlandC2{}(3, 10), b = WendlandC2{}(1, 10);
    CHECK(w.weights.coeff(0, 0) == doctest::Approx(a / (a + b)));
    CHECK(w.weights.coeff(0, 1) == doctest::Approx(b / (a + b)));
    CHECK(w.weights.coeff(0, 2) == 0.0);
    CHECK(w.main_influence(0) == 1);
  }

  TEST_CASE("dense inputs: the k-d tree search gives the every-pair weights and radius to the bit") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-60, 60);
    InfluenceSources s;
    s.layout = {"k0", "k1", "k2", "k3", "k4", "k5", "k6"};
    const Index d = 1500;
    s.positions.resize(d, 3);
    for (Index i = 0; i < d; ++i) {
      s.positions.row(i) << u(rng), u(rng), 0.2 * u(rng);
      if (i == 7) s.positions.row(i) = s.positions.row(3);  // coincident points count (distance 0)
      s.owner.push_back(i % 7);
      s.names.push_back("d" + std::to_string(i));
      s.reflected.push_back(false);
    }
    Eigen::MatrixXd v(400, 3);
    for (Index i = 0; i < 400; ++i) v.row(i) << u(rng), u(rng), u(rng) * (i % 50 == 0 ? 10 : 0.2);  // some far off
    CHECK(default_influence_radius(s.positions, 0) == default_influence_radius(s.positions, d + 1));
    for (Index k : {Index(0), Index(3)}) {
      InfluenceParameters tree, every;
      tree.tree_pairs = 0;
      every.tree_pairs = -1;
      tree.max_influences = every.max_influences = k;
      const auto a = compute_influence(s, v, tree), b = compute_influence(s, v, every);
      CHECK(a.fallback == b.fallback);
      CHECK(a.fallback > 0);  // the far vertices took the nearest cluster
      CHECK(Eigen::MatrixXd(a.weights) == Eigen::MatrixXd(b.weights));
    }
    // A kernel non-zero beyond the radius is refused on the tree path too.
    InfluenceParameters tree;
    tree.tree_pairs = 0;
    tree.radius_mm = 5;
    CHECK_THROWS_WITH_AS(compute_influence<Wide>(s, v, tree), doctest::Contains("[optimark.influence.kernel]"),
                         invalid_input);
  }

  TEST_CASE("no dense marker within the radius: the nearest cluster gets weight 1") {
    const auto s = line_sources({0, 10, 12}, {0, 1, 1}, {"a", "b"});
    InfluenceParameters p;
    p.radius_mm = 5;
    Eigen::MatrixXd v(3, 3);
    v << 100, 0, 0, -50, 0, 0, 1, 0, 0;
    const auto w = compute_influence(s, v, p);
    CHECK(w.fallback == 2);
    CHECK(w.weights.coeff(0, 1) == 1.0);  // nearest: 12 (cluster b)
    CHECK(w.weights.coeff(1, 0) == 1.0);  // nearest: 0 (cluster a)
    CHECK(w.weights.coeff(2, 0) == 1.0);  // within the radius of a only
  }

  TEST_CASE("default radius: 2 x the median nearest-neighbour distance") {
    Eigen::MatrixXd p = Eigen::MatrixXd::Zero(4, 3);
    p.col(0) << 0, 1, 3, 6;  // nearest neighbours 1, 1, 2, 3: median 1.5
    CHECK(default_influence_radius(p) == doctest::Approx(3.0));
    const auto s = line_sources({0, 1, 3, 6}, {0, 0, 1, 1}, {"a", "b"});
    CHECK(compute_influence(s, point(0)).radius_mm == doctest::Approx(3.0));
    CHECK_THROWS_WITH_AS(default_influence_radius(point(0)), doctest::Contains("[optimark.influence.radius]"),
                         invalid_input);
  }

  TEST_CASE("mirrored twins: their cluster is the reflection of the original's") {
    const Capture c = small_capture();
    SymmetryPlane plane;  // x = -5
    plane.normal = Eigen::Vector3d::UnitX();
    plane.offset = -5;
    std::vector<LayoutCluster> clusters = {{"a", "r", {"a", "b"}, 0, ""}, {"a_mirror", "r", {"a", "b"}, 0, "a"}};
    const InfluenceSources s = influence_sources(c, clusters, &plane);
    REQUIRE(s.size() == 4);
    CHECK(s.positions(2, 0) == doctest::Approx(-10));  // a at 0 reflected across x = -5
    CHECK(s.positions(3, 0) == doctest::Approx(-20));  // b at 10
    CHECK(s.reflected[2]);
    InfluenceParameters p;
    p.radius_mm = 4;
    const auto w = compute_influence(s, point(-12), p);
    CHECK(w.weights.coeff(0, 1) == 1.0);
    // The default radius ignores the mirrored copies: a and b are 10 apart.
    CHECK(default_influence_radius(s) == doctest::Approx(20));
    CHECK_THROWS_WITH_AS(influence_sources(c, clusters), doctest::Contains("[optimark.influence.no_plane]"),
                         invalid_input);
  }

  TEST_CASE("errors: a layout from another capture - a bad kernel - bad parameters") {
    const Capture c = small_capture();
    CHECK_THROWS_WITH_AS(influence_sources(c, {{"a", "r", {"a", "zz"}, 0, ""}}),
                         doctest::Contains("layout JSON from a different capture: marker 'zz'"), invalid_input);
    CHECK_THROWS_WITH_AS(influence_sources(c, {{"q", "r", {"a"}, 0, ""}}),
                         doctest::Contains("layout JSON from a different capture: layout marker 'q'"), invalid_input);
    CHECK_THROWS_WITH_AS(influence_sources(c, {{"a", "r", {"a"}, 9, ""}}),
                         doctest::Contains("[optimark.influence.foreign_layout]"), invalid_input);
    CHECK_THROWS_WITH_AS(influence_sources(c, {}), doctest::Contains("[optimark.influence.empty]"), invalid_input);
    const auto s = line_sources({0, 10}, {0, 1}, {"a", "b"});
    CHECK_THROWS_WITH_AS(compute_influence<Negative>(s, point(1)), doctest::Contains("[optimark.influence.kernel]"),
                         invalid_input);
    InfluenceParameters p;
    p.radius_mm = -1;
    CHECK_THROWS_WITH_AS(compute_influence(s, point(1), p), doctest::Contains("[optimark.influence.radius]"),
                         invalid_input);
    p.radius_mm = 0;
    p.max_influences = -2;
    CHECK_THROWS_WITH_AS(compute_influence(s, point(1), p), doctest::Contains("[optimark.influence.max_influences]"),
                         invalid_input);
    CHECK_THROWS_WITH_AS(compute_influence(s, Eigen::MatrixXd::Zero(2, 2)), doctest::Contains("[optimark.influence.vertices]"),
                         invalid_input);
    static_assert(is_falloff_kernel<WendlandC2>::value && is_falloff_kernel<Hat>::value, "kernels");
    static_assert(!is_falloff_kernel<int>::value, "not a kernel");
  }

  TEST_CASE("driving a mesh whose vertices are the layout markers reproduces the markers") {
    // Two clusters far apart (radius 3): every vertex takes its own cluster only.
    Capture c = small_capture();
    const std::vector<LayoutCluster> clusters = {{"a", "r", {"a"}, 0, ""}, {"c", "r", {"c"}, 0, ""}};
    const InfluenceSources s = influence_sources(c, clusters);
    InfluenceParameters p;
    p.radius_mm = 3;
    Eigen::MatrixXd rest(2, 3);
    rest << c.point(0, 0).transpose(), c.point(0, 2).transpose();
    const auto w = compute_influence(s, rest, p);
    const LayoutTracks tracks = layout_tracks(c, clusters);
    const DrivenSequence seq = drive(rest, w, tracks, {0, 1, 2, 3});
    for (Index t = 0; t < 4; ++t) {
      CHECK((seq.positions[std::size_t(t)].row(0) - c.point(t, 0).transpose()).norm() == doctest::Approx(0).epsilon(1e-12));
      CHECK((seq.positions[std::size_t(t)].row(1) - c.point(t, 2).transpose()).norm() == doctest::Approx(0).epsilon(1e-12));
    }
  }

  TEST_CASE("drive equals its naive definition - missing samples hold - twins move reflected") {
    Capture c = small_capture();
    c.positions.block<1, 3>(2, 0).setConstant(std::nan(""));  // a missing at frame 2
    SymmetryPlane plane;
    plane.normal = Eigen::Vector3d::UnitX();
    const std::vector<LayoutCluster> clusters = {{"a", "r", {"a", "b"}, 0, ""}, {"c", "r", {"c", "d"}, 0, ""},
                                                 {"a_mirror", "r", {"a", "b"}, 0, "a"}};
    const LayoutTracks tr = layout_tracks(c, clusters, &plane);
    CHECK(tr.displacement(2, 0) == doctest::Approx(1.0));   // held from frame 1
    CHECK(tr.displacement(3, 0) == doctest::Approx(3.0));
    CHECK(tr.displacement(3, 6) == doctest::Approx(-3.0));  // the twin moves the other way in x
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    InfluenceWeights w;
    w.markers = {"c", "a", "a_mirror"};  // another order than the tracks: matched by name
    Eigen::MatrixXd dense(5, 3);
    for (Index i = 0; i < 5; ++i) {
      dense.row(i) << u(rng), u(rng), u(rng);
      dense.row(i) /= dense.row(i).sum();
    }
    w.weights = dense.sparseView();
    const Eigen::MatrixXd rest = Eigen::MatrixXd::Random(5, 3);
    const auto fast = drive(rest, w, tr, {0, 1, 2, 3}), naive = drive_naive(rest, w, tr, {0, 1, 2, 3});
    for (std::size_t f = 0; f < 4; ++f) CHECK((fast.positions[f] - naive.positions[f]).norm() < 1e-12);
    CHECK_THROWS_WITH_AS(drive(rest, w, tr, {4}), doctest::Contains("[optimark.drive.frame]"), invalid_input);
    CHECK_THROWS_WITH_AS(drive(Eigen::MatrixXd::Zero(4, 3), w, tr, {0}), doctest::Contains("[optimark.drive.size]"),
                         invalid_input);
    w.markers[0] = "zz";
    CHECK_THROWS_WITH_AS(drive(rest, w, tr, {0}), doctest::Contains("'zz'"), invalid_input);
    CHECK(every_nth_frame(10, 3) == std::vector<Index>{0, 3, 6, 9});
    CHECK(every_nth_frame(10, 3, 2) == std::vector<Index>{0, 3});
    CHECK_THROWS_WITH_AS(every_nth_frame(10, 0), doctest::Contains("[optimark.parameters.stride]"), invalid_input);
  }

  TEST_CASE("weights CSV and JSON round trip - malformed weights name their line") {
    const auto s = line_sources({0, 4, 9}, {0, 1, 2}, {"a", "b", "c"});
    Eigen::MatrixXd v(4, 3);
    v << 0, 0, 0, 3, 0, 0, 6, 1, 0, 9, 0, 2;
    const auto w = compute_influence(s, v);
    for (const auto& back : {io::parse_weights_csv(io::format_weights_csv(w)),
                             io::parse_weights_json(io::format_weights_json(w))}) {
      REQUIRE(back.vertices() == 4);
      CHECK(back.markers.size() <= 3);
      for (Index i = 0; i < 4; ++i)
        for (std::size_t k = 0; k < back.markers.size(); ++k) {
          const Index col = Index(std::find(w.markers.begin(), w.markers.end(), back.markers[k]) - w.markers.begin());
          CHECK(back.weights.coeff(i, Index(k)) == doctest::Approx(w.weights.coeff(i, col)).epsilon(1e-9));
        }
    }
    // By extension, in any case: write_weights writes format_weights' bytes, and read_weights
    // reads them back as parse_weights does.
    for (const char* name : {"w.csv", "w.json", "w.JSON", "w.txt"}) {
      CAPTURE(name);
      const bool json = std::string(name) == "w.json" || std::string(name) == "w.JSON";
      const std::string bytes = io::format_weights(w, name);
      CHECK(bytes == (json ? io::format_weights_json(w) : io::format_weights_csv(w)));
      if (json) CHECK(bytes == io::weights_to_json(w).dump(1) + "\n");  // the JSON value's text
      const auto path = optimark_test::temp_path(name);
      io::write_weights(path.string(), w);
      CHECK(optimark_test::read_text(path) == bytes);
      CHECK(io::read_weights(path.string()).markers == io::parse_weights(bytes, name).markers);
      CHECK(io::read_weights(path.string()).weights.nonZeros() == w.weights.nonZeros());
    }
    const auto err = [](const std::string& text, const std::string& what) {
      CHECK_THROWS_WITH_AS(io::parse_weights_csv(text, "w.csv"), doctest::Contains(what.c_str()), parse_error);
    };
    err("v,m,w\n", "w.csv, line 1: expected the header");
    err("", "empty file");
    err("vertex,marker,weight\n", "no weight rows");
    err("vertex,marker,weight\n0,a,1\n1,a,0.5\n", "line 3: the weights of vertex 1 sum to 0.5");
    err("vertex,marker,weight\n0,a,1\n2,a,1\n", "vertex 1 has no weight");
    err("vertex,marker,weight\n0,a,x\n", "line 2: expected a finite weight");
    err("vertex,marker,weight\n0,a,-1\n", "line 2: expected a finite weight");
    err("vertex,marker,weight\n-1,a,1\n", "line 2: expected a vertex index");
    err("vertex,marker,weight\n0,a,1,2\n", "line 2: expected 3 fields");
    err("vertex,marker,weight\n0,a,0.5\n0,a,0.5\n", "line 3: vertex 0 and marker 'a' appear twice");
    err("vertex,marker,weight\n0,,1\n", "line 2: empty marker name");
    CHECK_THROWS_WITH_AS(io::parse_weights_json(R"({"markers": ["a"], "weights": [[[1, 1.0]]]})"),
                         doctest::Contains("outside \"markers\""), parse_error);
    CHECK_THROWS_WITH_AS(io::parse_weights_json(R"({"markers": ["a"]})"), doctest::Contains("[optimark.weights.shape]"),
                         parse_error);
  }

  TEST_CASE("layout report read back: clusters - rest frames - twins - the plane") {
    Capture c = small_capture();
    LayoutParameters params;
    params.stride = 1;
    const LayoutResult result = compute_layout(c, RegionMap::single(c), params);
    SymmetryPlane plane;
    plane.normal = Eigen::Vector3d::UnitX();
    plane.offset = -5;
    plane.method = "midline";
    const auto twins = mirror_layout(result, c, plane, 1.0);
    io::LayoutReportOptions options;
    options.mirror = io::LayoutReportOptions::Mirror{plane, twins, 1.0};
    const auto j = io::layout_to_json(result, c, options);
    const io::LayoutReport r = io::parse_layout_json(j.dump(), "l.json");
    CHECK(r.frames == 4);
    CHECK(r.markers == 4);
    REQUIRE(r.regions.size() == 1);
    CHECK(r.regions[0].clusters.size() == result.regions[0].clustering.clusters.size());
    CHECK(r.layout.size() == result.layout.size() + twins.size());
    CHECK(r.has_plane);
    CHECK(r.plane.offset == doctest::Approx(-5));
    const auto clusters = io::layout_clusters(r, "l.json");
    const auto direct = layout_clusters(result, twins);
    REQUIRE(clusters.size() == direct.size());
    for (std::size_t k = 0; k < clusters.size(); ++k) {
      CHECK(clusters[k].marker == direct[k].marker);
      CHECK(clusters[k].members == direct[k].members);
      CHECK(clusters[k].mirror_of == direct[k].mirror_of);
    }
    CHECK_THROWS_WITH_AS(io::parse_layout_json(R"({"regions": []})", "l.json"),
                         doctest::Contains("[optimark.layout_json.shape] l.json"), parse_error);
    CHECK_THROWS_WITH_AS(io::parse_layout_json(R"({"regions": [{"name": "r"}], "layout": []})", "l.json"),
                         doctest::Contains("regions[0]: expected an array \"markers\""), parse_error);
    CHECK_THROWS_WITH_AS(
        io::parse_layout_json(R"({"regions": [], "layout": [{"name": "a", "region": "r", "position": [1, 2]}]})"),
        doctest::Contains("layout[0]: expected \"position\""), parse_error);
    const auto orphan = io::parse_layout_json(R"({"regions": [], "layout": [{"name": "a", "region": "r", "position": [1, 2, 3]}]})");
    CHECK_THROWS_WITH_AS(io::layout_clusters(orphan, "l.json"), doctest::Contains("represents no cluster"), parse_error);
  }
}
