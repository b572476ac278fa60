// Tests of html/up_axis.hpp: the rule that chooses the viewer's up axis and front, on the built-in
// capture (y up, front +z), the same capture as a camera's frame would hold it (rotated half a
// turn about x: y down, z away, so up -y and front -z), with its axes renamed (z up), without
// motion, and given; the axis names and their refusals; and the page data it becomes.
#include <optimark/html/layout_page.hpp>
#include <optimark/html/up_axis.hpp>
#include <optimark/synth/face.hpp>
#include <optimark/synth/face_4d.hpp>

#include <doctest/doctest.h>

using optimark::Index;

namespace up_axis_test {
/// `c` with its coordinates mapped: new axis k = sign[k] * old axis from[k].
optimark::Capture mapped(optimark::Capture c, std::array<int, 3> from, std::array<int, 3> sign) {
  const Eigen::MatrixXd p = c.positions;
  for (Index m = 0; m < c.markers(); ++m)
    for (int k = 0; k < 3; ++k) c.positions.col(3 * m + k) = sign[std::size_t(k)] * p.col(3 * m + from[std::size_t(k)]);
  return c;
}
}  // namespace up_axis_test

TEST_SUITE("html") {
  TEST_CASE("up axis: chosen from the data - the built-in face, a camera's frame, z up, no motion, given") {
    using up_axis_test::mapped;
    const optimark::Capture face = optimark::synthesize_face().capture;
    const auto v = optimark::html::choose_view(face);
    CHECK(v.up.name() == "+y");
    CHECK(v.front().name() == "+z");
    CHECK(v.automatic);
    CHECK(v.reason.find("largest extent is along y") != std::string::npos);
    // A camera's frame: y down, z away from the camera (a proper rotation: x kept).
    const auto camera = optimark::html::choose_view(mapped(face, {0, 1, 2}, {1, -1, -1}));
    CHECK(camera.up.name() == "-y");
    CHECK(camera.front().name() == "-z");
    // Z up (Blender's frame): new z = old y, new y = -old z.
    const auto z_up = optimark::html::choose_view(mapped(face, {0, 2, 1}, {1, -1, 1}));
    CHECK(z_up.up.name() == "+z");
    CHECK(z_up.front().name() == "-y");
    // The face-like synthetic, and the same in a camera's frame.
    const optimark::Capture f4 = optimark::synthesize_4d_face(2000, 30, 3);
    CHECK(optimark::html::choose_view(f4).up.name() == "+y");
    CHECK(optimark::html::choose_view(mapped(f4, {0, 1, 2}, {1, -1, -1})).up.name() == "-y");
    CHECK(optimark::html::choose_view(mapped(f4, {0, 1, 2}, {1, -1, -1})).front().name() == "-z");
    // No motion: the largest extent, +, and the reason says so.
    Eigen::MatrixXd rest(face.markers(), 3);
    for (Index m = 0; m < face.markers(); ++m) rest.row(m) = face.point(0, m).transpose();
    const auto still = optimark::html::choose_view(rest, Eigen::VectorXd());
    CHECK(still.up.name() == "+y");
    CHECK(still.reason.find("no motion") != std::string::npos);
    // Given: taken as is, its front still the rule's.
    const auto given = optimark::html::choose_view(face, "-x");
    CHECK(given.up.name() == "-x");
    CHECK_FALSE(given.automatic);
    CHECK(given.reason == "given");
    CHECK(given.front().name() == "+z");
  }

  TEST_CASE("up axis: names, refusals, and the page's data") {
    CHECK(optimark::html::parse_axis("+x").name() == "+x");
    CHECK(optimark::html::parse_axis("-z").name() == "-z");
    CHECK(optimark::html::parse_axis("y").name() == "+y");
    for (const char* bad : {"", "+", "w", "+xy", "up", "--y"})
      CHECK_THROWS_WITH_AS(optimark::html::parse_axis(bad), doctest::Contains("html.up"), optimark::invalid_input);
    const optimark::SynthCapture s = optimark::synthesize_face();
    const optimark::LayoutResult r = optimark::compute_layout(s.capture, s.regions);
    optimark::html::LayoutPageOptions o;
    o.up = "-y";
    const auto page = optimark::html::layout_page(s.capture, r, o);
    CHECK(page.data["view"]["up"] == "-y");
    CHECK(page.data["view"]["automatic"] == false);
    CHECK(page.data["view"]["fronts"].size() == 6);
    CHECK(page.data["view"]["fronts"]["+y"] == "+z");
    const auto chosen = optimark::html::layout_page(s.capture, r);
    CHECK(chosen.data["view"]["up"] == "+y");
    CHECK(chosen.data["view"]["automatic"] == true);
    o.up = "sideways";
    CHECK_THROWS_WITH_AS(optimark::html::layout_page(s.capture, r, o), doctest::Contains("html.up"), optimark::invalid_input);
  }
}
