// Tests of synth/face_4d.hpp: a real 4D face's statistics, measured here from their
// definitions (Pearson per axis, summed; principal components of the displacements), on
// several seeds; its shape, determinism and refusals; and the contrast with synthesize_dense,
// whose statistics are far from a face's (the reason this generator exists).
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face_4d.hpp>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <doctest/doctest.h>

using optimark::Index;

namespace face_4d_test {
struct Statistics {
  double mean_summed = 0;  // mean over i != j of R_ij = r^x_ij + r^y_ij + r^z_ij
  double above_2_6 = 0;    // share of the pairs i != j with R_ij > 2.6
  int modes_90 = 0;        // principal components for 90 % of the displacements' variance
};

Statistics statistics(const optimark::Capture& c) {
  const Index t = c.frames(), m = c.markers();
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(m, m);
  for (Index a = 0; a < 3; ++a) {  // Pearson: centred columns of unit norm, their inner products
    Eigen::MatrixXd x(t, m);
    for (Index j = 0; j < m; ++j) x.col(j) = c.positions.col(3 * j + a);
    x.rowwise() -= x.colwise().mean();
    for (Index j = 0; j < m; ++j) x.col(j) /= x.col(j).norm();
    r += x.transpose() * x;
  }
  Statistics s;
  double sum = 0, above = 0;
  for (Index j = 0; j < m; ++j)
    for (Index i = 0; i < m; ++i)
      if (i != j) sum += r(i, j), above += r(i, j) > 2.6 ? 1 : 0;
  const double pairs = double(m) * double(m - 1);
  s.mean_summed = sum / pairs;
  s.above_2_6 = above / pairs;
  Eigen::MatrixXd d = c.positions.rowwise() - c.positions.row(0);
  d.rowwise() -= d.colwise().mean();
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(d * d.transpose()).eigenvalues().reverse();
  double cum = 0;
  while (cum < 0.9 * ev.sum()) cum += ev(s.modes_90++);
  return s;
}
}  // namespace face_4d_test

TEST_SUITE("synth") {
  TEST_CASE("synthesize_4d_face has a real 4D face's statistics on every seed tried") {
    // The real face (35,709 vertices x 67 frames): mean summed correlation 1.70, 14 % of pairs
    // above 2.6, 4 principal modes for 90 % of the variance. The aims: 1.5-1.9, 10-20 %, 4-8.
    for (std::uint64_t seed : {1, 2, 3, 4}) {
      const auto s = face_4d_test::statistics(optimark::synthesize_4d_face(1200, 67, seed));
      std::printf("synthesize_4d_face(1200, 67, %d): mean summed correlation %.3f, %.1f %% of pairs above 2.6, "
                  "%d modes for 90 %% of the variance\n",
                  int(seed), s.mean_summed, 100 * s.above_2_6, s.modes_90);
      CAPTURE(seed);
      CHECK(s.mean_summed >= 1.5);
      CHECK(s.mean_summed <= 1.9);
      CHECK(s.above_2_6 >= 0.10);
      CHECK(s.above_2_6 <= 0.20);
      CHECK(s.modes_90 >= 4);
      CHECK(s.modes_90 <= 8);
    }
    // What the older generator gives on the same sizes: far from a face.
    const auto dense = face_4d_test::statistics(optimark::synthesize_dense(1200, 67, 3));
    CHECK(dense.mean_summed < 0.6);
    CHECK(dense.modes_90 <= 3);
  }

  TEST_CASE("synthesize_4d_face is deterministic, well formed and at rest at frame 0") {
    const auto a = optimark::synthesize_4d_face(400, 30, 7), b = optimark::synthesize_4d_face(400, 30, 7);
    const auto c = optimark::synthesize_4d_face(400, 30, 8);
    CHECK(a.positions == b.positions);  // bit for bit
    CHECK(a.marker_names == b.marker_names);
    CHECK(a.positions != c.positions);
    CHECK(a.positions.rows() == 30);
    CHECK(a.positions.cols() == 1200);
    CHECK(a.marker_names.front() == "v0");
    CHECK(a.marker_names.back() == "v399");
    CHECK(a.frame_rate == 60.0);
    CHECK(a.positions.allFinite());
    CHECK_NOTHROW(optimark::validate_capture(a));
    // Frame 0 is the rest pose: there the modes contribute nothing, so frame 0 differs from the
    // sheet's rest position by the noise alone (0.02 mm uniform: at most 0.01 mm).
    for (Index m = 0; m < a.markers(); ++m) {
      const double u = (a.positions(0, 3 * m) + 70) / 140, v = (a.positions(0, 3 * m + 1) + 90) / 180;
      const double z = 60 - 160 * ((u - 0.5) * (u - 0.5) + (v - 0.5) * (v - 0.5));
      CHECK(std::abs(a.positions(0, 3 * m + 2) - z) < 0.05);
    }
    // The motion is millimetres, not noise: the largest displacement from frame 0 is mm-sized.
    const Eigen::MatrixXd d = a.positions.rowwise() - a.positions.row(0);
    CHECK(d.cwiseAbs().maxCoeff() > 2.0);
    CHECK(d.cwiseAbs().maxCoeff() < 60.0);
    // Fewer frames than modes: only the first `frames` activations are kept, still well formed.
    const auto few = optimark::synthesize_4d_face(50, 3, 1);
    CHECK(few.positions.rows() == 3);
    CHECK(few.positions.allFinite());
    CHECK_THROWS_WITH_AS(optimark::synthesize_4d_face(0, 10, 1), doctest::Contains("synth.size"), optimark::invalid_input);
    CHECK_THROWS_WITH_AS(optimark::synthesize_4d_face(10, 1, 1), doctest::Contains("synth.size"), optimark::invalid_input);
  }
}
