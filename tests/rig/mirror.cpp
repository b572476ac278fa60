// Tests of rig/mirror.hpp and regions_by_prefix: planes from midline markers and from name pairs,
// reflections, the twin naming rule.
#include <optimark/rig/mirror.hpp>
#include <optimark/regions.hpp>

#include <doctest/doctest.h>

#include "fixtures.hpp"

using optimark::Index;

namespace {
/// A symmetric face about the plane x = 10: pairs at (10 +- d, y, z), midline markers at x = 10.
optimark::Capture symmetric_face() {
  return fixtures::capture_from(
      {"Leye_Up", "Reye_Up", "Mouth_UpL1", "Mouth_UpR1", "NoseTop", "Chin", "ForeHead_M", "cheek_R", "lonely"},
      {{{{14, 14}, {5, 5}, {1, 1}}}, {{{6, 6}, {5, 5}, {1, 1}}}, {{{13, 13}, {-3, -3}, {2, 2}}},
       {{{7, 7}, {-3, -3}, {2, 2}}}, {{{10, 10}, {2, 2}, {4, 4}}}, {{{10, 10}, {-9, -9}, {1, 1}}},
       {{{10, 10}, {9, 9}, {0, 0}}}, {{{2, 2}, {0, 0}, {0, 0}}}, {{{5, 5}, {7, 7}, {0, 0}}}});
}
}  // namespace

TEST_SUITE("mirror") {
  TEST_CASE("name pairs by side tokens") {
    const auto c = symmetric_face();
    const auto pairs = optimark::find_side_pairs(c);
    REQUIRE(pairs.size() == 2);
    CHECK(c.marker_names[std::size_t(pairs[0].left)] == "Leye_Up");
    CHECK(c.marker_names[std::size_t(pairs[0].right)] == "Reye_Up");
    CHECK(c.marker_names[std::size_t(pairs[1].left)] == "Mouth_UpL1");
  }

  TEST_CASE("the plane from pairs and from the midline is x = 10") {
    const auto c = symmetric_face();
    const auto from_pairs = optimark::plane_from_pairs(c, optimark::find_side_pairs(c), 0);
    CHECK(from_pairs.normal.x() == doctest::Approx(1.0));
    CHECK(from_pairs.offset == doctest::Approx(10.0));
    CHECK(from_pairs.rms_mm == doctest::Approx(0.0));
    const auto from_mid = optimark::plane_from_midline(c, {"NoseTop", "Chin", "ForeHead_M"}, 0);
    CHECK(std::abs(from_mid.normal.x()) == doctest::Approx(1.0));
    CHECK(from_mid.offset == doctest::Approx(10.0));
    CHECK(from_mid.reflect(Eigen::Vector3d(2, 3, 4)).isApprox(Eigen::Vector3d(18, 3, 4)));
    CHECK_THROWS_AS(optimark::plane_from_midline(c, {"NoseTop", "Chin"}, 0), optimark::invalid_input);
    CHECK_THROWS_AS(optimark::plane_from_midline(c, {"NoseTop", "Chin", "nope"}, 0), optimark::invalid_input);
  }

  TEST_CASE("twins: real counterpart name - separated token - or _mirror - midline kept once") {
    const auto c = symmetric_face();
    optimark::LayoutResult layout;
    for (const char* n : {"Reye_Up", "NoseTop", "cheek_R", "lonely"}) {
      const Index i = c.find(n);
      layout.layout.push_back(optimark::LayoutMarker{n, "r", i, 0, c.point(0, i)});
    }
    const auto plane = optimark::plane_from_pairs(c, optimark::find_side_pairs(c), 0);
    const auto twins = optimark::mirror_layout(layout, c, plane);
    REQUIRE(twins.size() == 3);  // NoseTop is on the plane
    CHECK(twins[0].name == "Leye_Up");
    CHECK(twins[0].mirror_of == "Reye_Up");
    CHECK(twins[0].position.isApprox(c.point(0, c.find("Leye_Up"))));
    CHECK(twins[1].name == "cheek_L");
    CHECK(twins[1].position.isApprox(Eigen::Vector3d(18, 0, 0)));
    CHECK(twins[2].name == "lonely_mirror");
  }

  TEST_CASE("regions by name prefix") {
    const auto c = symmetric_face();
    const auto map = optimark::regions_by_prefix(c);
    REQUIRE(map.regions.size() == 7);
    CHECK(map.regions[0].name == "eye");
    CHECK(map.regions[0].markers == std::vector<std::string>{"Leye_Up", "Reye_Up"});
    CHECK(map.regions[1].name == "mouth");
    CHECK(map.regions[2].name == "nosetop");
    CHECK(map.regions[5].name == "cheek");
  }
}
