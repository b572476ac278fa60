// Regression tests for the bugs the fuzz targets (fuzz/) and the hardening review found, one
// per bug, on the small hand-made inputs committed in tests/hardening/inputs/ (none of them is
// derived from a shared file). Each says what used to happen.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <optimark/io/c3d.hpp>
#include <optimark/io/csv.hpp>
#include <optimark/io/json.hpp>
#include <optimark/io/maya_ascii.hpp>
#include <optimark/io/trc.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include "test_support.hpp"

using namespace optimark;

namespace {

std::string input(const char* name) {
  return (std::filesystem::path(__FILE__).parent_path() / "inputs" / name).string();
}

/// The id of the invalid_input `f` throws ("" when it returns, "<other>" for another type).
template <typename F>
std::string thrown_id(F&& f) {
  try {
    f();
  } catch (const invalid_input& e) {
    return e.id();
  } catch (...) {
    return "<other>";
  }
  return "";
}

}  // namespace

TEST_SUITE("hardening") {
  TEST_CASE("regression: a huge C3D residual no longer turns a present sample into a gap when written") {
    // fuzz_c3d "float round trip: marker 6 frame 7 was present and became missing": a file with
    // POINT:SCALE -1.9e36 gives residuals of ~1e37 mm; format_c3d rounded r / |scale|
    // with llround before clamping to 255, llround(2e37) is LLONG_MIN, and the 4th word went
    // negative: the sample was written as invalid. Now the byte saturates at 255.
    const io::C3DFile f = io::read_c3d_file(input("c3d_huge_residual.c3d"));
    REQUIRE(f.scale == doctest::Approx(-1e36).epsilon(1e-6));
    const Capture c = f.to_capture();
    CHECK(c.residuals(0, 0) == doctest::Approx(12e36).epsilon(1e-6));
    const Capture back = io::parse_c3d(io::format_c3d(c), "back.c3d").capture;  // scale -1
    for (Index t = 0; t < c.frames(); ++t)
      for (Index m = 0; m < c.markers(); ++m) CHECK(back.present(t, m));
    CHECK(back.residuals(0, 0) == 255);  // saturated residual byte x |scale| 1 mm
  }

  TEST_CASE("regression: an infinite C3D coordinate is a parse_error at its byte") {
    // fuzz_c3d "parse_c3d returned a capture that validate_capture refuses: capture.infinite":
    // the reader returned +inf coordinates, which every later stage refuses.
    const std::string path = input("c3d_infinite_coordinate.c3d");
    try {
      (void)io::read_c3d(path);
      FAIL("accepted");
    } catch (const parse_error& e) {
      CHECK(e.id() == "c3d.infinite");
      CHECK(e.file() == path);
      CHECK(e.location() == "byte 1044");  // data start 1024 + point 2 (16) + y (4), in the first frame
    }
  }

  TEST_CASE("regression: a C3D whose header first frame is 0 reads and writes back as read") {
    // fuzz_c3d: C3DWriteOptions::like(file) copies first_frame 0, which the writer used to
    // refuse (1..65535). Real files start at 0 too; the writer now takes 0..65535.
    const io::C3DFile f = io::read_c3d_file(input("c3d_first_frame_0.c3d"));
    CHECK(f.first_frame == 0);
    CHECK(f.frames() == 3);
    const io::C3DFile g = io::parse_c3d_file(io::format_c3d(f.to_capture(), io::C3DWriteOptions::like(f)), "b.c3d");
    CHECK(g.first_frame == 0);
    CHECK(g.last_frame == 2);
    REQUIRE(g.frames() == 3);
    const Capture a = f.to_capture(), b = g.to_capture();
    CHECK(a.marker_names == b.marker_names);
    REQUIRE(a.positions.rows() == b.positions.rows());
    REQUIRE(a.positions.cols() == b.positions.cols());
    for (Index i = 0; i < a.positions.size(); ++i) {  // same storage: exact, gaps included
      const double x = a.positions.data()[i], y = b.positions.data()[i];
      CHECK((x == y || (std::isnan(x) && std::isnan(y))));
    }
    CHECK(io::parse_c3d_file(io::format_c3d(f.to_capture()), "b.c3d").first_frame == 1);
    // No frames from frame 0 has no header encoding (last = -1): a typed refusal.
    Capture empty = f.to_capture();
    empty.positions.resize(0, empty.positions.cols());
    empty.residuals.resize(0, 0);
    io::C3DWriteOptions zero;
    zero.first_frame = 0;
    CHECK(thrown_id([&] { (void)io::format_c3d(empty, zero); }) == "c3d.write.first_frame");
    zero.first_frame = -1;
    CHECK(thrown_id([&] { (void)io::format_c3d(f.to_capture(), zero); }) == "c3d.write.first_frame");
  }

  TEST_CASE("regression: TRC marker names must be unique") {
    // fuzz_trc "validate_capture refuses: capture.duplicate_name": the reader returned two
    // markers called the same.
    CHECK(thrown_id([] { (void)io::read_trc(input("trc_duplicate_names.trc")); }) == "trc.duplicate_name");
  }

  TEST_CASE("regression: a TRC value that overflows when converted to mm is refused") {
    // 1e306 m = 1e309 mm: the reader checked for infinity before the unit conversion.
    CHECK(thrown_id([] { (void)io::read_trc(input("trc_overflow_in_metres.trc")); }) == "trc.row");
  }

  TEST_CASE("regression: a JSON number beyond double is a parse_error - not an escaping nlohmann exception") {
    // fuzz_regions_json "terminate called after throwing nlohmann::out_of_range.406": the
    // CLI printed "internal error" and exited 1 instead of 2.
    const std::string path = input("regions_number_1e400.json");
    try {
      (void)io::read_regions_json(path);
      FAIL("accepted");
    } catch (const parse_error& e) {
      CHECK(e.id() == "json.number");
      CHECK(e.file() == path);
      CHECK(std::string(e.what()).find("1e400") != std::string::npos);
    }
    // The same goes for the layout report and every other reader of parse_json_strict.
    CHECK(thrown_id([] { (void)io::parse_layout_json(R"({"x": -1e999})", "l.json"); }) == "json.number");
  }

  TEST_CASE("regression: a CSV time step that gives an infinite frame rate is refused") {
    // 1 / 1e-320 s is +inf Hz, which validate_capture refuses: the reader returned it.
    CHECK(thrown_id([] { (void)io::read_csv(input("csv_subnormal_time_step.csv")); }) == "csv.frame_rate");
  }

  TEST_CASE("regression: Maya ASCII infinite frame rates and overflowing values are refused") {
    // "1e308fps" with keys 0.5 apart is 2e308 Hz; 1e308 m is 1e311 mm. Both were returned.
    CHECK(thrown_id([] { (void)io::read_maya_ascii(input("maya_infinite_frame_rate.ma")); }) == "maya.bad_times");
    CHECK(thrown_id([] { (void)io::read_maya_ascii(input("maya_overflow_in_metres.ma")); }) == "maya.bad_number");
  }

  TEST_CASE("regression: Maya ASCII key times further apart than a double holds are refused") {
    // fuzz_maya_ascii (CI, UBSan "-nan is outside the range of representable values of type
    // 'long'"): keys at -1e308 and 1e308 span inf, the frame count was NaN, passed the grid-size
    // check and was cast to an integer.
    CHECK(thrown_id([] { (void)io::read_maya_ascii(input("maya_key_span_overflow.ma")); }) == "maya.bad_times");
  }
}
