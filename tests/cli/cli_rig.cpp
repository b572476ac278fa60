// optimark rig, then optimark drive --rig, end to end on the built-in capture: the rig's file,
// a performance of its markers in another column order with extra markers, the take's weights
// against the capture's own displacements, the take against --bake, and every refusal.
#define OPTIMARK_TINYGLTF_IMPLEMENTATION
#include <optimark/io/gltf.hpp>
#include <optimark/io/rig_gltf.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <sstream>

#include "test_support.hpp"

using namespace optimark_test;

namespace {
std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, sep)) out.push_back(cell);
  return out;
}

/// The first `rows` frames of a capture CSV, with the columns of `markers` only, in that order.
std::string select_columns(const std::string& csv, const std::vector<std::string>& markers, int rows) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split(line);
  std::vector<std::size_t> cols = {0, 1};
  for (const std::string& m : markers)
    for (const char* a : {"_x", "_y", "_z"}) {
      const auto it = std::find(head.begin(), head.end(), m + a);
      REQUIRE(it != head.end());
      cols.push_back(std::size_t(it - head.begin()));
    }
  std::string out;
  for (int r = 0; r <= rows && (r == 0 || std::getline(in, line)); ++r) {
    const std::vector<std::string> cells = r == 0 ? head : split(line);
    for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + cells[cols[i]];
    out += "\n";
  }
  return out;
}

/// The JSON chunk and the BIN chunk of a .glb.
std::pair<nlohmann::json, std::string> glb_parts(const std::string& glb) {
  std::uint32_t n = 0, m = 0;
  std::memcpy(&n, glb.data() + 12, 4);
  std::memcpy(&m, glb.data() + 20 + n, 4);
  return {nlohmann::json::parse(glb.substr(20, n)), glb.substr(28 + n, m)};
}

std::vector<float> floats_of(const nlohmann::json& j, const std::string& bin, int accessor) {
  const auto& a = j["accessors"][std::size_t(accessor)];
  const auto& v = j["bufferViews"][a["bufferView"].get<std::size_t>()];
  const std::size_t n = a["count"].get<std::size_t>() * (a["type"] == "SCALAR" ? 1 : 3);
  std::vector<float> out(n);
  std::memcpy(out.data(), bin.data() + v.value("byteOffset", 0) + a.value("byteOffset", 0), n * 4);
  return out;
}
}  // namespace

