// rig/driving_model.hpp and rig/edges.hpp: the seam's formula on hand-derived values, the
// influence model against drive(), a performance's tracks by name, and the edge error.
#include <doctest/doctest.h>

#include <optimark/rig/driving_model.hpp>
#include <optimark/rig/edges.hpp>
#include <optimark/rig/fit_rig.hpp>

#include <algorithm>

#include "fixtures.hpp"

using namespace optimark;

namespace {
/// Three layout markers m0, m1, m2 of a random capture, each the cluster of the markers of its
/// latent motion (m % 3).
std::vector<LayoutCluster> three_clusters(const Capture& c) {
  std::vector<LayoutCluster> out;
  for (Index g = 0; g < 3; ++g) {
    LayoutCluster lc{c.marker_names[std::size_t(g)], "face", {}, 0, ""};
    for (Index m = 0; m < c.markers(); ++m)
      if (m % 3 == g) lc.members.push_back(c.marker_names[std::size_t(m)]);
    out.push_back(lc);
  }
  return out;
}
}  // namespace

TEST_SUITE("rig") {
  TEST_CASE("driving model: u = c + d W on hand-derived values") {
    // One marker, two vertices: vertex 0 follows the marker's x into its own x and y at 1/2,
    // vertex 1 follows its z at 2, with c = (0.1, 0, 0, 0, 0, -1).
    DrivingModel m;
    m.model = "linear";
    m.markers = {"a"};
    m.rest = Eigen::MatrixXd::Zero(2, 3);
    m.rest(1, 0) = 10;
    m.offset = Eigen::RowVectorXd::Zero(6);
    m.offset(0) = 0.1;
    m.offset(5) = -1;
    m.weights.resize(3, 6);
    m.weights.insert(0, 0) = 0.5;
    m.weights.insert(0, 1) = 0.5;
    m.weights.insert(2, 5) = 2;
    Eigen::MatrixXd d(2, 3);
    d << 2, 0, 0,  //
        0, 7, 3;
    const Eigen::MatrixXd u = m.displacements(d);
    REQUIRE(u.rows() == 2);
    REQUIRE(u.cols() == 6);
    CHECK(u(0, 0) == doctest::Approx(1.1));
    CHECK(u(0, 1) == doctest::Approx(1.0));
    CHECK(u(0, 5) == doctest::Approx(-1.0));
    CHECK(u(1, 0) == doctest::Approx(0.1));
    CHECK(u(1, 1) == doctest::Approx(0.0));
    CHECK(u(1, 5) == doctest::Approx(5.0));  // -1 + 2 * 3
    const Eigen::MatrixXd p = m.positions(Eigen::RowVector3d(0, 7, 3));
    CHECK(p(1, 0) == doctest::Approx(10.0));
    CHECK(p(1, 2) == doctest::Approx(5.0));
    CHECK_THROWS_WITH_AS(m.displacements(Eigen::MatrixXd::Zero(1, 6)), doctest::Contains("[optimark.rig.size]"),
                         invalid_input);
  }

  TEST_CASE("driving model: the influence model drives as drive() does today") {
    const Capture c = fixtures::random_capture(12, 40, 7);
    const auto clusters = three_clusters(c);
    Mesh mesh;  // a few points near the dense markers and one far away (the nearest-cluster rule)
    mesh.vertices.resize(5, 3);
    for (Index v = 0; v < 4; ++v) mesh.vertices.row(v) = c.point(0, 2 * v).transpose() + Eigen::RowVector3d(1, -2, 0.5);
    mesh.vertices.row(4) << 5000, 5000, 5000;
    const InfluenceSources sources = influence_sources(c, clusters);
    const InfluenceWeights w = compute_influence(sources, mesh.vertices);
    const LayoutTracks tracks = layout_tracks(c, clusters);
    const std::vector<Index> frames = every_nth_frame(c.frames(), 3);
    const DrivenSequence today = drive(mesh.vertices, w, tracks, frames);
    RigFitParameters p;
    p.model = "influence";
    const DrivingModel rig = fit_driving_model(c, clusters, nullptr, &mesh, p);
    CHECK(rig.fit.vertices == "mesh (interpolated)");
    CHECK(rig.offset.isZero(0));
    const DrivenSequence now = drive(rig, tracks, frames);
    REQUIRE(now.positions.size() == today.positions.size());
    double worst = 0;
    for (std::size_t i = 0; i < now.positions.size(); ++i)
      worst = std::max(worst, (now.positions[i] - today.positions[i]).cwiseAbs().maxCoeff());
    CHECK(worst < 1e-9);
    CHECK(now.frames == today.frames);
  }

  TEST_CASE("driving model: a performance's tracks are matched by name, extra markers ignored, gaps held") {
    Capture c = fixtures::capture_from({"extra", "b", "a"}, {{{{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}}},
                                                             {{{1, 2, 3, 4}, {0, 0, 0, 0}, {5, 5, 5, 9}}},
                                                             {{{10, 11, 12, 13}, {1, 1, 1, 1}, {2, 2, 2, 2}}}});
    c.positions(2, 3) = std::numeric_limits<double>::quiet_NaN();  // b missing at frame 2: held
    const LayoutTracks tr = performance_tracks(c, {"a", "b"}, 1);
    REQUIRE(tr.displacement.rows() == 4);
    REQUIRE(tr.displacement.cols() == 6);
    // a from frame 1 (11, 1, 2): x = -1, 0, 1, 2
    CHECK(tr.displacement(0, 0) == -1);
    CHECK(tr.displacement(3, 0) == 2);
    // b from frame 1 (2, 0, 5): x = -1, 0, held 0, 2; z = 0, 0, held 0, 4
    CHECK(tr.displacement(0, 3) == -1);
    CHECK(tr.displacement(2, 3) == 0);
    CHECK(tr.displacement(3, 3) == 2);
    CHECK(tr.displacement(3, 5) == 4);
    CHECK_THROWS_WITH_AS(performance_tracks(c, {"a", "nose_tip"}), doctest::Contains("[optimark.drive.missing_marker]"),
                         invalid_input);
    CHECK_THROWS_WITH_AS(performance_tracks(c, {"a", "nose_tip"}), doctest::Contains("'nose_tip'"), invalid_input);
    CHECK_THROWS_WITH_AS(performance_tracks(c, {"a"}, 4), doctest::Contains("[optimark.drive.rest_frame]"), invalid_input);
    CHECK_THROWS_WITH_AS(performance_tracks(c, {"b"}, 2), doctest::Contains("[optimark.drive.missing_rest]"), invalid_input);
  }

  TEST_CASE("edges: a mesh's sides once each, and the edge RMSE by hand") {
    Mesh m;
    m.vertices = Eigen::MatrixXd::Zero(5, 3);
    m.faces = {MeshFace{{0, 1, 2, 3}, {}, {}}, MeshFace{{2, 1, 4}, {}, {}}};
    const std::vector<Edge> e = mesh_edges(m);
    const std::vector<Edge> expected = {{0, 1}, {0, 3}, {1, 2}, {1, 4}, {2, 3}, {2, 4}};
    CHECK(e == expected);
    // Two vertices, two frames. Truth: vertex 1 moves (1, 0, 0) then (2, 0, 0); estimate:
    // both vertices move together by the truth of vertex 1, so the edge (0, 1) is off by
    // (1, 0, 0) then (2, 0, 0): edge RMSE = sqrt((1 + 4) / 2); the vertex 1 error is 0.
    Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(2, 6), est = Eigen::MatrixXd::Zero(2, 6);
    truth(0, 3) = 1;
    truth(1, 3) = 2;
    est(0, 0) = est(0, 3) = 1;
    est(1, 0) = est(1, 3) = 2;
    CHECK(edge_rmse(truth, est, {{0, 1}}) == doctest::Approx(std::sqrt(2.5)));
    CHECK(edge_squared_error(truth, truth, {{0, 1}}) == 0);
    CHECK_THROWS_WITH_AS(edge_squared_error(truth, est, {{0, 2}}), doctest::Contains("[optimark.edges.index]"),
                         invalid_input);
  }

  TEST_CASE("edges: k nearest neighbours are the brute-force ones") {
    fixtures::Rng rng(3);
    Eigen::MatrixXd p(300, 3);
    for (Index i = 0; i < p.rows(); ++i)
      for (Index a = 0; a < 3; ++a) p(i, a) = 100 * rng.uniform() * (a == 2 ? 0.1 : 1.0);
    for (Index k : {1, 4, 6}) {
      std::vector<Edge> brute;
      for (Index i = 0; i < p.rows(); ++i) {
        std::vector<std::pair<double, Index>> d;
        for (Index j = 0; j < p.rows(); ++j)
          if (j != i) d.emplace_back((p.row(i) - p.row(j)).norm(), j);
        std::sort(d.begin(), d.end());
        for (Index n = 0; n < k; ++n)
          brute.emplace_back(std::min(i, d[std::size_t(n)].second), std::max(i, d[std::size_t(n)].second));
      }
      std::sort(brute.begin(), brute.end());
      brute.erase(std::unique(brute.begin(), brute.end()), brute.end());
      CHECK(neighbour_edges(p, k) == brute);
    }
  }
}
