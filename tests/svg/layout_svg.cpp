// Tests of svg.hpp: the picture holds what it promises, and renders (rsvg-convert) to a PNG.
#include <optimark/layout.hpp>
#include <optimark/svg/layout_svg.hpp>

#include <cstdlib>
#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "test_support.hpp"

namespace {
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST_SUITE("svg") {
  TEST_CASE("every dense marker drawn - representatives larger - legend with counts") {
    const auto capture = fixtures::random_capture(12, 80, 5, 4);
    optimark::LayoutParameters p;
    p.stride = 1;
    optimark::RegionMap map;
    map.regions = {{"upper <&>", {"m0", "m1", "m2", "m3", "m4", "m5"}}, {"lower", {"m6", "m7", "m8", "m9", "m10", "m11"}}};
    const auto result = optimark::compute_layout(capture, map, p);
    const std::string svg = optimark::layout_svg(capture, result);
    // Front and side views each draw every marker; the legend adds one sample of each kind.
    CHECK(count(svg, "r=\"8\" fill=\"#") == 2 * result.layout.size() + 1);
    CHECK(count(svg, "r=\"4\" fill=") == 2 * (12 - result.layout.size()) + 1);
    CHECK(svg.find("side view (+z right, +y up)") != std::string::npos);
    CHECK(svg.find("upper &lt;&amp;&gt;") != std::string::npos);         // names escaped
    CHECK(svg.find(std::to_string(result.layout.size()) + " layout markers from 12") != std::string::npos);
    CHECK(svg.find("refinement factor 1") != std::string::npos);
    CHECK(svg == optimark::layout_svg(capture, result));  // deterministic
    // Twins and stabilisation markers are drawn distinctly, in both views.
    optimark::SvgOptions extras;
    extras.twins = {optimark::MirroredMarker{"twin", "upper", result.layout[0].name, Eigen::Vector3d(1, 2, 3)}};
    extras.stable_markers = {"m0", "m1", "m2"};
    const std::string with = optimark::layout_svg(capture, result, extras);
    CHECK(count(with, "(mirror of " + result.layout[0].name + ")") == 2);
    CHECK(count(with, "width=\"6\" height=\"6\"/>") == 2 * 3);
    CHECK(with.find("mirrored twin") != std::string::npos);
    optimark::SvgOptions same_axes;
    same_axes.horizontal_axis = same_axes.vertical_axis = 1;
    CHECK_THROWS_AS(optimark::layout_svg(capture, result, same_axes), optimark::invalid_input);

    if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) {
      std::cout << "SKIPPED: rsvg-convert not installed (Debian librsvg2-bin); the SVG is not rendered\n";
      return;
    }
    const auto svg_path = optimark_test::temp_path("layout.svg"), png = optimark_test::temp_path("layout.png");
    optimark_test::write_text(svg_path, svg);
    REQUIRE(std::system(("rsvg-convert -o '" + png.string() + "' '" + svg_path.string() + "'").c_str()) == 0);
    const std::string bytes = optimark_test::read_text(png);
    REQUIRE(bytes.size() > 1000);
    CHECK(bytes.compare(1, 3, "PNG") == 0);
  }
}
