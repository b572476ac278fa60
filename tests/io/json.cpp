// Tests of io/json.hpp: the regions file and the layout report's contract shape.
#include <optimark/io/json.hpp>
#include <optimark/layout.hpp>

#include <doctest/doctest.h>

#include "fixtures.hpp"

TEST_SUITE("json") {
  TEST_CASE("regions keep the file's order") {
    const auto map = optimark::io::parse_regions_json(R"({"regions": {"zeta": ["b", "a"], "alpha": ["c"]}})", "r.json");
    REQUIRE(map.regions.size() == 2);
    CHECK(map.regions[0].name == "zeta");
    CHECK(map.regions[0].markers == std::vector<std::string>{"b", "a"});
    CHECK(map.regions[1].name == "alpha");
    const auto back = optimark::io::parse_regions_json(optimark::io::regions_to_json(map).dump(), "r2");
    CHECK(back.regions[1].markers == map.regions[1].markers);
  }

  TEST_CASE("bad regions files are refused with the reason") {
    using optimark::io::parse_regions_json;
    CHECK_THROWS_WITH_AS(parse_regions_json(R"({"regions": {"a": ["x"], "a": ["y"]}})", "r.json"),
                         doctest::Contains("[optimark.json.duplicate_key] r.json: key 'a' appears twice"),
                         optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_regions_json(R"({"regions": {"a": ["x"})", "r.json"),
                         doctest::Contains("[optimark.json.syntax] r.json, byte"), optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_regions_json(R"({"regions": ["a"]})", "r.json"),
                         doctest::Contains("[optimark.regions.shape]"), optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_regions_json(R"({"regions": {"a": [1]}})", "r.json"),
                         doctest::Contains("region 'a': expected marker names (strings), found 1"), optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_regions_json(R"({"regions": {}})", "r.json"), doctest::Contains("names no region"),
                         optimark::parse_error);
  }

  TEST_CASE("the layout report has the contract's shape") {
    const auto capture = fixtures::hand_capture();
    optimark::LayoutParameters p;
    p.stride = 1;
    const auto result = optimark::compute_layout(capture, optimark::RegionMap::single(capture, "face"), p);
    const auto j = optimark::io::layout_to_json(result, capture);
    CHECK(j["parameters"]["stride"] == 1);
    CHECK(j["parameters"]["refinement"] == 1.0);
    CHECK(j["parameters"]["metric"] == "pearson-sum");
    const auto& region = j["regions"][0];
    CHECK(region["name"] == "face");
    CHECK(region["markers"] == nlohmann::ordered_json({"a", "b", "c", "d"}));
    CHECK(region["frames_used"] == 4);
    CHECK(region["mean_correlation"].get<double>() == doctest::Approx(result.regions[0].mean_correlation));
    CHECK(region["threshold"].is_number());
    // The hand-derived clusters (tests/core/layout.cpp): {a, b, c} around b, then {d}.
    CHECK(region["clusters"][0]["representative"] == "b");
    CHECK(region["clusters"][0]["members"] == nlohmann::ordered_json({"a", "b", "c"}));
    CHECK(region["clusters"][1]["members"] == nlohmann::ordered_json({"d"}));
    CHECK(j["layout"][0]["name"] == "b");
    CHECK(j["layout"][0]["region"] == "face");
    CHECK(j["layout"][0]["position"] == nlohmann::ordered_json({0.0, 1.0, 0.0}));
    CHECK(j["excluded"].is_array());
  }
}