TEST_SUITE("cli") {
  TEST_CASE("rig then drive --rig on the built-in capture") {
    const auto layout = temp_path("rig_layout.json"), rig = temp_path("face-rig.glb"), info = temp_path("rig.json"),
               dense = temp_path("dense.csv"), perf = temp_path("performance.csv"), take = temp_path("take.glb"),
               baked = temp_path("baked.glb");
    REQUIRE(run_cli("layout --quiet --json " + q(layout)).exit_code == 0);
    const auto r = run_cli("rig --quiet --layout " + q(layout) + " --model sparse --max-markers 4 --out " + q(rig) +
                           " --json " + q(info));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("rig: sparse model, 22 layout markers -> 141 vertices (dense markers)") != std::string::npos);
    const std::string rig_bytes = read_text(rig);
    const auto [rj, rbin] = glb_parts(rig_bytes);
    const auto& extras = rj["meshes"][0]["extras"];
    const nlohmann::json described = nlohmann::json::parse(read_text(info));
    CHECK(extras["optimark"] == described);
    CHECK(described["model"] == "sparse");
    CHECK(described["max_markers"] == 4);
    CHECK(described["fitted_on"]["source"] == "built-in");
    CHECK(described["held_out"]["rmse_mm"].get<double>() > 0);
    const std::vector<std::string> markers = described["markers"].get<std::vector<std::string>>();
    REQUIRE(markers.size() == 22);
    REQUIRE(rj["meshes"][0]["primitives"][0]["targets"].size() == 66);
    CHECK(extras["targetNames"][0] == markers[0] + ".x");
    CHECK(extras["targetNames"][65] == markers[21] + ".z");
    // Each target moves at most the vertices that chose its marker: sparse accessors.
    int sparse = 0;
    for (const auto& t : rj["meshes"][0]["primitives"][0]["targets"])
      sparse += rj["accessors"][t["POSITION"].get<std::size_t>()].contains("sparse") ? 1 : 0;
    CHECK(sparse > 0);
    // The same rig again: the same bytes.
    const auto again = temp_path("face-rig-again.glb");
    REQUIRE(run_cli("rig --quiet --layout " + q(layout) + " --model sparse --max-markers 4 --threads 1 --out " + q(again))
                .exit_code == 0);
    CHECK(read_text(again) == rig_bytes);

    // A performance: the rig's markers in reverse column order, plus two markers it ignores.
    REQUIRE(run_cli("synth --quiet --seed 2 --out " + q(dense)).exit_code == 0);
    std::vector<std::string> columns(markers.rbegin(), markers.rend());
    for (const std::string& extra : {"cheek10", "chin01"})
      if (std::find(markers.begin(), markers.end(), extra) == markers.end()) columns.insert(columns.begin() + 3, extra);
    write_text(perf, select_columns(read_text(dense), columns, 120));
    const auto rd = run_cli("drive --quiet --rig " + q(rig) + " --input " + q(perf) + " --rest-frame 2 --stride 10 --out " +
                            q(take));
    INFO(rd.output);
    REQUIRE(rd.exit_code == 0);
    CHECK(rd.output.find("66 morph targets, and 12 frames") != std::string::npos);
    const std::string take_bytes = read_text(take);
    const auto [tj, tbin] = glb_parts(take_bytes);
    REQUIRE(tj["animations"].size() == 1);
    CHECK(tj["animations"][0]["channels"][0]["target"]["path"] == "weights");
    CHECK(tj["meshes"][0]["extras"]["optimark"]["take"]["rest_frame"] == 2);
    // The weights are each marker's displacement (mm) from frame 2, read off the CSV.
    const std::vector<float> w = floats_of(tj, tbin, tj["animations"][0]["samplers"][0]["output"].get<int>());
    REQUIRE(w.size() == 12 * 66);
    std::istringstream csv(read_text(perf));
    std::string line;
    std::getline(csv, line);
    const std::vector<std::string> head = split(line);
    std::vector<std::vector<double>> rows;
    while (std::getline(csv, line)) {
      std::vector<double> row;
      for (const std::string& c : split(line)) row.push_back(std::stod(c));
      rows.push_back(row);
    }
    for (std::size_t k : {std::size_t(0), std::size_t(7), std::size_t(21)})
      for (int a = 0; a < 3; ++a) {
        const std::size_t col = std::size_t(std::find(head.begin(), head.end(), markers[k] + "_" + "xyz"[a]) - head.begin());
        for (std::size_t f : {std::size_t(0), std::size_t(5), std::size_t(11)}) {
          const double expected = rows[10 * f][col] - rows[2][col];
          CHECK(double(w[66 * f + 3 * k + std::size_t(a)]) == doctest::Approx(expected).epsilon(1e-6).scale(1));
        }
      }
    // The take is the rig plus its animation: the same mesh and targets as the rig.
    CHECK(tj["meshes"][0]["primitives"][0]["targets"].size() == 66);

    // --bake: one morph target per frame, each the rig's shape-key sum at that frame's weights.
    REQUIRE(run_cli("drive --quiet --rig " + q(rig) + " --input " + q(perf) + " --rest-frame 2 --stride 10 --bake --out " +
                    q(baked))
                .exit_code == 0);
    const optimark::io::GltfMesh b = optimark::io::read_gltf_mesh(baked.string());
    REQUIRE(b.morph_targets.size() == 12);
    const optimark::io::RigFile t = optimark::io::read_rig_gltf(take.string());
    CHECK(t.animation_frames == 12);
    double worst = 0;
    for (std::size_t f = 0; f < 12; ++f) {
      Eigen::RowVectorXd d(66);
      for (Eigen::Index c = 0; c < 66; ++c) d(c) = double(w[66 * f + std::size_t(c)]);
      const Eigen::MatrixXd shape = t.model.positions(d) - t.mesh.vertices;  // mm
      worst = std::max(worst, (shape - b.morph_targets[f]).cwiseAbs().maxCoeff());
    }
    CHECK(worst < 1e-3);  // float storage, mm

    // The OBJ sequence stays.
    const auto obj = temp_path("rig_seq") / "frame.obj";
    std::filesystem::create_directories(obj.parent_path());
    REQUIRE(run_cli("drive --quiet --rig " + q(rig) + " --input " + q(perf) + " --stride 100 --out " + q(obj)).exit_code == 0);
    CHECK(std::filesystem::exists(obj.parent_path() / "frame_000100.obj"));
  }

  TEST_CASE("rig and drive --rig refusals: one line, exit code 2") {
    const auto layout = temp_path("rig_layout2.json"), rig = temp_path("r.glb"), dense = temp_path("dense2.csv"),
               perf = temp_path("perf2.csv"), cut = temp_path("cut.glb"), out = temp_path("out.glb"),
               baked = temp_path("not_a_rig.glb"), mesh = temp_path("small.obj");
    REQUIRE(run_cli("layout --quiet --json " + q(layout)).exit_code == 0);
    REQUIRE(run_cli("rig --quiet --layout " + q(layout) + " --model linear --out " + q(rig)).exit_code == 0);
    const nlohmann::json lj = nlohmann::json::parse(read_text(layout));
    std::vector<std::string> markers;
    for (const auto& m : lj["layout"]) markers.push_back(m["name"].get<std::string>());
    REQUIRE(run_cli("synth --quiet --out " + q(dense)).exit_code == 0);
    const std::string missing = markers[5];
    std::vector<std::string> some = markers;
    some.erase(some.begin() + 5);
    write_text(perf, select_columns(read_text(dense), some, 30));
    const auto r = run_cli("drive --quiet --rig " + q(rig) + " --input " + q(perf) + " --out " + q(out));
    expect_error(r, "[optimark.drive.missing_marker]");
    CHECK(r.output.find("'" + missing + "'") != std::string::npos);
    // A rig cut anywhere.
    const std::string bytes = read_text(rig);
    for (std::size_t at : {std::size_t(3), std::size_t(19), bytes.size() / 3, bytes.size() - 1}) {
      write_text(cut, bytes.substr(0, at));
      expect_error(run_cli("drive --quiet --rig " + q(cut) + " --input " + q(dense) + " --out " + q(out)),
                   at < 4 ? "[optimark.rig.not_a_rig]" : "[optimark.rig.read]");
    }
    // Not a rig: the layout report, and drive's own baked glTF.
    expect_error(run_cli("drive --quiet --rig " + q(layout) + " --input " + q(dense) + " --out " + q(out)),
                 "[optimark.rig.not_a_rig]");
    REQUIRE(run_cli("drive --quiet --rig " + q(rig) + " --input " + q(dense) + " --bake --max-frames 2 --out " + q(baked))
                .exit_code == 0);
    expect_error(run_cli("drive --quiet --rig " + q(baked) + " --input " + q(dense) + " --out " + q(out)),
                 "[optimark.rig.not_a_rig]");
    // A render mesh of another vertex count.
    write_text(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const auto rs = run_cli("drive --quiet --rig " + q(rig) + " --input " + q(dense) + " --mesh " + q(mesh) + " --out " + q(out));
    expect_error(rs, "[optimark.drive.rig_size]");
    CHECK(rs.output.find("3 vertices") != std::string::npos);
    // No output over an input; arguments that do not go together; a bad rig output.
    const std::string before = read_text(rig);
    expect_error(run_cli("drive --quiet --rig " + q(rig) + " --input " + q(dense) + " --out " + q(rig)),
                 "[optimark.cli.output_is_input]");
    expect_error(run_cli("rig --quiet --layout " + q(layout) + " --out " + q(rig) + " --json " + q(rig)),
                 "[optimark.cli.output_is_input]");
    expect_error(run_cli("rig --quiet --layout " + q(layout) + " --out " + q(layout)), "[optimark.cli.rig_out]");
    CHECK(read_text(rig) == before);
    expect_error(run_cli("drive --quiet --input " + q(dense) + " --out " + q(out)), "[optimark.cli.drive_args]");
    expect_error(run_cli("drive --quiet --rig " + q(rig) + " --layout " + q(layout) + " --out " + q(out)),
                 "[optimark.cli.drive_args]");
    expect_error(run_cli("drive --quiet --rig " + q(rig) + " --input " + q(dense) + " --rest-frame 99999999 --out " + q(out)),
                 "[optimark.drive.rest_frame]");
    expect_error(run_cli("rig --quiet --layout " + q(layout) + " --max-markers 0 --out " + q(out)),
                 "[optimark.rig.max_markers]");
    CHECK(!std::filesystem::exists(out));
  }

  TEST_CASE("rig --mesh: the dense markers' own mesh one to one, another interpolated, in its units") {
    const auto layout = temp_path("rig_layout3.json"), plain = temp_path("plain.glb"), own = temp_path("own.obj"),
               own_rig = temp_path("own.glb"), small_mm = temp_path("small_mm.obj"), small_cm = temp_path("small_cm.obj"),
               rig_mm = temp_path("small_mm.json"), rig_cm = temp_path("small_cm.json"), glb_mm = temp_path("small_mm.glb"),
               glb_cm = temp_path("small_cm.glb");
    REQUIRE(run_cli("layout --quiet --json " + q(layout)).exit_code == 0);
    // The influence rig's base mesh is the dense markers at rest (c = 0): an OBJ of it, with
    // a strip of triangles, is the capture's own mesh.
    REQUIRE(run_cli("rig --quiet --layout " + q(layout) + " --model influence --out " + q(plain)).exit_code == 0);
    const optimark::io::RigFile base = optimark::io::read_rig_gltf(plain.string());
    REQUIRE(base.model.vertices() == 141);
    std::string obj;
    char line[128];
    for (Eigen::Index v = 0; v < 141; ++v) {
      std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", base.mesh.vertices(v, 0), base.mesh.vertices(v, 1),
                    base.mesh.vertices(v, 2));
      obj += line;
    }
    for (int v = 1; v + 2 <= 141; v += 2) obj += "f " + std::to_string(v) + " " + std::to_string(v + 1) + " " + std::to_string(v + 2) + "\n";
    write_text(own, obj);
    const auto r = run_cli("rig --quiet --layout " + q(layout) + " --mesh " + q(own) + " --out " + q(own_rig));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("141 vertices (mesh (one to one))") != std::string::npos);
    const auto [oj, obin] = glb_parts(read_text(own_rig));
    CHECK(oj["meshes"][0]["extras"]["optimark"]["held_out"]["edges_from"] == "mesh");
    CHECK(oj["meshes"][0]["extras"]["optimark"]["held_out"]["edges"] == 210);  // a strip of 70 triangles: 140 + 70 sides
    CHECK(oj["meshes"][0]["primitives"][0].contains("indices"));
    // Four vertices (a triangle at three layout markers and a far point): interpolated. The
    // same mesh in cm, read with --mesh-units cm, gives the same rig.
    const auto lj = nlohmann::json::parse(read_text(layout));
    std::string mm = "", cm = "";
    for (int k = 0; k < 3; ++k) {
      const auto& p = lj["layout"][std::size_t(k)]["position"];
      std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      mm += line;
      std::snprintf(line, sizeof line, "v %.7f %.7f %.7f\n", p[0].get<double>() / 10, p[1].get<double>() / 10,
                    p[2].get<double>() / 10);
      cm += line;
    }
    write_text(small_mm, mm + "v 500 500 500\nf 1 2 3\n");
    write_text(small_cm, cm + "v 50 50 50\nf 1 2 3\n");
    REQUIRE(run_cli("rig --quiet --layout " + q(layout) + " --mesh " + q(small_mm) + " --out " + q(glb_mm) + " --json " +
                    q(rig_mm))
                .exit_code == 0);
    REQUIRE(run_cli("rig --quiet --layout " + q(layout) + " --mesh " + q(small_cm) + " --mesh-units cm --out " + q(glb_cm) +
                    " --json " + q(rig_cm))
                .exit_code == 0);
    const auto a = nlohmann::json::parse(read_text(rig_mm)), b = nlohmann::json::parse(read_text(rig_cm));
    CHECK(a["fitted_on"]["vertices"] == "mesh (interpolated)");
    CHECK(a["vertices"] == 4);
    CHECK(a["held_out"]["edges"] == 3);
    CHECK(b["held_out"]["rmse_mm"].get<double>() == doctest::Approx(a["held_out"]["rmse_mm"].get<double>()).epsilon(1e-5));
    const auto ja = glb_parts(read_text(glb_mm)).first, jb = glb_parts(read_text(glb_cm)).first;
    const int pa = ja["meshes"][0]["primitives"][0]["attributes"]["POSITION"], pb = jb["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    for (int c = 0; c < 3; ++c)
      CHECK(ja["accessors"][pa]["max"][c].get<double>() ==
            doctest::Approx(jb["accessors"][pb]["max"][c].get<double>()).epsilon(1e-5));
    CHECK(ja["accessors"][pa]["max"][0].get<double>() == doctest::Approx(0.5).epsilon(1e-3));  // 500 mm = 0.5 m
  }

  TEST_CASE("evaluate --driving-models: every row's layout as the three rigs, linear = the row's own error") {
    const auto plain = temp_path("eval_plain.json"), with = temp_path("eval_driving.json");
    const std::string args = "evaluate --quiet --methods seed,qr --counts 8,16 --stride 20";
    REQUIRE(run_cli(args + " --json " + q(plain)).exit_code == 0);
    const auto r = run_cli(args + " --driving-models --max-markers 4 --json " + q(with));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("| sparse (P = 4) |") != std::string::npos);
    const nlohmann::json a = nlohmann::json::parse(read_text(plain)), b = nlohmann::json::parse(read_text(with));
    CHECK(!a.contains("driving_models"));
    CHECK(a["results"] == b["results"]);  // the rows are unchanged by the flag
    REQUIRE(b["driving_models"].size() == a["results"].size());
    for (std::size_t i = 0; i < a["results"].size(); ++i) {
      const auto& row = a["results"][i];
      const auto& dm = b["driving_models"][i];
      CHECK(dm["method"] == row["method"]);
      CHECK(dm["count"] == row["count"]);
      REQUIRE(dm["models"].size() == 3);
      CHECK(dm["models"][0]["model"] == "influence");
      CHECK(dm["models"][0]["rmse_mm"].get<double>() == doctest::Approx(row["rmse_mm_influence"].get<double>()));
      CHECK(dm["models"][1]["model"] == "linear");
      CHECK(dm["models"][1]["rmse_mm"].get<double>() == doctest::Approx(row["rmse_mm"].get<double>()));
      CHECK(dm["models"][1]["p95_mm"].get<double>() == doctest::Approx(row["p95_mm"].get<double>()));
      CHECK(dm["models"][2]["model"] == "sparse");
      CHECK(dm["models"][2]["edge_rmse_mm"].get<double>() > 0);
    }
  }

  TEST_CASE("evaluate --nested --driving-models: each block driven by its fold's layout; the page shows the rigs") {
    const auto with = temp_path("eval_driving_nested.json"), page = temp_path("eval_driving_nested.html");
    const std::string args = "evaluate --quiet --methods seed,qr --counts 8,16 --stride 20 --nested";
    const auto r = run_cli(args + " --driving-models --max-markers 4 --json " + q(with) + " --html " + q(page));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("each block's layout chosen without it") != std::string::npos);
    const nlohmann::json b = nlohmann::json::parse(read_text(with));
    CHECK(b["protocol"]["driving_models"].get<std::string>().find("models_nested") != std::string::npos);
    REQUIRE(b["driving_models"].size() == b["results"].size());
    for (std::size_t i = 0; i < b["results"].size(); ++i) {
      const auto& row = b["results"][i];
      const auto& dm = b["driving_models"][i];
      REQUIRE(dm["models_nested"].size() == 3);
      // The nested rigs are the protocol's own nested errors: linear = rmse_mm_nested,
      // influence = rmse_mm_influence_nested (computed elsewhere, eval/nested.hpp).
      CHECK(dm["models_nested"][0]["rmse_mm"].get<double>() ==
            doctest::Approx(row["rmse_mm_influence_nested"].get<double>()).epsilon(1e-9));
      CHECK(dm["models_nested"][1]["rmse_mm"].get<double>() ==
            doctest::Approx(row["rmse_mm_nested"].get<double>()).epsilon(1e-9));
      CHECK(dm["models"][1]["rmse_mm"].get<double>() == doctest::Approx(row["rmse_mm"].get<double>()));
    }
    // The evaluate page carries each row's nested rigs (the viewer draws them as a table).
    const std::string html = read_text(page);
    const auto at = html.find("\"driving\":[{\"model\":\"influence\"");
    CHECK(at != std::string::npos);
  }
}
