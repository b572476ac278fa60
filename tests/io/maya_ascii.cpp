// Tests of optimark/io/maya_ascii.hpp: the four AnimFace takes and hand-written scenes.
#include <doctest/doctest.h>

#include <optimark/io/maya_ascii.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "test_support.hpp"

using optimark::Capture;
using optimark::Index;
using optimark::parse_error;
using namespace optimark::io;

TEST_SUITE("io") {

TEST_CASE("maya: the four AnimFace takes: 41 markers - frame count - 60 Hz - no gaps") {
  struct Take {
    const char* file;
    Index frames;
    double last_time;
  };
  for (const Take& k : {Take{"CheeksMoCap.ma", 1499, 599.2}, Take{"EyebrowsMoCap.ma", 902, 360.4},
                        Take{"JawMoCap.ma", 1590, 635.6}, Take{"NoseMoCap.ma", 962, 384.4}}) {
    const auto p = optimark_test::shared_data(std::string("animface-mocap/") + k.file);
    if (p.empty()) return;
    CAPTURE(k.file);
    const MayaAsciiTake take = read_maya_ascii_take(p.string());
    const Capture& c = take.capture;
    CHECK(c.markers() == 41);
    CHECK(c.frames() == k.frames);
    CHECK(c.frame_rate == 60.0);
    CHECK(take.time_unit == "film");
    CHECK(take.linear_unit == "centimeter");
    CHECK(take.key_times.front() == 0.0);
    CHECK(take.key_times.back() == doctest::Approx(k.last_time).epsilon(1e-12));
    CHECK(c.marker_names.front() == "ForeHead_M");
    CHECK(c.marker_names[28] == "Mouth_Up");
    CHECK(c.marker_names.back() == "Chin_L2");
    // Connected through connectAttr, although its curves are named Rcheek_up_*.
    CHECK(c.find("Rcheek_Up") == 25);
    CHECK(c.positions.array().isNaN().count() == 0);
    CHECK_NOTHROW(optimark::validate_capture(c));
  }
}

TEST_CASE("maya: hand-checked values - parent translation included") {
  {
    const auto p = optimark_test::shared_data("animface-mocap/NoseMoCap.ma");
    if (p.empty()) return;
    const Capture c = read_maya_ascii(p.string()).capture;
    // NoseMoCap.ma, group: setAttr ".t" -type "double3" 8.5562930812157436 -60.848666731213328 0
    // ForeHead_M_translateX .ktv[0:249] starts "0 14.352007": frame 0 (time 0).
    //   x = (14.352007 + 8.5562930812157436) cm * 10 = 229.08300081215744 mm
    // ForeHead_M_translateY starts "0 84.221375000000009":
    //   y = (84.221375000000009 - 60.848666731213328) cm * 10 = 233.72708268786681 mm
    CHECK(c.positions(0, 0) == doctest::Approx(229.08300081215744).epsilon(1e-14));
    CHECK(c.positions(0, 1) == doctest::Approx(233.72708268786681).epsilon(1e-14));
    // second key "0.4 14.367569000000001" -> frame 1 (0.4 film units = 1/60 s)
    CHECK(c.positions(1, 0) == doctest::Approx((14.367569000000001 + 8.5562930812157436) * 10).epsilon(1e-14));
  }
  {
    const auto p = optimark_test::shared_data("animface-mocap/JawMoCap.ma");
    if (p.empty()) return;
    const Capture c = read_maya_ascii(p.string()).capture;
    // JawMoCap.ma, curve Rcheek_up_translateZ (connected to Rcheek_Up.tz):
    // .ktv[250:499] starts "100 2.3583030000000003": time 100 film = frame 100 / 0.4 = 250;
    // no group offset in this file: z = 2.3583030000000003 cm = 23.583030000000003 mm.
    const Index m = c.find("Rcheek_Up");
    REQUIRE(m >= 0);
    CHECK(c.positions(250, 3 * m + 2) == doctest::Approx(23.583030000000003).epsilon(1e-14));
  }
  {
    const auto p = optimark_test::shared_data("animface-mocap/EyebrowsMoCap.ma");
    if (p.empty()) return;
    const Capture c = read_maya_ascii(p.string()).capture;
    // EyebrowsMoCap.ma, Chin_translateX ends "... 360 14.477425 360.4 14.486746;":
    // the last frame (901 = 360.4 / 0.4) has x = 144.86746 mm, the one before 144.77425.
    const Index m = c.find("Chin");
    REQUIRE(m >= 0);
    CHECK(c.positions(901, 3 * m) == doctest::Approx(144.86746).epsilon(1e-14));
    CHECK(c.positions(900, 3 * m) == doctest::Approx(144.77425).epsilon(1e-14));
  }
}

namespace {
const char* const kScene = R"(//Maya ASCII 2017 scene
currentUnit -l millimeter -a degree -t ntsc;
createNode transform -n "Root";
	setAttr ".t" -type "double3" 1 2 3 ;
createNode transform -n "Face" -p "Root";
	setAttr ".tx" 10;
createNode transform -n "A" -p "|Root|Face";
	setAttr ".tz" 5;
createNode transform -n "B" -p "Face";
createNode animCurveTL -n "curve_ax";
	setAttr ".tan" 18;
	setAttr -s 3 ".ktv";
	setAttr ".ktv[0:2]"  0 1
		 2 3 4
	5;
createNode animCurveTL -n "curve_ay";
	setAttr -s 2 ".ktv";
	setAttr ".ktv[0]" 0 -1.5e+001;
	setAttr ".ktv[1]" 4 -2e-001;
createNode animCurveTL -n "curve_bx";
	setAttr -s 2 ".ktv";
	setAttr ".ktv[0:1]" 2 7 4 8;
select -ne :time1;
	setAttr ".o" 1;
connectAttr "curve_ax.o" "A.tx";
connectAttr "curve_ay.output" "|Root|Face|A.translateY";
connectAttr "curve_bx.o" "B.tx";
// End of scene.ma
)";
}

