// Tests of io/capture_file.hpp and the I/O verbs of io.hpp: every capture reader returns
// CaptureReadResult; read_X(path) is parse_X(bytes, path); write_X(path) writes format_X's
// bytes; the by-extension forms choose the same reader and writer; warnings reach the caller
// through every form; read_takes puts takes back to back, frame by frame, and refuses takes
// that do not match.
#include <optimark/io.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "fixtures.hpp"
#include "test_support.hpp"

using namespace optimark;

namespace {

// One result type for every capture reader, file or memory.
template <typename T>
constexpr bool is_result = std::is_same<T, io::CaptureReadResult>::value;
static_assert(is_result<decltype(io::read_c3d(""))> && is_result<decltype(io::parse_c3d("", ""))>, "c3d");
static_assert(is_result<decltype(io::read_trc(""))> && is_result<decltype(io::parse_trc("", ""))>, "trc");
static_assert(is_result<decltype(io::read_csv(""))> && is_result<decltype(io::parse_csv("", ""))>, "csv");
static_assert(is_result<decltype(io::read_maya_ascii(""))> && is_result<decltype(io::parse_maya_ascii("", ""))>,
              "maya ascii");
static_assert(is_result<decltype(io::read_capture(""))> && is_result<decltype(io::parse_capture("", ""))>,
              "by extension");
// The formats' own records keep their own readers.
static_assert(std::is_same<decltype(io::read_c3d_file("")), io::C3DFile>::value, "c3d file");
static_assert(std::is_same<decltype(io::parse_maya_ascii_take("", "")), io::MayaAsciiTake>::value, "maya take");

/// 3 markers over 5 frames, marker 1 missing at frame 2; coordinates exact in float (C3D
/// stores float) and short in decimal (CSV and TRC store text).
Capture small_capture() {
  Capture c;
  c.marker_names = {"a", "b", "c"};
  c.positions.resize(5, 9);
  for (Index t = 0; t < 5; ++t)
    for (Index k = 0; k < 9; ++k) c.positions(t, k) = double(t) * 0.5 + double(k) * 10.25 - 20;
  c.positions.block<1, 3>(2, 3).setConstant(std::numeric_limits<double>::quiet_NaN());
  c.frame_rate = 100;
  c.source = "small";
  return c;
}

/// Same names, frame rate and positions (NaN where NaN).
void check_same(const Capture& a, const Capture& b) {
  CHECK(a.marker_names == b.marker_names);
  CHECK(a.frame_rate == b.frame_rate);
  REQUIRE(a.positions.rows() == b.positions.rows());
  REQUIRE(a.positions.cols() == b.positions.cols());
  Index differ = 0;
  for (Index t = 0; t < a.positions.rows(); ++t)
    for (Index k = 0; k < a.positions.cols(); ++k) {
      const double x = a.positions(t, k), y = b.positions(t, k);
      differ += !((std::isnan(x) && std::isnan(y)) || x == y);
    }
  CHECK(differ == 0);
}

}  // namespace

