// Tests of optimark/io/trc.hpp: hand-written variants of real exporters' headers, refusals,
// and write -> read round trips.
#include <doctest/doctest.h>

#include <optimark/io/trc.hpp>

#include <cmath>
#include <random>
#include <string>

#include "test_support.hpp"

using optimark::Capture;
using optimark::Index;
using optimark::parse_error;
using namespace optimark::io;

namespace {

// OpenSim style: tabs, names followed by two empty cells, X1 Y1 Z1 line, blank line.
const char* const kOpenSim =
    "PathFileType\t4\t(X/Y/Z)\twalk.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "100.00\t100.00\t3\t2\tmm\t100.00\t1\t3\n"
    "Frame#\tTime\tRASI\t\t\tLASI\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0.000\t1.5\t2\t3\t4\t5\t6\n"
    "2\t0.010\t1.6\t2.1\t3.1\t\t\t\n"
    "3\t0.020\t1.7\t2.2\t3.2\n";

void check_opensim(const Capture& c, double unit) {
  REQUIRE(c.markers() == 2);
  CHECK(c.marker_names == std::vector<std::string>{"RASI", "LASI"});
  REQUIRE(c.frames() == 3);
  CHECK(c.frame_rate == 100);
  CHECK(c.positions(0, 0) == doctest::Approx(1.5 * unit));
  CHECK(c.point(0, 1) == Eigen::Vector3d(4, 5, 6) * unit);
  CHECK(c.positions(2, 2) == doctest::Approx(3.2 * unit));
  CHECK_FALSE(c.present(1, 1));  // empty cells
  CHECK_FALSE(c.present(2, 1));  // missing trailing cells
  CHECK(c.present(1, 0));
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
  return s;
}

}  // namespace

TEST_SUITE("io") {

TEST_CASE("trc: header variations of real exporters") {
  check_opensim(parse_trc(kOpenSim, "a.trc").capture, 1);
  // CRLF line ends.
  check_opensim(parse_trc(replace_all(kOpenSim, "\n", "\r\n"), "crlf.trc").capture, 1);
  // Metres and centimetres, upper-case units.
  check_opensim(parse_trc(replace_all(kOpenSim, "\tmm\t", "\tm\t"), "m.trc").capture, 1000);
  check_opensim(parse_trc(replace_all(kOpenSim, "\tmm\t", "\tCM\t"), "cm.trc").capture, 10);
  // No X1 Y1 Z1 line, no blank line, extra blank lines elsewhere.
  std::string s = kOpenSim;
  s = replace_all(s, "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n", "");
  s = replace_all(s, "walk.trc\n", "walk.trc\n\n");
  check_opensim(parse_trc(s, "nox.trc").capture, 1);
  // Header keys in another order, without NumFrames/NumMarkers, only CameraRate.
  const std::string reordered =
      "PathFileType 4 (X/Y/Z) x.trc\n"
      "Units CameraRate\n"
      "mm 100\n"
      "Frame#\tTime\tRASI\t\t\tLASI\n"
      "1\t0\t1.5\t2\t3\t4\t5\t6\n"
      "2\t0.01\t1.6\t2.1\t3.1\t\t\t\n"
      "3\t0.02\t1.7\t2.2\t3.2\n";
  check_opensim(parse_trc(reordered, "r.trc").capture, 1);
}

TEST_CASE("trc: space-separated file (no tabs) - NaN cells") {
  const std::string s =
      "PathFileType  4  (X/Y/Z)  spaces.trc\n"
      "DataRate CameraRate NumFrames NumMarkers Units\n"
      "60 60 2 3 mm\n"
      "Frame# Time Nose Chin Brow_L\n"
      "X1 Y1 Z1 X2 Y2 Z2 X3 Y3 Z3\n"
      "1 0 1 2 3 4 5 6 7 8 9\n"
      "2 0.0166667 1 2 3 NaN NaN NaN 7 8\n";
  const Capture c = parse_trc(s, "spaces.trc").capture;
  CHECK(c.marker_names == std::vector<std::string>{"Nose", "Chin", "Brow_L"});
  CHECK(c.frame_rate == 60);
  CHECK(c.point(0, 2) == Eigen::Vector3d(7, 8, 9));
  CHECK_FALSE(c.present(1, 1));
  CHECK_FALSE(c.present(1, 2));  // one coordinate short: the whole sample is missing
  CHECK(std::isnan(c.positions(1, 6)));
  CHECK(c.present(1, 0));
}

TEST_CASE("trc: refusals name the line and what was expected") {
  auto fails_with = [](const std::string& text, const std::string& id, const std::string& loc) {
    try {
      (void)parse_trc(text, "bad.trc");
    } catch (const parse_error& e) {
      CHECK(e.id() == id);
      CHECK(e.file() == "bad.trc");
      CHECK(e.location() == loc);
      return;
    }
    FAIL("no parse_error for " << id);
  };
  fails_with("", "trc.truncated", "line 1");
  fails_with("hello\n", "trc.header", "line 1");
  fails_with(replace_all(kOpenSim, "\tmm\t", "\tfeet\t"), "trc.units", "line 3");
  fails_with(replace_all(kOpenSim, "100.00\t100.00", "x\t100.00"), "trc.header", "line 3");
  fails_with(replace_all(kOpenSim, "3\t0.020\t1.7", "3\t0.020\tone"), "trc.row", "line 9");
  fails_with(replace_all(kOpenSim, "\t6\n", "\t6\t7\n"), "trc.row", "line 7");
  fails_with(replace_all(kOpenSim, "\t3\t2\tmm", "\t4\t2\tmm"), "trc.frames", "line 9");
  fails_with(replace_all(kOpenSim, "\t3\t2\tmm", "\t3\t3\tmm"), "trc.header", "line 4");
  fails_with(std::string(kOpenSim).substr(0, 60), "trc.truncated", "line 3");
}

TEST_CASE("trc: write -> read round trip is exact in mm") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1500, 1500);
  Capture c;
  c.source = "gen";
  c.frame_rate = 119.88;
  for (int m = 0; m < 13; ++m) c.marker_names.push_back("M " + std::to_string(m));  // spaces allowed
  c.positions.resize(20, 39);
  for (Index t = 0; t < 20; ++t)
    for (Index m = 0; m < 13; ++m) {
      const bool missing = rng() % 5 == 0;
      for (int a = 0; a < 3; ++a)
        c.positions(t, 3 * m + a) = missing ? std::numeric_limits<double>::quiet_NaN() : u(rng);
    }
  const auto path = optimark_test::temp_path("rt.trc");
  write_trc(path.string(), c);
  const Capture d = read_trc(path.string()).capture;
  CHECK(d.marker_names == c.marker_names);
  CHECK(d.frame_rate == c.frame_rate);
  REQUIRE(d.frames() == c.frames());
  for (Index i = 0; i < c.positions.size(); ++i) {
    const double x = c.positions.data()[i], y = d.positions.data()[i];
    CHECK((x == y || (std::isnan(x) && std::isnan(y))));
  }
  // Metres: within double rounding of the unit conversion.
  TrcWriteOptions o;
  o.units = "m";
  const Capture e = parse_trc(format_trc(c, "m.trc", o), "m.trc").capture;
  for (Index i = 0; i < c.positions.size(); ++i) {
    const double x = c.positions.data()[i], y = e.positions.data()[i];
    CHECK((std::isnan(x) ? std::isnan(y) : std::abs(x - y) <= 1e-12 * std::abs(x)));
  }
  c.marker_names[0] = "tab\tname";
  CHECK_THROWS_AS(format_trc(c), optimark::invalid_input);
}

}  // TEST_SUITE
