// The viewer page's pieces (html/): base64 against RFC 4648's vectors, the 16-bit positions
// against the capture (within the stated error; gaps stay missing), the frame stride of long
// captures, and the page's text: its data, its safety against names that would end a
// <script>, its refusals and its determinism. The browser tests (tests/viewer) draw it.
#include <doctest/doctest.h>

#include <optimark/html.hpp>
#include <optimark/layout.hpp>
#include <optimark/synth/face.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.hpp"

using namespace optimark;
using optimark_test::viewer_page_data;

namespace {
html::ViewerAssets html_fake_assets() {
  html::ViewerAssets a;
  a.three_js = "var THREE = {};";
  a.orbit_controls_js = "THREE.OrbitControls = function () {};";
  a.viewer_js = "window.viewer = 1;";
  return a;
}
Capture html_small_capture(Index frames) {
  Capture c;
  c.source = "test";
  c.marker_names = {"a", "b", "c"};
  c.positions.resize(frames, 9);
  for (Index t = 0; t < frames; ++t)
    for (Index k = 0; k < 9; ++k) c.positions(t, k) = 10.0 * double(k) + 0.37 * double(t) * double(k % 3 + 1);
  return c;
}
std::size_t html_occurrences(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}
}  // namespace

TEST_SUITE("html") {
  TEST_CASE("html: base64 - RFC 4648 test vectors - little-endian numbers") {
    const auto b = [](const std::string& s) { return html::base64(s.data(), s.size()); };
    CHECK(b("") == "");
    CHECK(b("f") == "Zg==");
    CHECK(b("fo") == "Zm8=");
    CHECK(b("foo") == "Zm9v");
    CHECK(b("foob") == "Zm9vYg==");
    CHECK(b("fooba") == "Zm9vYmE=");
    CHECK(b("foobar") == "Zm9vYmFy");
    // 1 and 258 as 16-bit little-endian: bytes 01 00 02 01.
    CHECK(html::little_endian_base64(std::vector<std::uint16_t>{1, 258}) == b(std::string("\x01\x00\x02\x01", 4)));
    // 1.0f is 0x3f800000: bytes 00 00 80 3f.
    CHECK(html::little_endian_base64(std::vector<float>{1.0f}) == b(std::string("\x00\x00\x80\x3f", 4)));
  }

  TEST_CASE("html: 16-bit positions - within the stated error - gaps stay missing") {
    Capture c = html_small_capture(40);
    c.positions(7, 3) = std::nan("");  // marker b, frame 7: a gap (x only: the whole sample is missing)
    const html::QuantisedFrames q = html::quantise_frames(c);
    REQUIRE(q.frames == 40);
    CHECK(q.frame_stride == 1);
    REQUIRE(q.codes.size() == std::size_t(40 * 3 * 3));
    // The step is the extent over 65534: x is column 0, 3 or 6, 10 k + 0.37 t; the largest is
    // marker c's at frame 39 (60 + 0.37 * 39), the smallest marker a's at frame 0 (0).
    CHECK(q.step(0) == doctest::Approx((60.0 + 0.37 * 39) / 65534.0));
    CHECK(q.max_error_mm() == doctest::Approx(0.5 * q.step.maxCoeff()));
    for (Index t = 0; t < 40; ++t)
      for (Index m = 0; m < 3; ++m)
        for (int a = 0; a < 3; ++a) {
          if (t == 7 && m == 1) {
            CHECK(std::isnan(q.decode(t, m, a)));
            CHECK(q.codes[std::size_t((t * 3 + m) * 3 + a)] == html::QuantisedFrames::missing);
            continue;
          }
          CHECK(std::fabs(q.decode(t, m, a) - c.positions(t, 3 * m + a)) <= q.max_error_mm() * (1 + 1e-9));
        }
  }

  TEST_CASE("html: a long capture keeps every k-th frame - refusals") {
    const Capture c = html_small_capture(2000);
    const html::QuantisedFrames q = html::quantise_frames(c, 800);
    CHECK(q.frame_stride == 3);  // ceil(2000 / 800)
    CHECK(q.frames == 667);      // frames 0, 3, ..., 1998
    CHECK(std::fabs(q.decode(1, 0, 0) - c.positions(3, 0)) <= q.max_error_mm());  // stored frame 1 is frame 3
    // The byte budget binds too: 3 markers x 6 bytes = 18 bytes a frame, 180 bytes = 10 frames.
    CHECK(html::quantise_frames(c, 800, 180).frames == 10);
    CHECK_THROWS_WITH(html::quantise_frames(html_small_capture(0)), doctest::Contains("html.empty_capture"));
    Capture gaps = html_small_capture(3);
    gaps.positions.setConstant(std::nan(""));
    CHECK_THROWS_WITH(html::quantise_frames(gaps), doctest::Contains("html.no_positions"));
    CHECK_THROWS_WITH(html::quantise_frames(c, 0), doctest::Contains("html.max_frames"));
  }

  TEST_CASE("html: the layout page - its data - hostile names - deterministic bytes") {
    SynthCapture s = synthesize_face();
    const std::string original = s.capture.marker_names[0];
    s.capture.marker_names[0] = "</script><b>x";  // a name that would end the data element
    for (auto& r : s.regions.regions)
      for (auto& n : r.markers)
        if (n == original) n = s.capture.marker_names[0];
    LayoutParameters p;
    const LayoutResult result = compute_layout(s.capture, s.regions, p);
    html::LayoutPageOptions o;
    o.credit = "test credit";
    const std::string text = html::layout_page(s.capture, result, o).text(html_fake_assets());
    CHECK(text == html::layout_page(s.capture, result, o).text(html_fake_assets()));
    // Every "</script" is an element's end: three scripts, the data, the positions.
    CHECK(html_occurrences(text, "</script") == html_occurrences(text, "<script"));
    CHECK(text.find("</script><b>x") == std::string::npos);
    const nlohmann::json d = viewer_page_data(text);
    CHECK(d["kind"] == "layout");
    CHECK(d["credit"] == "test credit");
    CHECK(d["markers"]["names"][0] == "</script><b>x");
    const std::string first = d["summary"][0];
    CHECK(first == std::to_string(result.layout.size()) + " layout markers from " +
                       std::to_string(s.capture.markers()));
    REQUIRE(d["layout"]["markers"].size() == result.layout.size());
    // Every layout marker founds its cluster: its cluster's representative is itself.
    for (std::size_t i = 0; i < result.layout.size(); ++i) {
      const Index m = d["layout"]["markers"][i];
      CHECK(m == result.layout[i].marker);
      const Index k = d["markers"]["cluster"][std::size_t(m)];
      CHECK(d["markers"]["representative"][std::size_t(k)] == m);
    }
    // Each region's count of layout markers is its clusters'.
    for (std::size_t r = 0; r < result.regions.size(); ++r)
      CHECK(d["regions"][r]["layout"] == result.regions[r].clustering.clusters.size());
    CHECK(d["frames"]["count"] == 796);  // 19,093 frames, at most 800: every 24th
    CHECK(d["frames"]["stride"] == 24);
  }

  TEST_CASE("html: refusals - assets that would end their script - pages with nothing to show") {
    html::ViewerAssets bad = html_fake_assets();
    bad.viewer_js = "x = '</script>';";
    html::Page page;
    page.kind = "layout";
    CHECK_THROWS_WITH(page.text(bad), doctest::Contains("html.assets"));
    bad.viewer_js.clear();
    CHECK_THROWS_WITH(page.text(bad), doctest::Contains("html.assets"));
    CHECK_THROWS_WITH(html::read_viewer_assets("/nonexistent/three"), doctest::Contains("html.assets"));
    const Capture c = html_small_capture(10);
    RegionMap map = RegionMap::single(c);
    EvaluationProtocol protocol;
    protocol.stride = 1;
    const EvaluationData d = prepare_evaluation(c, map, protocol);
    CHECK_THROWS_WITH(html::evaluate_page(c, d, {}), doctest::Contains("html.no_rows"));
    html::EvaluatedRow row;
    row.method = "qr";
    row.k = 1;
    row.layout = {0};
    row.marker_rmse_mm = Eigen::VectorXd::Zero(2);  // 3 markers evaluated
    CHECK_THROWS_WITH(html::evaluate_page(c, d, {row}), doctest::Contains("html.marker_errors"));
    InfluenceWeights w;
    w.markers = {"a"};
    w.weights.resize(3, 1);
    CHECK_THROWS_WITH(html::influence_page(w, Eigen::MatrixXd::Zero(2, 3), {}, Eigen::MatrixXd::Zero(1, 3)),
                      doctest::Contains("html.influence_sizes"));
  }

  TEST_CASE("html: read_viewer_assets finds three.js and the viewer's script") {
    if (!std::ifstream("/usr/share/javascript/three/three.min.js")) {
      MESSAGE("SKIPPED: Debian's libjs-three is not installed");
      return;
    }
    const html::ViewerAssets a = html::read_viewer_assets();
    CHECK(a.three_js.find("REVISION=\"111\"") != std::string::npos);
    CHECK(a.orbit_controls_js.find("OrbitControls") != std::string::npos);
    CHECK(a.viewer_js.find("window.optimarkViewer") != std::string::npos);  // viewer.js, next to assets.hpp
    CHECK(a.three_origin == "/usr/share/javascript/three");
  }

  TEST_CASE("html: the evaluate page carries each row's marker errors and layout in capture numbering") {
    const Capture c = html_small_capture(10);
    RegionMap map;
    map.regions.push_back(Region{"r", {"c", "a"}});  // evaluated markers: c, a (capture 2, 0)
    EvaluationProtocol protocol;
    protocol.stride = 1;
    const EvaluationData d = prepare_evaluation(c, map, protocol);
    html::EvaluatedRow row;
    row.method = "qr";
    row.k = 1;
    row.rmse_mm = 0.5;
    row.layout = {0};  // marker c
    row.marker_rmse_mm = Eigen::Vector2d(0.25, 0.75);
    const std::string text = html::evaluate_page(c, d, {row}).text(html_fake_assets());
    const nlohmann::json j = viewer_page_data(text);
    CHECK(j["evaluation"]["rows"][0]["layout"][0] == 2);
    CHECK(j["evaluation"]["markers"] == nlohmann::json::array({2, 0}));
    CHECK(j["markers"]["region"] == nlohmann::json::array({0, -1, 0}));
    // 0.25f and 0.75f little-endian, base64.
    CHECK(text.find("id=\"optimark-error-0\">" + html::little_endian_base64(std::vector<float>{0.25f, 0.75f})) !=
          std::string::npos);
  }
}
