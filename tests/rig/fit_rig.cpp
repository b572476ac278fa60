// rig/fit_sparse.hpp and rig/fit_rig.hpp: forward selection against its definition, the
// sparse model at P = K against the dense ridge, a vertex that is a layout marker, the ridge
// search and the held-out error against a naive cross-validation, what the vertices are, and
// determinism.
#include <doctest/doctest.h>

#include <optimark/eval/linear_map.hpp>
#include <optimark/rig/fit_rig.hpp>

#include <cstring>

#include "fixtures.hpp"

using namespace optimark;

namespace {
/// A sample of K markers and V vertices over N frames: each vertex a random mix of a few
/// markers plus noise, so that the selection has a right answer and no ties.
RigSample random_sample(Index k, Index v, Index n, std::uint64_t seed) {
  fixtures::Rng rng(seed);
  RigSample s;
  s.x.resize(n, 3 * k);
  for (Index c = 0; c < 3 * k; ++c) {
    double walk = 0;
    for (Index t = 0; t < n; ++t) s.x(t, c) = (walk += rng.uniform() - 0.5);
  }
  s.y.resize(n, 3 * v);
  for (Index j = 0; j < 3 * v; ++j) {
    for (Index t = 0; t < n; ++t) s.y(t, j) = 0.05 * (rng.uniform() - 0.5);
    for (int term = 0; term < 3; ++term) {
      const Index c = Index(rng.next() % std::uint64_t(3 * k));
      s.y.col(j) += (rng.uniform() - 0.3) * s.x.col(c);
    }
  }
  for (Index m = 0; m < k; ++m) s.markers.push_back("k" + std::to_string(m));
  s.marker_rest = Eigen::MatrixXd::Zero(k, 3);
  s.rest = Eigen::MatrixXd::Zero(v, 3);
  for (Index i = 0; i < v; ++i) s.rest(i, 0) = double(i);
  for (Index t = 0; t < n; ++t) s.frames.push_back(t);
  for (Index i = 0; i + 1 < v; ++i) s.edges.emplace_back(i, i + 1);
  s.edges_from = "a chain";
  return s;
}

Eigen::MatrixXd centred_gram(const Eigen::MatrixXd& x) {
  const Eigen::MatrixXd xc = x.rowwise() - x.colwise().mean();
  return xc.transpose() * xc;
}

bool same_bits(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  for (Index c = 0; c < a.outerSize(); ++c) {
    Eigen::SparseMatrix<double>::InnerIterator i(a, c), j(b, c);
    for (; i && j; ++i, ++j)
      if (i.row() != j.row() || std::memcmp(&i.valueRef(), &j.valueRef(), sizeof(double)) != 0) return false;
    if (bool(i) != bool(j)) return false;
  }
  return true;
}
}  // namespace

