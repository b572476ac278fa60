// Tests of io/capture_file.hpp: read_takes puts takes back to back, frame by frame, and refuses
// takes that do not match.
#include <optimark/io/capture_file.hpp>

#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "test_support.hpp"

TEST_SUITE("capture_file") {
  TEST_CASE("read_takes: takes back to back - names and rate must agree") {
    auto a = fixtures::random_capture(4, 30, 5), b = fixtures::random_capture(4, 20, 6);
    a.frame_rate = b.frame_rate = 100;
    b.marker_names = a.marker_names;
    const auto pa = optimark_test::temp_path("take_a.csv").string(), pb = optimark_test::temp_path("take_b.c3d").string();
    optimark::io::write_capture(pa, a);
    optimark::io::write_capture(pb, b);
    const optimark::io::CaptureReadResult r = optimark::io::read_takes({pa, pb});
    CHECK(r.capture.marker_names == a.marker_names);
    CHECK(r.capture.source == "take_a.csv+take_b.c3d");
    REQUIRE(r.capture.frames() == 50);
    // Frame by frame: the first take's frames, then the second's (C3D stores floats).
    const auto ra = optimark::io::read_capture(pa).capture, rb = optimark::io::read_capture(pb).capture;
    for (optimark::Index t = 0; t < 50; ++t)
      CHECK(r.capture.positions.row(t) == (t < 30 ? ra.positions.row(t) : rb.positions.row(t - 30)));
    CHECK(r.capture.residuals.size() == 0);

    auto other = b;
    other.marker_names[1] = "somebody_else";
    const auto po = optimark_test::temp_path("take_other.csv").string();
    optimark::io::write_capture(po, other);
    CHECK_THROWS_WITH_AS(optimark::io::read_takes({pa, po}), doctest::Contains("[optimark.io.takes]"),
                         optimark::invalid_input);
    auto slow = b;
    slow.frame_rate = 50;
    const auto ps = optimark_test::temp_path("take_slow.csv").string();
    optimark::io::write_capture(ps, slow);
    CHECK_THROWS_WITH_AS(optimark::io::read_takes({pa, ps}), doctest::Contains("50"), optimark::invalid_input);
    CHECK_THROWS_WITH_AS(optimark::io::read_takes({}), doctest::Contains("[optimark.io.takes]"), optimark::invalid_input);
  }
}