TEST_SUITE("io") {
  TEST_CASE("every capture format: write = format - read = parse - by extension = by format") {
    const Capture c = small_capture();
    for (const char* ext : {"c3d", "trc", "csv"}) {
      CAPTURE(ext);
      const std::string path = optimark_test::temp_path(std::string("verbs.") + ext).string();
      io::write_capture(path, c);
      const std::string bytes = optimark_test::read_text(path);
      CHECK(bytes == io::format_capture(c, path));  // write_X writes format_X's bytes
      const io::CaptureReadResult from_file = io::read_capture(path);
      const io::CaptureReadResult from_bytes = io::parse_capture(bytes, path);
      CHECK(from_file.warnings.empty());
      CHECK(from_bytes.warnings.empty());
      check_same(from_file.capture, c);
      check_same(from_bytes.capture, c);
      const std::string e = ext;
      const io::CaptureReadResult own = e == "c3d" ? io::read_c3d(path) : e == "trc" ? io::read_trc(path) : io::read_csv(path);
      check_same(own.capture, c);
      CHECK(own.capture.source == from_file.capture.source);
    }
    // The format writers behind format_capture.
    CHECK(io::format_capture(c, "x.C3D") == io::format_c3d(c));
    CHECK(io::format_capture(c, "dir/x.trc") == io::format_trc(c, "x.trc"));
    CHECK(io::format_capture(c, "x.csv") == io::format_csv(c));
  }

  TEST_CASE("a C3D file's record: format_c3d(file) = the bytes write_c3d(path - file) writes") {
    io::C3DWriteOptions cm;
    cm.units = "cm";
    cm.first_frame = 7;
    const io::C3DFile f = io::parse_c3d_file(io::format_c3d(small_capture(), cm), "cm.c3d");
    CHECK(f.first_frame == 7);
    CHECK(f.units == "cm");
    const std::string path = optimark_test::temp_path("record.c3d").string();
    io::write_c3d(path, f);
    CHECK(optimark_test::read_text(path) == io::format_c3d(f));
    const io::C3DFile g = io::read_c3d_file(path);
    CHECK(g.first_frame == 7);
    CHECK(g.units == "cm");
    check_same(g.to_capture(), f.to_capture());
  }

  TEST_CASE("warnings reach the caller through every form") {
    // CSV: a column outside any x/y/z triple is ignored, with a warning.
    const std::string csv = "frame,a_x,a_y,a_z,note\n0,1,2,3,x\n1,2,3,4,y\n";
    const io::CaptureReadResult r = io::parse_csv(csv, "n.csv");
    REQUIRE(r.warnings.size() == 1);
    CHECK(r.warnings[0].find("note") != std::string::npos);
    CHECK(io::parse_capture(csv, "n.csv").warnings == r.warnings);
    const std::string path = optimark_test::temp_path("n.csv").string();
    optimark_test::write_text(path, csv);
    CHECK(io::read_capture(path).warnings == r.warnings);
    CHECK(io::read_csv(path).warnings == r.warnings);
    // C3D: a data section cut inside the last frame keeps the complete frames, with a warning.
    const std::string c3d = io::format_c3d(small_capture());
    const io::C3DFile whole = io::parse_c3d_file(c3d, "whole.c3d");
    const std::size_t data = std::size_t(whole.data_start_block - 1) * 512;
    const std::size_t frame_bytes = std::size_t(whole.point_count) * 16;  // 4 floats a point
    const std::string cut = c3d.substr(0, data + 3 * frame_bytes + 5);    // inside frame 4 of 5
    const io::C3DFile file = io::parse_c3d_file(cut, "cut.c3d");
    REQUIRE(file.truncated);
    CHECK(file.frames() == 3);
    REQUIRE(!file.warnings.empty());
    const io::CaptureReadResult rc = io::parse_c3d(cut, "cut.c3d");
    CHECK(rc.warnings == file.warnings);
    CHECK(rc.capture.frames() == file.frames());
    CHECK(io::parse_capture(cut, "cut.c3d").warnings == file.warnings);
    // Refused rather than warned about, when asked.
    CHECK_THROWS_AS((void)io::parse_c3d(cut, "cut.c3d", {io::C3DTruncatedData::refuse}), parse_error);
  }

  TEST_CASE("Maya ASCII: the capture of the take - no warnings") {
    const auto p = optimark_test::shared_data("animface-mocap/JawMoCap.ma");
    if (p.empty()) return;
    const io::MayaAsciiTake take = io::read_maya_ascii_take(p.string());
    const io::CaptureReadResult r = io::read_capture(p.string());
    CHECK(r.warnings.empty());
    check_same(r.capture, take.capture);
    check_same(io::parse_maya_ascii(optimark_test::read_text(p), p.string()).capture, take.capture);
  }

  TEST_CASE("an unknown extension is refused - before the file is opened") {
    const Capture c = small_capture();
    CHECK_THROWS_WITH_AS(io::parse_capture("", "x.ply"), doctest::Contains("[optimark.io.unknown_format]"),
                         invalid_input);
    // The file does not exist: the extension is what is reported, not the missing file.
    CHECK_THROWS_WITH_AS(io::read_capture("/nonexistent/x.ply"), doctest::Contains("[optimark.io.unknown_format]"),
                         invalid_input);
    CHECK_THROWS_AS(io::read_capture("/nonexistent/x.trc"), io_error);
    CHECK_THROWS_WITH_AS(io::format_capture(c, "x.ma"), doctest::Contains("[optimark.io.unknown_format]"),
                         invalid_input);  // there is no Maya writer
    CHECK_THROWS_WITH_AS(io::write_capture(optimark_test::temp_path("x.obj").string(), c),
                         doctest::Contains("[optimark.io.unknown_format]"), invalid_input);
  }
}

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

TEST_SUITE("io") {
  TEST_CASE("read_file: every byte of a file - empty - of no known size - and the refusals") {
    // Binary bytes (NULs, CR LF, 0xFF) back exactly, at sizes around the one-piece read.
    for (const std::size_t size : {std::size_t(0), std::size_t(1), std::size_t(4096), std::size_t(1) << 20}) {
      CAPTURE(size);
      std::string bytes(size, '\0');
      for (std::size_t i = 0; i < size; ++i) bytes[i] = char((i * 131 + 7) % 256);
      const auto path = optimark_test::temp_path("read_file_" + std::to_string(size) + ".bin");
      optimark::io::write_file(path.string(), bytes);
      CHECK(optimark::io::read_file(path.string()) == bytes);
    }
#if defined(__linux__)
    // A regular file whose size is 0 to stat but that has bytes (the kernel's): read as a stream.
    const std::string status = optimark::io::read_file("/proc/self/status");
    CHECK(status.find("Name:") != std::string::npos);
#endif
    CHECK_THROWS_AS(optimark::io::read_file(optimark_test::temp_path("no_such_file.csv").string()), optimark::io_error);
    CHECK_THROWS_AS(optimark::io::read_file(optimark_test::temp_path("").string()), optimark::io_error);  // a directory
  }
}