TEST_SUITE("rig") {
  TEST_CASE("sparse fit: forward selection equals its definition at every P") {
    const RigSample s = random_sample(7, 6, 40, 11);
    Eigen::MatrixXd a = centred_gram(s.x);
    a.diagonal().array() += 1e-3 * a.trace() / double(a.rows());
    const Eigen::MatrixXd yc = s.y.rowwise() - s.y.colwise().mean();
    const Eigen::MatrixXd xc = s.x.rowwise() - s.x.colwise().mean();
    const Eigen::MatrixXd b = xc.transpose() * yc;
    for (Index v = 0; v < 6; ++v)
      for (Index p = 0; p <= 8; ++p) {
        const SparseSelection fast = select_markers(a, b.middleCols(3 * v, 3), p);
        const SparseSelection naive = select_markers_naive(a, b.middleCols(3 * v, 3), p);
        INFO("vertex " << v << ", P = " << p);
        CHECK(fast.markers == naive.markers);
        CHECK(Index(fast.markers.size()) == std::min<Index>(p, 7));
        REQUIRE(fast.coefficients.rows() == naive.coefficients.rows());
        if (p > 0) CHECK((fast.coefficients - naive.coefficients).cwiseAbs().maxCoeff() <= 1e-12);
      }
    // A vertex that does not move selects nothing.
    CHECK(select_markers(a, Eigen::MatrixXd::Zero(21, 3), 4).markers.empty());
    CHECK_THROWS_WITH_AS(select_markers(a, b.leftCols(2), 1), doctest::Contains("[optimark.rig.selection]"), invalid_input);
  }

  TEST_CASE("sparse fit: P = K is the dense ridge map per vertex, and linear is evaluate's map") {
    const RigSample s = random_sample(5, 9, 50, 12);
    const double ridge = 1e-3;
    const LinearMap reference = fit_linear_map(s.x, s.y, ridge);  // eval/linear_map.hpp: the LDLT solve
    RigFitParameters p;
    p.ridges = {ridge};
    for (const char* model : {"linear", "sparse"}) {
      p.model = model;
      p.max_markers = 5;
      const DrivingModel m = fit_driving_model(s, p);
      INFO(model);
      CHECK(m.ridge == ridge);
      const Eigen::MatrixXd w = Eigen::MatrixXd(m.weights);
      CHECK((w - reference.coefficients).cwiseAbs().maxCoeff() <= 1e-9);
      CHECK((m.offset - reference.intercept).cwiseAbs().maxCoeff() <= 1e-9);
    }
  }

  TEST_CASE("sparse fit: a vertex at a layout marker is reproduced at P = 1") {
    RigSample s = random_sample(4, 3, 30, 13);
    s.y.middleCols(3, 3) = s.x.middleCols(6, 3);  // vertex 1 = marker 2
    RigFitParameters p;
    p.model = "sparse";
    p.max_markers = 1;
    p.ridges = {1e-14};
    const DrivingModel m = fit_driving_model(s, p);
    const Eigen::MatrixXd w = Eigen::MatrixXd(m.weights);
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(12, 3);
    expected.middleRows(6, 3) = Eigen::Matrix3d::Identity();
    CHECK((w.middleCols(3, 3) - expected).cwiseAbs().maxCoeff() <= 1e-9);
    CHECK(m.offset.segment(3, 3).cwiseAbs().maxCoeff() <= 1e-9);
    const Eigen::MatrixXd u = m.displacements(s.x);
    CHECK((u.middleCols(3, 3) - s.x.middleCols(6, 3)).cwiseAbs().maxCoeff() <= 1e-9);
    // Every vertex uses at most P markers: 9 entries a vertex at most.
    for (Index c = 0; c < m.weights.cols(); ++c) CHECK(Eigen::SparseVector<double>(m.weights.col(c)).nonZeros() <= 3);
  }

  TEST_CASE("rig fit: the ridge and the held-out error are a naive block cross-validation's") {
    const RigSample s = random_sample(6, 8, 60, 14);
    RigFitParameters p;
    p.folds = 4;
    p.ridges = {1e-6, 1e-2, 10.0};
    p.max_markers = 2;
    for (const char* model : {"linear", "sparse"}) {
      p.model = model;
      const DrivingModel m = fit_driving_model(s, p);
      INFO(model);
      // Naive: per block, per ridge, fit on the other rows (fit_linear_map, or every vertex's
      // naive selection), and sum the squared 3D errors of the block.
      std::vector<double> sse(3, 0.0), edge(3, 0.0);
      for (Index b = 0; b < 4; ++b) {
        const Index b0 = b * 60 / 4, b1 = (b + 1) * 60 / 4;
        std::vector<Index> train;
        for (Index t = 0; t < 60; ++t)
          if (t < b0 || t >= b1) train.push_back(t);
        const Eigen::MatrixXd xr = s.x(train, Eigen::all), yr = s.y(train, Eigen::all);
        for (std::size_t r = 0; r < 3; ++r) {
          Eigen::MatrixXd est(b1 - b0, s.y.cols());
          if (p.model == "linear") {
            const LinearMap f = fit_linear_map(xr, yr, p.ridges[r]);
            est = (s.x.middleRows(b0, b1 - b0) * f.coefficients).rowwise() + f.intercept;
          } else {
            Eigen::MatrixXd a = centred_gram(xr);
            a.diagonal().array() += p.ridges[r] * a.trace() / double(a.rows());
            const Eigen::RowVectorXd mx = xr.colwise().mean(), my = yr.colwise().mean();
            const Eigen::MatrixXd bb = (xr.rowwise() - mx).transpose() * (yr.rowwise() - my);
            for (Index v = 0; v < 8; ++v) {
              const SparseSelection sel = select_markers_naive(a, bb.middleCols(3 * v, 3), 2);
              for (Index t = b0; t < b1; ++t) {
                Eigen::RowVector3d e = my.segment(3 * v, 3);
                for (std::size_t i = 0; i < sel.markers.size(); ++i)
                  e += (s.x.block<1, 3>(t, 3 * sel.markers[i]) - mx.segment(3 * sel.markers[i], 3)) *
                       sel.coefficients.middleRows(3 * Index(i), 3);
                est.block<1, 3>(t - b0, 3 * v) = e;
              }
            }
          }
          const Eigen::MatrixXd truth = s.y.middleRows(b0, b1 - b0);
          sse[r] += (est - truth).squaredNorm();
          for (Index v = 0; v + 1 < 8; ++v)
            edge[r] += ((est.middleCols(3 * v, 3) - est.middleCols(3 * v + 3, 3)) -
                        (truth.middleCols(3 * v, 3) - truth.middleCols(3 * v + 3, 3)))
                           .squaredNorm();
        }
      }
      const std::size_t best = std::size_t(std::min_element(sse.begin(), sse.end()) - sse.begin());
      CHECK(m.ridge == p.ridges[best]);
      REQUIRE(m.fit.ridge_rmse_mm.size() == 3);
      for (std::size_t r = 0; r < 3; ++r) CHECK(m.fit.ridge_rmse_mm[r] == doctest::Approx(std::sqrt(sse[r] / (60.0 * 8))));
      CHECK(m.fit.rmse_mm == doctest::Approx(std::sqrt(sse[best] / (60.0 * 8))));
      CHECK(m.fit.edge_rmse_mm == doctest::Approx(std::sqrt(edge[best] / (60.0 * 7))));
      CHECK(m.fit.folds == 4);
    }
  }

  TEST_CASE("rig fit: the same model bit for bit, for any thread count") {
    const RigSample s = random_sample(8, 700, 40, 15);  // several chunks of 256 vertices
    RigFitParameters p;
    p.max_markers = 3;
    p.cv_vertices = 100;
    const DrivingModel one = fit_driving_model(s, p);
    p.threads = 2;
    const DrivingModel two = fit_driving_model(s, p);
    const DrivingModel again = fit_driving_model(s, p);
    CHECK(same_bits(one.weights, two.weights));
    CHECK(same_bits(two.weights, again.weights));
    CHECK(std::memcmp(one.offset.data(), two.offset.data(), sizeof(double) * std::size_t(one.offset.size())) == 0);
    CHECK(one.ridge == two.ridge);
    CHECK(std::memcmp(&one.fit.rmse_mm, &two.fit.rmse_mm, sizeof(double)) == 0);
  }

  TEST_CASE("rig sample: the dense markers, a one-to-one mesh, an interpolated mesh") {
    const Capture c = fixtures::random_capture(9, 30, 21);
    std::vector<LayoutCluster> clusters;
    for (Index g = 0; g < 3; ++g) {
      LayoutCluster lc{c.marker_names[std::size_t(g)], "face", {}, 0, ""};
      for (Index m = 0; m < 9; ++m)
        if (m % 3 == g) lc.members.push_back(c.marker_names[std::size_t(m)]);
      clusters.push_back(lc);
    }
    RigFitParameters p;
    const RigSample dense = rig_sample(c, clusters, nullptr, nullptr, p);
    CHECK(dense.vertices == "dense markers");
    REQUIRE(dense.rest.rows() == 9);
    for (Index m = 0; m < 9; ++m) CHECK((dense.rest.row(m).transpose() - c.point(0, m)).norm() == 0);
    CHECK(dense.y(5, 3 * 4 + 1) == c.positions(5, 3 * 4 + 1) - c.positions(0, 3 * 4 + 1));
    CHECK(dense.x(5, 3 * 2) == c.positions(5, 3 * 2) - c.positions(0, 3 * 2));
    CHECK(Index(dense.edges.size()) >= 9 * 6 / 2);
    Mesh mesh;
    mesh.vertices = dense.rest;
    mesh.vertices.col(0).array() += 0.49;  // within 0.5 mm: the capture's own mesh
    CHECK(rig_sample(c, clusters, nullptr, &mesh, p).vertices == "mesh (one to one)");
    mesh.vertices(8, 0) += 0.02;  // one vertex 0.51 mm away: interpolated
    const RigSample moved = rig_sample(c, clusters, nullptr, &mesh, p);
    CHECK(moved.vertices == "mesh (interpolated)");
    // Interpolated targets are a partition of unity of the dense markers' displacements.
    CHECK(moved.interpolation.rows() == 9);
    for (Index v = 0; v < 9; ++v) CHECK(moved.interpolation.row(v).sum() == doctest::Approx(1.0));
    const Eigen::MatrixXd u = moved.interpolation * Eigen::MatrixXd(dense.y.row(7).reshaped(3, 9).transpose());
    CHECK((moved.y.row(7).reshaped(3, 9).transpose() - u).cwiseAbs().maxCoeff() <= 1e-12);
    p.model = "spline";
    CHECK_THROWS_WITH_AS(rig_sample(c, clusters, nullptr, nullptr, p), doctest::Contains("[optimark.rig.model]"),
                         invalid_input);
    p.model = "sparse";
    p.max_markers = 0;
    CHECK_THROWS_WITH_AS(rig_sample(c, clusters, nullptr, nullptr, p), doctest::Contains("[optimark.rig.max_markers]"),
                         invalid_input);
  }
}
