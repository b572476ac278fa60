// The tool's --html (the viewer page, include/optimark/html/): written on layout, evaluate and
// influence; never over an input; --mesh only with --html; the built-in capture's page within
// 2 MB and the same bytes every run. The pages are drawn in a browser by tests/viewer.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "test_support.hpp"

using optimark_test::expect_error;
using optimark_test::q;
using optimark_test::read_text;
using optimark_test::run_cli;
using optimark_test::temp_path;
using optimark_test::viewer_page_data;
using optimark_test::wavy_csv;
using optimark_test::write_text;

TEST_SUITE("cli") {
  TEST_CASE("cli html: the built-in capture's layout page - within 2 MB - the same bytes every run") {
    const auto a = temp_path("builtin_a.html"), b = temp_path("builtin_b.html");
    REQUIRE(run_cli("layout -q --mirror --html " + q(a)).exit_code == 0);
    REQUIRE(run_cli("layout -q --mirror --html " + q(b)).exit_code == 0);
    const std::string text = read_text(a);
    CHECK(text == read_text(b));
    CHECK(text.size() <= 2'000'000);
    CHECK(text.rfind("<!DOCTYPE html>", 0) == 0);
    CHECK(text.find("REVISION=\"111\"") != std::string::npos);  // three.js r111, inlined
    CHECK(text.find("OrbitControls") != std::string::npos);
    CHECK(text.find("window.optimarkViewer") != std::string::npos);  // viewer.js
    const auto d = viewer_page_data(text);
    CHECK(d["kind"] == "layout");
    CHECK(d["layout"]["twins"].size() > 0);
    CHECK(d["credit"].get<std::string>().find("built-in") != std::string::npos);
  }

  TEST_CASE("cli html: evaluate and influence pages - a mesh under the layout") {
    const auto layout = temp_path("h_layout.json"), eval = temp_path("h_eval.html"), infl = temp_path("h_infl.html");
    const auto mesh = temp_path("h_mesh.obj"), lmesh = temp_path("h_lmesh.html"), w = temp_path("h_w.csv");
    REQUIRE(run_cli("layout -q --json " + q(layout)).exit_code == 0);
    REQUIRE(run_cli("evaluate -q --methods qr,farthest --counts 4,8 --html " + q(eval)).exit_code == 0);
    auto e = viewer_page_data(read_text(eval));
    CHECK(e["kind"] == "evaluate");
    CHECK(e["evaluation"]["rows"].size() == 4);
    CHECK(e["evaluation"]["rows"][0]["layout"].size() == 4);
    CHECK(e["evaluation"]["chart_svg"].get<std::string>().rfind("<svg", 0) == 0);
    // A square of two triangles around the face.
    write_text(mesh, "v -80 -80 0\nv 80 -80 0\nv 80 80 0\nv -80 80 0\nf 1 2 3 4\n");
    REQUIRE(run_cli("influence -q --layout " + q(layout) + " --mesh " + q(mesh) + " --out " + q(w) + " --html " +
                    q(infl)).exit_code == 0);
    auto i = viewer_page_data(read_text(infl));
    CHECK(i["kind"] == "influence");
    CHECK(i["influence"]["vertex_count"] == 4);
    CHECK(i["mesh"]["faces"] == 2);  // the quad as a triangle fan
    REQUIRE(run_cli("layout -q --mesh " + q(mesh) + " --html " + q(lmesh)).exit_code == 0);
    CHECK(viewer_page_data(read_text(lmesh))["mesh"]["vertices"] == 4);
  }

  TEST_CASE("cli html: an --html path that names an input is refused - the input kept") {
    const auto csv = temp_path("h_in.csv"), layout = temp_path("h_in.json"), w = temp_path("h_in_w.csv");
    write_text(csv, wavy_csv(5, 40));
    const std::string before = read_text(csv);
    expect_error(run_cli("layout -q --input " + q(csv) + " --html " + q(csv)), "cli.output_is_input");
    expect_error(run_cli("evaluate -q --input " + q(csv) + " --counts 4 --methods qr --html " + q(csv)),
                 "cli.output_is_input");
    expect_error(run_cli("evaluate -q --inputs " + q(csv) + "," + q(csv) + " --counts 4 --methods qr --html " + q(csv)),
                 "cli.output_is_input");
    CHECK(read_text(csv) == before);
    REQUIRE(run_cli("layout -q --input " + q(csv) + " --json " + q(layout)).exit_code == 0);
    const std::string layout_text = read_text(layout);
    expect_error(run_cli("influence -q --input " + q(csv) + " --layout " + q(layout) + " --out " + q(w) + " --html " +
                         q(layout)),
                 "cli.output_is_input");
    CHECK(read_text(layout) == layout_text);
    expect_error(run_cli("layout -q --mesh " + q(csv)), "cli.mesh_needs_html");
  }

  TEST_CASE("cli html: --up on layout, evaluate and influence - chosen from the data without it, and said") {
    const auto a = temp_path("up_auto.html"), b = temp_path("up_given.html"), e = temp_path("up_eval.html");
    const auto layout = temp_path("up_layout.json"), infl = temp_path("up_infl.html"), w = temp_path("up_w.csv");
    const auto r = run_cli("layout --json " + q(layout) + " --html " + q(a));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("viewer: up +y, front +z (the largest extent is along y") != std::string::npos);
    const auto d = viewer_page_data(read_text(a));
    CHECK(d["view"]["up"] == "+y");
    CHECK(d["view"]["automatic"] == true);
    REQUIRE(run_cli("layout -q --up -y --html " + q(b)).exit_code == 0);
    CHECK(viewer_page_data(read_text(b))["view"]["up"] == "-y");
    CHECK(viewer_page_data(read_text(b))["view"]["automatic"] == false);
    REQUIRE(run_cli("evaluate -q --methods qr --counts 4 --up +z --html " + q(e)).exit_code == 0);
    CHECK(viewer_page_data(read_text(e))["view"]["up"] == "+z");
    REQUIRE(run_cli("influence -q --layout " + q(layout) + " --out " + q(w) + " --up -x --html " + q(infl)).exit_code == 0);
    CHECK(viewer_page_data(read_text(infl))["view"]["up"] == "-x");
    const auto bad = run_cli("layout -q --up sideways --html " + q(temp_path("up_bad.html")));
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("--up") != std::string::npos);
  }
}