TEST_CASE("maya: hand-written scene: units - grid - missing keys - static axes") {
  const MayaAsciiTake take = parse_maya_ascii_take(kScene, "scene.ma");
  const Capture& c = take.capture;
  REQUIRE(c.markers() == 2);
  CHECK(c.marker_names == std::vector<std::string>{"A", "B"});
  // Key times 0, 2, 4 (ntsc = 30 per second): step 2 -> 15 Hz, 3 frames.
  REQUIRE(c.frames() == 3);
  CHECK(c.frame_rate == 15.0);
  CHECK(take.key_times == std::vector<double>{0, 2, 4});
  // A: parents Face (tx 10) and Root (1 2 3): offset (11, 2, 3); its own static tz = 5.
  CHECK(c.positions(0, 0) == 12);   // 1 + 11
  CHECK(c.positions(0, 1) == -13);  // -15 + 2
  CHECK(c.positions(0, 2) == 8);    // 5 + 3
  CHECK_FALSE(c.present(1, 0));     // curve_ay has no key at time 2
  CHECK(c.positions(2, 0) == 16);
  CHECK(c.positions(2, 1) == doctest::Approx(1.8));
  // B: keys at 2 and 4 only: missing at frame 0.
  CHECK_FALSE(c.present(0, 1));
  CHECK(c.point(1, 1) == Eigen::Vector3d(18, 2, 3));
  CHECK(c.point(2, 1) == Eigen::Vector3d(19, 2, 3));
}

TEST_CASE("maya: units and refusals") {
  std::string s = kScene;
  s.replace(s.find("millimeter"), 10, "m");
  s.replace(s.find("ntsc"), 4, "120fps");
  const Capture c = parse_maya_ascii(s, "m.ma").capture;
  CHECK(c.positions(0, 0) == 12000);
  CHECK(c.frame_rate == 60.0);
  auto fails_with = [](const std::string& text, const std::string& id, const std::string& loc) {
    try {
      parse_maya_ascii_take(text, "bad.ma");
    } catch (const parse_error& e) {
      CHECK(e.id() == id);
      CHECK(e.file() == "bad.ma");
      if (loc != "*") CHECK(e.location() == loc);
      return;
    }
    FAIL("no parse_error for " << id);
  };
  std::string t = kScene;
  t.replace(t.find("ntsc"), 4, "fortnight");
  fails_with(t, "maya.unit", "line 2");
  t = kScene;
  t.replace(t.find("2 3 4"), 5, "2 3");  // one number short
  fails_with(t, "maya.truncated", "line 13");
  t = kScene;
  t.replace(t.find("4 8;"), 4, "4 x8;");
  fails_with(t, "maya.bad_number", "line 22");
  t = kScene;
  t.replace(t.find("2 7 4 8"), 7, "2.7 7 4 8");  // smallest spacing 0.7: grid 0, 2/3, ...
  fails_with(t, "maya.bad_times", "line 20");
  {
    const std::string all = kScene;
    fails_with(all.substr(0, all.find("2 3 4")) + "\n// End of x.ma\n", "maya.truncated", "line 13");  // in a chunk
    fails_with(all.substr(0, all.find("curve_bx") + 3) + "\n// End of x.ma\n", "maya.truncated", "line 20");  // in a string
    // between statements: only the missing closing comment tells
    fails_with(all.substr(0, all.find("connectAttr")), "maya.truncated", "line 24");
  }
  t = kScene;
  t.replace(t.find(R"(setAttr ".tx" 10;)"), 17, R"(setAttr ".r" -type "double3" 0 90 0;)");
  fails_with(t, "maya.unsupported", "line 5");
  t = kScene;
  t.replace(t.find("-s 3"), 4, "-s 4");  // declares 4 keys, holds 3
  fails_with(t, "maya.truncated", "line 10");
  fails_with("createNode transform -n \"A\";\n// End of a.ma\n", "maya.no_markers", "");
  t = kScene;
  t.insert(t.find("// End of"), "connectAttr \"curve_bx.o\" \"B.tx\";\n");
  fails_with(t, "maya.duplicate", "line 28");
  fails_with("createNode transform -n \"A\";\n", "maya.truncated", "line 1");
  // A transform without a name (found by the fuzzer: with `connectAttr "c.o" ".ty"` it
  // became a marker with an empty name), and a curve without one.
  for (const std::string node : {"createNode transform -p \"Face\";\n", "createNode animCurveTL -n \"\";\n"}) {
    t = kScene;
    const std::size_t at = t.find("select -ne");
    t.insert(at, node);
    const auto line = 1 + std::count(t.begin(), t.begin() + std::ptrdiff_t(at), '\n');
    fails_with(t, "maya.unnamed_node", "line " + std::to_string(line));
  }
}

TEST_CASE("maya: a real take cut anywhere is refused") {
  const auto p = optimark_test::shared_data("animface-mocap/EyebrowsMoCap.ma");
  if (p.empty()) return;
  const std::string text = optimark_test::read_text(p);
  for (int k = 0; k < 40; ++k) {
    const std::size_t cut = text.size() * std::size_t(k) / 40 + std::size_t(k) * 7;
    CAPTURE(cut);
    CHECK_THROWS_AS(parse_maya_ascii_take(text.substr(0, cut), "cut.ma"), parse_error);
  }
  CHECK_THROWS_AS(parse_maya_ascii_take(text.substr(0, text.size() - 30), "cut.ma"), parse_error);
}

}  // TEST_SUITE
