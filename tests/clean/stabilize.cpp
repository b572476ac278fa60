// Tests of clean/stabilize.hpp: known rigid motions are undone, the automatic choice finds the rigid
// markers, and bad requests are refused.
#include <optimark/clean/stabilize.hpp>

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include "fixtures.hpp"

using optimark::Index;

namespace {
/// 10 markers: m0..m4 a rigid cluster (fixed offsets), m5..m9 moving non-rigidly; then every
/// frame f is moved by a known rotation about a pivot and a translation.
struct Scene {
  optimark::Capture face;   // without head motion
  optimark::Capture moved;  // with it
};
Scene make_scene() {
  const Index T = 120, M = 10;
  fixtures::Rng rng(9);
  Scene s;
  s.face.source = "scene";
  s.face.positions.resize(T, 3 * M);
  for (Index m = 0; m < M; ++m) {
    s.face.marker_names.push_back("m" + std::to_string(m));
    const Eigen::Vector3d base(100 * rng.uniform(), 100 * rng.uniform(), 50 * rng.uniform());
    for (Index t = 0; t < T; ++t) {
      Eigen::Vector3d p = base;
      if (m >= 5) p += Eigen::Vector3d(std::sin(0.1 * double(t * m)), 3 * std::cos(0.07 * double(t + m)), 0.5 * double(m - 5) * std::sin(0.2 * double(t)));
      s.face.positions.block<1, 3>(t, 3 * m) = p.transpose();
    }
  }
  s.moved = s.face;
  for (Index t = 0; t < T; ++t) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.05 * std::sin(0.05 * double(t)), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.03 * std::cos(0.04 * double(t)), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d shift(2 * std::sin(0.03 * double(t)), 1.5 * double(t) / double(T), 0.5);
    const Eigen::Vector3d pivot(50, 50, -100);
    for (Index m = 0; m < M; ++m)
      s.moved.positions.block<1, 3>(t, 3 * m) = (R * (s.face.point(t, m) - pivot) + pivot + shift).transpose();
  }
  return s;
}
}  // namespace

TEST_SUITE("stabilize") {
  TEST_CASE("a known rigid head motion is undone on the rigid markers") {
    const auto s = make_scene();
    optimark::StabilizeOptions o;
    o.markers = {"m0", "m1", "m2", "m3", "m4"};
    const auto r = optimark::stabilize(s.moved, o);
    CHECK_FALSE(r.report.automatic);
    CHECK(r.report.rest_frame == 0);
    CHECK(r.report.rms_residual_mm < 1e-9);
    CHECK(r.report.frames_unaligned == 0);
    // Frame 0 of `moved` is the reference: the stabilised capture is `face` carried by the
    // frame-0 motion, so distances to the stabilised rest frame equal those in `face`.
    for (Index t : {0, 37, 119})
      for (Index m = 0; m < 10; ++m) {
        const Eigen::Vector3d a = r.capture.point(t, m) - r.capture.point(0, 0);
        const Eigen::Vector3d b = s.face.point(t, m) - s.face.point(0, 0);
        CHECK(a.norm() == doctest::Approx(b.norm()).epsilon(1e-9));
      }
    // Without stabilisation the rigid markers drift by millimetres.
    CHECK((s.moved.point(119, 0) - s.moved.point(0, 0)).norm() > 1.0);
    CHECK((r.capture.point(119, 0) - r.capture.point(0, 0)).norm() < 1e-9);
  }

  TEST_CASE("the automatic choice finds the rigid markers") {
    const auto s = make_scene();
    CHECK(optimark::most_rigid_markers(s.moved, 5) == std::vector<std::string>{"m0", "m1", "m2", "m3", "m4"});
    optimark::StabilizeOptions o;
    o.auto_count = 4;
    const auto r = optimark::stabilize(s.moved, o);
    CHECK(r.report.automatic);
    REQUIRE(r.report.markers.size() == 4);
    for (const auto& n : r.report.markers) CHECK(n < "m5");
    CHECK(r.report.rms_residual_mm < 1e-9);
  }

  TEST_CASE("frames with fewer than 3 stable markers become missing and are counted") {
    auto s = make_scene();
    for (Index m : {0, 1, 2}) s.moved.positions.block<1, 3>(50, 3 * m).setConstant(std::numeric_limits<double>::quiet_NaN());
    optimark::StabilizeOptions o;
    o.markers = {"m0", "m1", "m2", "m3"};
    const auto r = optimark::stabilize(s.moved, o);
    CHECK(r.report.frames_unaligned == 1);
    CHECK_FALSE(r.capture.present(50, 7));
    CHECK(r.capture.present(51, 7));
  }

  TEST_CASE("refusals name the problem") {
    const auto s = make_scene();
    optimark::StabilizeOptions o;
    o.markers = {"m0", "m1"};
    CHECK_THROWS_WITH_AS(optimark::stabilize(s.moved, o), doctest::Contains("[optimark.stabilize.too_few_markers]"),
                         optimark::invalid_input);
    o.markers = {"m0", "m1", "zz"};
    CHECK_THROWS_WITH_AS(optimark::stabilize(s.moved, o), doctest::Contains("stabilisation marker 'zz' is not in capture"),
                         optimark::invalid_input);
    o.markers = {"m0", "m1", "m1"};
    CHECK_THROWS_AS(optimark::stabilize(s.moved, o), optimark::invalid_input);
    CHECK_THROWS_WITH_AS(optimark::most_rigid_markers(s.moved, 11), doctest::Contains("[optimark.stabilize.count]"),
                         optimark::invalid_input);
  }
}
