// Tests of clean/stabilize.hpp: known rigid motions are undone, the automatic choice finds the rigid
// markers, the nearest-neighbour rule against its brute-force definition and against the
// all-pairs rule (on the built-in capture and the AnimFace takes: Facial motion-capture data
// by Miguel Ramos Carretero (AnimFace, Bournemouth University, 2019), CC BY-SA 4.0), and bad
// requests are refused.
#include <optimark/clean/stabilize.hpp>
#include <optimark/io/maya_ascii.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>

#include <cstdio>

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "test_support.hpp"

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

  TEST_CASE("the neighbour search equals its brute-force definition - ties and gaps included") {
    // Awkward sizes; a lattice (many exactly equal distances, so the k-th neighbour ties);
    // coincident markers; a marker never present and markers absent from frame 0 (their rest
    // position is their first present frame).
    for (Index m : {Index(1), Index(2), Index(7), Index(40), Index(333)}) {
      optimark::Capture c = optimark::synthesize_dense(m, 5, std::uint64_t(m));
      if (m >= 40) {
        for (Index j = 0; j < 27; ++j)  // a 3 x 3 x 3 lattice, 2 mm apart
          for (Index t = 0; t < c.frames(); ++t)
            c.positions.block<1, 3>(t, 3 * j) = Eigen::RowVector3d(2.0 * double(j % 3), 2.0 * double((j / 3) % 3),
                                                                   2.0 * double(j / 9));
        c.positions.col(3 * 30) = c.positions.col(3 * 31);  // markers 30 and 31 coincide
        c.positions.col(3 * 30 + 1) = c.positions.col(3 * 31 + 1);
        c.positions.col(3 * 30 + 2) = c.positions.col(3 * 31 + 2);
        c.positions.col(3 * 33).setConstant(std::numeric_limits<double>::quiet_NaN());  // never present
        c.positions(0, 3 * 34) = std::numeric_limits<double>::quiet_NaN();             // absent at frame 0
        c.positions.block(0, 3 * 35, 3, 1).setConstant(std::numeric_limits<double>::quiet_NaN());
      }
      for (Index k : {Index(1), Index(3), Index(6), Index(32)}) {
        CAPTURE(m);
        CAPTURE(k);
        const auto fast = optimark::detail::rest_neighbours(c, k);
        const auto ref = optimark::detail::rest_neighbours_brute_force(c, k);
        CHECK(fast == ref);
        for (Index i = 0; i < m; ++i) {
          const auto& n = ref[std::size_t(i)];
          CHECK(std::find(n.begin(), n.end(), i) == n.end());
          if (m >= 40 && i == 33) CHECK(n.empty());
          else CHECK(Index(n.size()) >= std::min(k, m - 1 - (m >= 40 ? 1 : 0)));
        }
      }
      if (m >= 40) {
        // The lattice's centre (marker 13) has 6 neighbours at 2 mm: asked for 3, it gets all 6.
        const auto ref = optimark::detail::rest_neighbours_brute_force(c, 3);
        CHECK(ref[13] == std::vector<Index>{4, 10, 12, 14, 16, 22});
      }
    }
  }

  TEST_CASE("neighbour-rule scores are the all-pairs scores or higher - equal with every marker a candidate") {
    optimark::Capture c = optimark::synthesize_dense(150, 40, 5);
    optimark::add_rigid_head_motion(c);
    const auto all = optimark::detail::non_rigidity_all_pairs(c, 7);
    CHECK(optimark::detail::non_rigidity(c, 7, 0) == all);
    CHECK(optimark::detail::non_rigidity(c, 7, 149) == all);
    const auto near = optimark::detail::non_rigidity(c, 7, 16);
    for (std::size_t i = 0; i < all.size(); ++i) CHECK(near[i] >= all[i]);
    CHECK_THROWS_WITH_AS(optimark::most_rigid_markers(c, 4, -1), doctest::Contains("[optimark.stabilize.neighbours]"),
                         optimark::invalid_input);
  }

  TEST_CASE("the neighbour rule chooses the all-pairs set on the built-in capture and the AnimFace takes") {
    // The test the rule must pass: same stable set, or (documented here when it differs) a
    // rigid fit at least as good. Measured with the default 64 neighbours: the same set
    // everywhere. The takes have 41 markers, so 64 neighbours are all of them there; the
    // built-in capture (141 markers) is where the neighbour rule is exercised (with 32 it
    // chose another set, RMS 1.27 mm against 0.95: hence the default; docs/limits.md).
    std::vector<std::pair<std::string, optimark::Capture>> captures;
    captures.emplace_back("built-in", optimark::synthesize_face().capture);
    for (const char* take : {"CheeksMoCap.ma", "EyebrowsMoCap.ma", "JawMoCap.ma", "NoseMoCap.ma"}) {
      const auto path = optimark_test::shared_data(std::string("animface-mocap/") + take);
      if (path.empty()) break;
      captures.emplace_back(take, optimark::io::read_maya_ascii(path.string()).capture);
    }
    for (const auto& take : captures) {
      const std::string& name = take.first;  // not a structured binding: clang 14 cannot capture one
      const optimark::Capture& c = take.second;
      CAPTURE(name);
      optimark::StabilizeOptions all, near;
      all.neighbours = 0;
      const auto a = optimark::stabilize(c, all), b = optimark::stabilize(c, near);
      std::printf("%-17s %lld markers: all-pairs RMS %.4f mm, neighbours RMS %.4f mm, same set: %s\n", name.c_str(),
                  static_cast<long long>(c.markers()), a.report.rms_residual_mm, b.report.rms_residual_mm,
                  a.report.markers == b.report.markers ? "yes" : "no");
      CHECK(b.report.rms_residual_mm <= a.report.rms_residual_mm + 1e-12);
      CHECK(a.report.markers == b.report.markers);
    }
  }
}
