// Tests of io/json.hpp: the regions file and the layout report's contract shape.
#include <optimark/io/json.hpp>
#include <optimark/layout.hpp>
#include <optimark/rig/mirror.hpp>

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
    // The file's text (write_regions_json writes it): two-space indentation, a final newline.
    const std::string text = optimark::io::format_regions_json(map);
    CHECK(text == "{\n  \"regions\": {\n    \"zeta\": [\n      \"b\",\n      \"a\"\n    ],\n"
                  "    \"alpha\": [\n      \"c\"\n    ]\n  }\n}\n");
    const auto again = optimark::io::parse_regions_json(text, "r3");
    CHECK(again.regions[0].markers == map.regions[0].markers);
    CHECK(again.regions[1].name == "alpha");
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

  TEST_CASE("a layout report read back and written again gives the same bytes (twins - target - sections)") {
    const auto capture = fixtures::random_capture(12, 40, 7);
    optimark::LayoutParameters p;
    p.stride = 2;
    p.target_count = 5;
    const auto result = optimark::compute_layout(capture, optimark::RegionMap::single(capture, "face"), p);
    optimark::SymmetryPlane plane;
    plane.normal = Eigen::Vector3d(0.6, 0.8, 0.0);  // unit, but normalising it again may move the last bit
    plane.offset = 1000.25;
    plane.method = "midline";
    plane.markers_used = 3;
    plane.rms_mm = 0.1;
    const auto twins = optimark::mirror_layout(result, capture, plane, 1.0);
    REQUIRE(!twins.empty());
    optimark::io::LayoutReportOptions o;
    o.mirror = optimark::io::LayoutReportOptions::Mirror{plane, twins, 1.0};
    o.sections["stabilization"] = {{"markers", {"m0", "m1"}}, {"rms_residual_mm", 0.125}};
    std::vector<optimark::Index> filled(std::size_t(capture.markers()), 0);
    filled[0] = 3;
    filled[11] = 4;
    o.samples_filled_per_marker = filled;
    const std::string text = optimark::io::format_layout_json(optimark::io::layout_report(result, capture, o));
    const auto back = optimark::io::parse_layout_json(text, "l.json");
    CHECK(optimark::io::format_layout_json(back) == text);
    // And what was read is what was written.
    CHECK(back.target_count == 5);
    CHECK(back.layout.size() == result.layout.size() + twins.size());
    CHECK(back.layout.back().mirror_of == twins.back().mirror_of);
    CHECK(back.regions[0].samples_filled == 7);
    CHECK(back.has_plane);
    CHECK(back.plane_as_written.normal == plane.normal);
    CHECK(back.sections.contains("stabilization"));
    const auto j = nlohmann::ordered_json::parse(text);
    std::vector<std::string> keys;
    for (const auto& item : j.items()) keys.push_back(item.key());
    CHECK(keys == std::vector<std::string>{"optimark_version", "input", "target", "parameters", "regions", "layout",
                                           "excluded", "stabilization", "mirror"});
    CHECK(j["mirror"]["twins"].size() == twins.size());
    CHECK(j["mirror"]["twins"][0]["name"] == twins[0].name);
    // Unknown "parameters" keys survive the round trip too (a newer writer's option).
    auto edited = j;
    edited["parameters"]["threads"] = 4;
    const std::string text2 = edited.dump(2) + "\n";
    CHECK(optimark::io::format_layout_json(optimark::io::parse_layout_json(text2)) == text2);
  }

  TEST_CASE("a layout report refuses extra sections that would replace its own - and mistyped fields") {
    const auto capture = fixtures::hand_capture();
    optimark::LayoutParameters p;
    p.stride = 1;  // the hand capture has 4 frames
    const auto result = optimark::compute_layout(capture, optimark::RegionMap::single(capture, "face"), p);
    optimark::io::LayoutReportOptions o;
    o.sections["regions"] = 1;
    CHECK_THROWS_WITH_AS(optimark::io::layout_report(result, capture, o),
                         doctest::Contains("[optimark.layout_json.section]"), optimark::invalid_input);
    o.sections = nlohmann::ordered_json::object();
    o.samples_filled_per_marker = std::vector<optimark::Index>{1};
    CHECK_THROWS_WITH_AS(optimark::io::layout_report(result, capture, o),
                         doctest::Contains("[optimark.layout_json.samples_filled]"), optimark::invalid_input);
    CHECK_THROWS_WITH_AS(
        optimark::io::parse_layout_json(R"({"regions": [], "layout": [], "parameters": {"stride": "5"}})", "l.json"),
        doctest::Contains("parameters: \"stride\" must be an integer"), optimark::parse_error);
  }
}
