// influence -> drive -> evaluate end to end on the built-in capture, and every error path's
// one line and exit code 2.
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>
#include <optimark/io/capture_file.hpp>
#include <optimark/io/csv.hpp>

#include "test_support.hpp"

using optimark_test::read_text;
using optimark_test::run_cli;
using optimark_test::temp_path;
using optimark_test::expect_error;
using optimark_test::q;
using optimark_test::write_text;
using optimark_test::wavy_csv;


TEST_SUITE("cli") {
  TEST_CASE("influence then drive then evaluate on the built-in capture") {
    const auto layout = temp_path("layout.json"), weights = temp_path("w.csv"), wjson = temp_path("w.json"),
               svg = temp_path("influence.svg"), mesh = temp_path("face.obj"), mw = temp_path("mesh_w.csv"),
               gltf = temp_path("anim.gltf"), objseq = temp_path("anim.obj"), eval = temp_path("eval.json"),
               curve = temp_path("curve.svg");
    REQUIRE(run_cli("layout --quiet --mirror --json " + q(layout)).exit_code == 0);
    const auto r = run_cli("influence --layout " + q(layout) + " --out " + q(weights) + " --json " + q(wjson) +
                           " --svg " + q(svg) + " --max-influences 4");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("influence: 141 vertices") != std::string::npos);
    CHECK(read_text(weights).rfind("vertex,marker,weight\n", 0) == 0);
    const auto wj = nlohmann::json::parse(read_text(wjson));
    CHECK(wj["vertices"] == 141);
    CHECK(wj["max_influences"] == 4);
    CHECK(read_text(svg).find("<svg") != std::string::npos);

    // A small mesh at the first three layout markers (a triangle) plus one far vertex.
    const auto lj = nlohmann::json::parse(read_text(layout));
    std::string obj = "# test face\n";
    for (int k = 0; k < 3; ++k) {
      const auto& p = lj["layout"][std::size_t(k)]["position"];
      obj += "v " + std::to_string(p[0].get<double>()) + " " + std::to_string(p[1].get<double>()) + " " +
             std::to_string(p[2].get<double>()) + "\n";
    }
    obj += "v 500 500 500\nf 1 2 3\nf -4 -2 -1\n";
    write_text(mesh, obj);
    const auto ri = run_cli("influence --quiet --layout " + q(layout) + " --mesh " + q(mesh) + " --out " + q(mw));
    INFO(ri.output);
    REQUIRE(ri.exit_code == 0);
    CHECK(ri.output.find("1 vertex(es) beyond the radius") != std::string::npos);

    const auto rd = run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(mw) + " --mesh " + q(mesh) +
                            " --out " + q(gltf) + " --stride 2000");
    INFO(rd.output);
    REQUIRE(rd.exit_code == 0);
    CHECK(rd.output.find("10 morph targets") != std::string::npos);
    const auto g = nlohmann::json::parse(read_text(gltf));
    CHECK(g["meshes"][0]["primitives"][0]["targets"].size() == 10);
    CHECK(g["animations"][0]["channels"][0]["target"]["path"] == "weights");
    const auto ro = run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(mw) + " --mesh " + q(mesh) +
                            " --out " + q(objseq) + " --stride 5000");
    REQUIRE(ro.exit_code == 0);
    const auto frame0 = objseq.parent_path() / "anim_000000.obj";
    CHECK(read_text(frame0).find("\nf 1 2 3\n") != std::string::npos);
    CHECK(std::filesystem::exists(objseq.parent_path() / "anim_015000.obj"));

    // Units. The glTF drive wrote is in metres (its rest mesh: the OBJ's mm / 1000) ...
    const auto& acc = g["accessors"][g["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()];
    CHECK(acc["max"][0].get<double>() == doctest::Approx(0.5));  // the far vertex, 500 mm
    // ... and read back as a mesh (auto: metres) it is the OBJ's mesh again.
    const auto gw = temp_path("gltf_w.csv"), gw_m = temp_path("gltf_w_m.csv");
    const auto rg = run_cli("influence --quiet --layout " + q(layout) + " --mesh " + q(gltf) + " --out " + q(gw));
    INFO(rg.output);
    REQUIRE(rg.exit_code == 0);
    CHECK(rg.output.find("1 vertex(es) beyond the radius") != std::string::npos);
    REQUIRE(run_cli("influence --quiet --layout " + q(layout) + " --mesh " + q(gltf) + " --mesh-units m --out " +
                    q(gw_m)).exit_code == 0);
    CHECK(read_text(gw_m) == read_text(gw));
    CHECK(run_cli("influence --quiet --layout " + q(layout) + " --mesh " + q(gltf) + " --mesh-units furlong --out " +
                  q(temp_path("x.csv"))).exit_code != 0);
    // An OBJ read as centimetres is driven in mm and written back in centimetres: the frame's
    // displacement from the input mesh is the mm run's divided by 10.
    const auto objcm = temp_path("cm.obj");
    REQUIRE(run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(mw) + " --mesh " + q(mesh) +
                    " --mesh-units cm --out " + q(objcm) + " --stride 5000").exit_code == 0);
    const auto first_vertex = [](const std::string& text) {
      const std::size_t at = text.find("\nv ");
      std::istringstream in(text.substr(at + 3));
      double x = 0, y = 0, z = 0;
      in >> x >> y >> z;
      return std::array<double, 3>{x, y, z};
    };
    const auto v_in = first_vertex("\n" + read_text(mesh)),
               v_mm = first_vertex(read_text(objseq.parent_path() / "anim_015000.obj")),
               v_cm = first_vertex(read_text(objcm.parent_path() / "cm_015000.obj"));
    double moved = 0;
    for (int k = 0; k < 3; ++k) {
      moved += std::abs(v_mm[k] - v_in[k]);
      CHECK(v_cm[k] - v_in[k] == doctest::Approx((v_mm[k] - v_in[k]) / 10).epsilon(1e-5));
    }
    CHECK(moved > 0.05);  // frame 15000 moves the vertex (else the check above is empty)
    CHECK(read_text(objcm.parent_path() / "cm_015000.obj").find("(cm)") != std::string::npos);

    const auto re = run_cli("evaluate --quiet --counts 6,8 --draws 3 --stride 25 --max-rmse-mm 2.5 --max-count 8 --json " + q(eval) +
                            " --svg " + q(curve));
    INFO(re.output);
    REQUIRE(re.exit_code == 0);
    CHECK(re.output.find("| method | K |") != std::string::npos);
    const auto ej = nlohmann::json::parse(read_text(eval));
    CHECK(ej["protocol"]["folds"] == 5);
    CHECK(ej["protocol"]["ridge_relative"].get<double>() == doctest::Approx(1e-6));
    CHECK(ej["results"].size() == 17);  // 8 methods x 2 counts + the error target
    for (const auto& row : ej["results"]) {
      CHECK(row.contains("method"));
      CHECK(row["markers"].size() == row["count"]);
      CHECK(row["rmse_mm"].get<double>() > 0);
      CHECK(row["rmse_mm_influence"].get<double>() > 0);
      CHECK(row["p95_mm"].get<double>() <= row["max_mm"].get<double>());
    }
    const auto& target = ej["results"][16];
    CHECK(target["method"] == "optimized");
    CHECK(target["target_met"] == true);
    CHECK(target["rmse_mm_nested"].get<double>() <= 2.5);  // judged on the nested error
    CHECK(target["requested"] == 0);
    CHECK(read_text(curve).find(">greedy</text>") != std::string::npos);
    // Deterministic.
    const auto eval2 = temp_path("eval2.json");
    REQUIRE(run_cli("evaluate --quiet --counts 6,8 --draws 3 --stride 25 --max-rmse-mm 2.5 --max-count 8 --json " + q(eval2)).exit_code == 0);
    CHECK(read_text(eval2) == read_text(eval));

    // --nested: every method's layout chosen again inside each fold, beside the plain number.
    const auto evaln = temp_path("eval_nested.json"), svgn = temp_path("eval_nested.svg");
    const auto rn = run_cli("evaluate --quiet --counts 6 --methods greedy,qr,seed,kmedoids,farthest,random --draws 3 "
                            "--stride 25 --nested --json " + q(evaln) + " --svg " + q(svgn));
    INFO(rn.output);
    REQUIRE(rn.exit_code == 0);
    CHECK(rn.output.find("chosen inside each fold") != std::string::npos);
    CHECK(rn.output.find("| qr | 6 |") != std::string::npos);
    CHECK(read_text(svgn).find("solid: linear (nested)") != std::string::npos);
    CHECK(read_text(svgn).find("dashed: influence (nested)") != std::string::npos);
    CHECK(rn.output.find("RMSE influence, inside each fold") != std::string::npos);
    const auto nj = nlohmann::json::parse(read_text(evaln));
    REQUIRE(nj["results"].size() == 6);
    for (const auto& row : nj["results"]) {
      INFO(row["method"]);
      REQUIRE(row.contains("rmse_mm_nested"));
      CHECK(row["rmse_mm_nested"].get<double>() > 0);
      REQUIRE(row.contains("rmse_mm_influence_nested"));
      CHECK(row["rmse_mm_influence_nested"].get<double>() > 0);
      if (row["method"] == "random") continue;
      REQUIRE(row["nested_layouts"].size() == 5);
      // The seed method reaches K only where its refinement search can (exact_count); the
      // baselines take exactly K, greedy at most K (left/right pairs together).
      for (const auto& l : row["nested_layouts"]) {
        if (row["method"] == "seed") CHECK(l.size() >= 1);
        else if (row["method"] == "greedy") CHECK(l.size() <= 6);
        else CHECK(l.size() == 6);
      }
      // Random and farthest never look at the motion: each fold keeps the layout, and the
      // nested error is the plain one.
      if (row["method"] == "farthest") {
        for (const auto& l : row["nested_layouts"]) CHECK(l == row["markers"]);
        CHECK(row["rmse_mm_nested"].get<double>() == doctest::Approx(row["rmse_mm"].get<double>()).epsilon(1e-9));
      }
    }
    const auto& rnd = nj["results"][5];
    REQUIRE(rnd["method"] == "random");
    CHECK(rnd["rmse_mm_nested"].get<double>() == doctest::Approx(rnd["rmse_mm"].get<double>()).epsilon(1e-9));
    // Without --nested, no method reports it.
    const auto plainj = temp_path("eval_plain.json");
    REQUIRE(run_cli("evaluate --quiet --counts 6 --methods qr --stride 25 --json " + q(plainj)).exit_code == 0);
    CHECK_FALSE(nlohmann::json::parse(read_text(plainj))["results"][0].contains("rmse_mm_nested"));
  }

  TEST_CASE("evaluate --methods optimized: plain and nested - the recommendation - fixed and forbidden") {
    const auto ej = temp_path("opt.json");
    const auto r = run_cli("evaluate --quiet --counts 6,10 --methods qr,variance,optimized --stride 25 --nested --json " + q(ej));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("| optimized | 6 |") != std::string::npos);
    const auto j = nlohmann::json::parse(read_text(ej));
    REQUIRE(j["results"].size() == 6);
    std::vector<std::string> opt6, qr10;
    for (const auto& row : j["results"]) {
      INFO(row["method"]);
      REQUIRE(row.contains("rmse_mm_nested"));
      REQUIRE(row["nested_layouts"].size() == 5);
      if (row["method"] == "qr") {
        if (row["count"] == 10) qr10 = row["markers"].get<std::vector<std::string>>();
        continue;
      }
      // No constraint by default: exactly K.
      CHECK(row["count"] == row["requested"]);
      CHECK(row["symmetric"] == false);
      CHECK(row["one_per_region"] == false);
      for (const auto& l : row["nested_layouts"]) CHECK(l.size() == row["requested"].get<std::size_t>());
      if (row["method"] == "variance") {
        // The exchange never raises the objective.
        CHECK(row["objective_mm2"].get<double>() <= row["greedy_objective_mm2"].get<double>());
        CHECK(row["objective_mm2"].get<double>() < row["total_variance_mm2"].get<double>());
        continue;
      }
      // optimized: the candidate of least inner cross-validated error, which the row names.
      REQUIRE(row.contains("chosen_candidate"));
      double least = 1e300;
      for (const char* c : {"variance", "qr", "kmedoids", "farthest"}) {
        REQUIRE(row.contains(std::string("inner_rmse_mm_") + c));
        least = std::min(least, row[std::string("inner_rmse_mm_") + c].get<double>());
      }
      const char* names[] = {"variance", "qr", "kmedoids", "farthest"};
      CHECK(row[std::string("inner_rmse_mm_") + names[row["chosen_candidate"].get<int>()]].get<double>() == least);
      CHECK(row["note"].get<std::string>().find("inner cross-validation chose") != std::string::npos);
      if (row["requested"] == 6) opt6 = row["markers"].get<std::vector<std::string>>();
    }
    // The recommendation: per K, the method of lowest nested RMSE, by the rows above.
    REQUIRE(j["recommended"].size() == 2);
    for (const auto& rec : j["recommended"]) {
      double best = 1e300;
      for (const auto& row : j["results"])
        if (row["requested"] == rec["K"]) best = std::min(best, row["rmse_mm_nested"].get<double>());
      CHECK(rec["rmse_mm_nested"].get<double>() == best);
      for (const auto& row : j["results"])
        if (row["requested"] == rec["K"] && row["method"] == rec["method"]) CHECK(row["rmse_mm_nested"] == best);
    }
    // Deterministic.
    const auto ej2 = temp_path("opt2.json");
    REQUIRE(run_cli("evaluate --quiet --counts 6,10 --methods qr,variance,optimized --stride 25 --nested --json " + q(ej2))
                .exit_code == 0);
    CHECK(read_text(ej2) == read_text(ej));

    // --forbidden: the plain layout's first marker is gone from every layout, plain and nested;
    // --fixed: a QR marker that the optimiser did not choose is in every layout.
    REQUIRE(!opt6.empty());
    std::string fixed;
    for (const auto& n : qr10)
      if (std::find(opt6.begin(), opt6.end(), n) == opt6.end()) fixed = n;
    REQUIRE(!fixed.empty());
    const auto cj = temp_path("opt_constrained.json");
    const auto rc = run_cli("evaluate --quiet --counts 6 --methods qr,optimized --stride 25 --nested --forbidden " +
                            opt6[0] + " --fixed " + fixed + " --json " + q(cj));
    INFO(rc.output);
    REQUIRE(rc.exit_code == 0);
    const auto c = nlohmann::json::parse(read_text(cj));
    const auto& row = c["results"][1];
    REQUIRE(row["method"] == "optimized");
    const auto has = [](const nlohmann::json& names, const std::string& n) {
      return std::find(names.begin(), names.end(), n) != names.end();
    };
    CHECK(has(row["markers"], fixed));
    CHECK_FALSE(has(row["markers"], opt6[0]));
    for (const auto& l : row["nested_layouts"]) {
      CHECK(has(l, fixed));
      CHECK_FALSE(has(l, opt6[0]));
    }
    CHECK(row["fixed"] == nlohmann::json::array({fixed}));
    // With constraints, the recommendation is among the methods that honour them.
    CHECK(c["recommended"][0]["method"] == "optimized");

    // --symmetric-pairs --region-minimum: the built-in capture's left/right pairs together, a
    // marker per region (K = 10 covers its regions).
    const auto sj = temp_path("opt_sym.json");
    REQUIRE(run_cli("evaluate --quiet --counts 10 --methods optimized --stride 25 --symmetric-pairs --region-minimum "
                    "--json " + q(sj)).exit_code == 0);
    const auto srow = nlohmann::json::parse(read_text(sj))["results"][0];
    CHECK(srow["one_per_region"] == true);
    CHECK(srow["region_minimum_met"] == true);
    CHECK(srow["count"].get<int>() <= 10);
    for (const auto& reg : srow["per_region"]) CHECK(reg["rmse_mm"].get<double>() >= 0);

    // Contradictions: exit 2, a stable id.
    std::string seven;
    for (std::size_t i = 0; i < 7 && i < qr10.size(); ++i) seven += (i ? "," : "") + qr10[i];
    expect_error(run_cli("evaluate --quiet --counts 6 --methods optimized --stride 25 --fixed " + seven),
                 "[optimark.select.fixed_count]");
    expect_error(run_cli("evaluate --quiet --counts 6 --methods optimized --stride 25 --fixed " + fixed +
                         " --forbidden " + fixed),
                 "[optimark.select.fixed_forbidden]");
    expect_error(run_cli("evaluate --quiet --counts 6 --methods optimized --stride 25 --forbidden no_such_marker"),
                 "[optimark.select.unknown_marker]");
    expect_error(run_cli("evaluate --quiet --counts 6 --methods qr --stride 25 --fixed " + fixed),
                 "[optimark.cli.constraints]");
  }

  TEST_CASE("layout --method optimized: clusters per region - mirror and influence downstream - refusals") {
    // The same seam as evaluate's, a layout with clusters per region (mouth09: a built-in marker).
    const auto lj = temp_path("opt_layout.json"), lw = temp_path("opt_weights.csv");
    const auto rl = run_cli("layout --quiet --method optimized --target-count 10 --stride 25 --forbidden mouth09 "
                            "--mirror --json " + q(lj));
    INFO(rl.output);
    REQUIRE(rl.exit_code == 0);
    CHECK(rl.output.find("layout: 10 markers (method optimized, stride 25)") != std::string::npos);
    const auto lay = nlohmann::json::parse(read_text(lj));
    CHECK(lay["parameters"]["method"] == "optimized");
    CHECK(lay["parameters"]["method_note"].get<std::string>().find("inner cross-validation chose") != std::string::npos);
    std::size_t own = 0;
    for (const auto& lm : lay["layout"]) {
      CHECK(lm["name"] != "mouth09");
      own += lm.contains("mirror_of") ? 0 : 1;
    }
    CHECK(own == 10);
    std::size_t members = 0;
    for (const auto& reg : lay["regions"]) {
      CHECK(reg["clusters"].size() >= 1);  // one marker per region at least
      for (const auto& cl : reg["clusters"]) members += cl["members"].size();
    }
    CHECK(members == 141);  // every marker in a cluster
    // Downstream of the layout, as on the seed's: mirrored twins, influence weights.
    const auto ri = run_cli("influence --layout " + q(lj) + " --out " + q(lw));
    INFO(ri.output);
    REQUIRE(ri.exit_code == 0);
    CHECK(ri.output.find("influence: 141 vertices") != std::string::npos);
    expect_error(run_cli("layout --quiet --method qr --stride 25"), "[optimark.cli.method_count]");
    expect_error(run_cli("layout --quiet --method qr --target-count 6 --pairwise"), "[optimark.cli.method_options]");
    expect_error(run_cli("layout --quiet --method qr --target-count 6 --fixed mouth09"), "[optimark.select.unsupported]");
  }

  TEST_CASE("influence drive and evaluate errors: one line - exit code 2") {
    const auto layout = temp_path("layout.json"), csv = temp_path("hand.csv"), w = temp_path("w.csv"),
               mesh = temp_path("m.obj"), out = temp_path("o.gltf");
    REQUIRE(run_cli("layout --quiet --json " + q(layout)).exit_code == 0);
    write_text(csv,
               "frame,time,a_x,a_y,a_z,b_x,b_y,b_z\n0,0,0,5,0,0,1,0\n1,0.1,1,5,1,2,2,1\n2,0.2,2,5,2,4,3,2\n"
               "3,0.3,3,5,3,6,4,3\n");
    expect_error(run_cli("influence --quiet --layout " + q(layout) + " --input " + q(csv) + " --out " + q(w)),
                 "layout JSON from a different capture");
    expect_error(run_cli("influence --quiet --layout " + q(temp_path("absent.json")) + " --out " + q(w)), "cannot open");
    const auto bad_layout = temp_path("bad_layout.json");
    write_text(bad_layout, "{\"regions\": 3}");
    expect_error(run_cli("influence --quiet --layout " + q(bad_layout) + " --out " + q(w)),
                 "[optimark.layout_json.shape]");
    expect_error(run_cli("influence --quiet --layout " + q(layout) + " --out " + q(w) + " --radius -1"),
                 "[optimark.influence.radius]");
    expect_error(run_cli("influence --quiet --layout " + q(layout) + " --out " + q(w) + " --kernel box"), "--kernel");
    expect_error(run_cli("influence --quiet --layout " + q(layout) + " --out " + q(layout)), "refusing to overwrite");
    write_text(mesh, "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
    expect_error(run_cli("influence --quiet --layout " + q(layout) + " --mesh " + q(mesh) + " --out " + q(w)), "line 3");
    expect_error(run_cli("influence --quiet --layout " + q(layout)), "--out is required");

    write_text(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    REQUIRE(run_cli("influence --quiet --layout " + q(layout) + " --mesh " + q(mesh) + " --out " + q(w)).exit_code == 0);
    const auto mesh4 = temp_path("m4.obj");
    write_text(mesh4, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\n");
    expect_error(run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(w) + " --mesh " + q(mesh4) +
                         " --out " + q(out)),
                 "[optimark.drive.size]");
    expect_error(run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(w) + " --mesh " + q(mesh) +
                         " --out " + q(temp_path("o.fbx"))),
                 "[optimark.cli.drive_out]");
    expect_error(run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(w) + " --mesh " + q(mesh) +
                         " --out " + q(out) + " --stride 0"),
                 "[optimark.parameters.stride]");
    const auto bad_w = temp_path("bad_w.csv");
    write_text(bad_w, "vertex,marker,weight\n0,nobody,1\n1,nobody,1\n2,nobody,1\n");
    expect_error(run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(bad_w) +
                         " --mesh " + q(mesh) + " --out " + q(out)),
                 "weights name layout marker 'nobody'");
    expect_error(run_cli("drive --quiet --layout " + q(layout) + " --weights " + q(w) + " --mesh " + q(mesh) +
                         " --out " + q(out) + " --input " + q(csv)),
                 "layout JSON from a different capture");

    expect_error(run_cli("evaluate --quiet --methods seed,magic"), "unknown method 'magic'");
    expect_error(run_cli("evaluate --quiet --counts 6,x"), "[optimark.cli.counts]");
    expect_error(run_cli("evaluate --quiet --counts 500"), "exceeds the 141 evaluated markers");
    expect_error(run_cli("evaluate --quiet --input " + q(csv) + " --inputs " + q(csv)), "exclude each other");
    expect_error(run_cli("evaluate --quiet --input " + q(csv) + " --counts 1 --stride 1"),
                 "[optimark.evaluate.too_few_frames]");
    expect_error(run_cli("evaluate --quiet --draws 0"), "[optimark.cli.draws]");
    expect_error(run_cli("evaluate --quiet --max-rmse-mm -1"), "[optimark.cli.max_rmse]");
    expect_error(run_cli("evaluate --quiet --counts 3 --folds 1"), "[optimark.evaluate.folds]");
  }

  TEST_CASE("evaluate --folds by-input: one capture held out per fold - per capture and pooled - refusals") {
    const auto a = temp_path("by_a.csv"), b = temp_path("by_b.csv"), c = temp_path("by_c.csv"),
               json_out = temp_path("by_input.json"), lay = temp_path("by_layout.json");
    write_text(a, wavy_csv(7, 60));
    write_text(b, wavy_csv(7, 50));
    write_text(c, wavy_csv(7, 40));
    const std::string inputs = q(a) + "," + q(b) + "," + q(c);
    const auto r = run_cli("evaluate --quiet --inputs " + inputs + " --folds by-input --stride 2 --methods qr,variance "
                           "--counts 2,3 --json " + q(json_out));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("| method | K | held out by_a.csv (mm) | held out by_b.csv (mm) | held out by_c.csv (mm) | "
                        "pooled (mm) |") != std::string::npos);
    const auto j = nlohmann::json::parse(read_text(json_out));
    CHECK(j["protocol"]["folds"] == "by-input");
    REQUIRE(j["inputs"].size() == 3);
    CHECK(j["inputs"][1]["frames_used"] == 25);  // 50 frames at stride 2
    CHECK(j["inputs"][2]["source"] == c.string());
    CHECK(j["credit"] == "inputs: by_a.csv, by_b.csv, by_c.csv");
    REQUIRE(j["results"].size() == 4);
    for (const auto& row : j["results"]) {
      REQUIRE(row["rmse_mm_nested_per_input"].size() == 3);
      REQUIRE(row["nested_layouts"].size() == 3);
      // The pooled error is the frames' weighted mean square of the captures'.
      double sse = 0;
      const double n[3] = {30, 25, 20};
      for (int i = 0; i < 3; ++i) sse += n[i] * std::pow(double(row["rmse_mm_nested_per_input"][i]["rmse_mm"]), 2);
      CHECK(double(row["rmse_mm_nested"]) == doctest::Approx(std::sqrt(sse / 75)));
      CHECK(row["rmse_mm_nested_per_input"][0]["input"] == a.string());
    }
    CHECK(j["recommended"].size() == 2);

    // layout --inputs: the captures pooled, each recorded.
    const auto l = run_cli("layout --quiet --inputs " + inputs + " --stride 2 --method qr --target-count 3 --json " + q(lay));
    INFO(l.output);
    REQUIRE(l.exit_code == 0);
    const auto lj = nlohmann::json::parse(read_text(lay));
    CHECK(lj["layout"].size() == 3);
    CHECK(lj["parameters"]["inputs"].size() == 3);
    CHECK(lj["parameters"]["input_stride"] == 2);

    expect_error(run_cli("evaluate --quiet --folds by-input --counts 2"), "[optimark.cli.folds]");
    expect_error(run_cli("evaluate --quiet --inputs " + q(a) + " --folds by-input --counts 2"),
                 "[optimark.evaluate.by_input]");
    expect_error(run_cli("evaluate --quiet --inputs " + inputs + " --common-markers --counts 2"),
                 "[optimark.cli.common_markers]");
    expect_error(run_cli("evaluate --quiet --folds two --counts 2"), "[optimark.cli.folds]");
    expect_error(run_cli("evaluate --quiet --input-rank 3 --counts 2"), "[optimark.cli.input_rank]");
    expect_error(run_cli("evaluate --quiet --inputs " + inputs + " --folds by-input --input-rank -1 --counts 2"),
                 "[optimark.cli.input_rank]");
    expect_error(run_cli("layout --quiet --input-rank 3 --method qr --target-count 2"), "[optimark.cli.input_rank]");
    expect_error(run_cli("evaluate --quiet --inputs " + inputs + " --folds by-input --max-rmse-mm 1"),
                 "[optimark.cli.folds]");
    expect_error(run_cli("layout --quiet --input " + q(a) + " --inputs " + inputs + " --method qr --target-count 2"),
                 "[optimark.cli.inputs]");
    // A capture without one of the markers is named.
    std::string other = wavy_csv(7, 40);
    other.replace(other.find("m6_x"), 4, "zz_x");
    write_text(c, other);
    const auto bad = run_cli("evaluate --quiet --inputs " + inputs + " --folds by-input --counts 2 --methods qr");
    expect_error(bad, "[optimark.archive.markers]");
    CHECK(bad.output.find("'m6' is missing from '" + c.string() + "'") != std::string::npos);
    // --common-markers pools on the six markers all three have; by_c.csv's one-axis leftovers
    // are not markers, so nothing is dropped from it, and m6 is dropped from the other two.
    const auto common = temp_path("by_common.json");
    const auto ok = run_cli("evaluate --quiet --inputs " + inputs + " --folds by-input --counts 2 --methods qr "
                            "--common-markers --json " + q(common));
    INFO(ok.output);
    REQUIRE(ok.exit_code == 0);
    const auto cj = nlohmann::json::parse(read_text(common));
    CHECK(cj["protocol"]["markers_evaluated"] == 6);
    CHECK(cj["protocol"]["markers"] == nlohmann::json::array({"m0", "m1", "m2", "m3", "m4", "m5"}));
    CHECK(cj["inputs"][0]["markers_dropped"] == nlohmann::json::array({"m6"}));
    CHECK(cj["inputs"][1]["markers_dropped"] == nlohmann::json::array({"m6"}));
    CHECK(cj["inputs"][2].count("markers_dropped") == 0);
  }

  TEST_CASE("evaluate --folds by-input on two captures: each held out once, temporal inner blocks, said in the JSON") {
    const auto a = temp_path("two_a.csv"), b = temp_path("two_b.csv"), out = temp_path("two.json");
    write_text(a, wavy_csv(7, 60));
    write_text(b, wavy_csv(7, 50));
    const auto r = run_cli("evaluate --quiet --inputs " + q(a) + "," + q(b) +
                           " --folds by-input --stride 1 --methods qr,variance,greedy,optimized --counts 2,3 --json " +
                           q(out));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(read_text(out));
    CHECK(j["protocol"]["inputs"] == 2);
    CHECK(j["protocol"]["inner_folds"].get<std::string>().find("the other capture alone") != std::string::npos);
    REQUIRE(j["results"].size() == 8);
    for (const auto& row : j["results"]) {
      REQUIRE(row["rmse_mm_nested_per_input"].size() == 2);
      CHECK(row["nested_layouts"].size() == 2);
      const double na = 60, nb = 50, ea = row["rmse_mm_nested_per_input"][0]["rmse_mm"], eb = row["rmse_mm_nested_per_input"][1]["rmse_mm"];
      CHECK(double(row["rmse_mm_nested"]) == doctest::Approx(std::sqrt((na * ea * ea + nb * eb * eb) / (na + nb))));
    }
  }
}

namespace {
/// Writes `c` as CSV with its markers in the order `order` (order[j] = the marker written j-th).
void write_permuted(const std::filesystem::path& path, const optimark::Capture& c, const std::vector<optimark::Index>& order) {
  optimark::Capture p = c;
  for (std::size_t j = 0; j < order.size(); ++j) {
    p.marker_names[j] = c.marker_names[std::size_t(order[j])];
    for (optimark::Index a = 0; a < 3; ++a) p.positions.col(3 * optimark::Index(j) + a) = c.positions.col(3 * order[j] + a);
  }
  optimark::io::write_csv(path.string(), p);
}

/// `text` with every occurrence of `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}
}  // namespace

TEST_SUITE("animface") {
  TEST_CASE("the AnimFace takes with their columns permuted: by-input and --inputs pool by name, the same bytes") {
    const char* takes[] = {"CheeksMoCap.ma", "EyebrowsMoCap.ma", "JawMoCap.ma", "NoseMoCap.ma"};
    std::vector<std::string> plain, mixed, every;
    for (int t = 0; t < 4; ++t) {
      const auto path = optimark_test::shared_data(std::string("animface-mocap/") + takes[t]);
      if (path.empty()) return;
      const optimark::Capture c = optimark::io::read_capture(path.string()).capture;
      const optimark::Index m = c.markers();
      std::vector<optimark::Index> same, reverse, rotate;
      for (optimark::Index j = 0; j < m; ++j) same.push_back(j), reverse.push_back(m - 1 - j), rotate.push_back((j + 5) % m);
      const auto p = temp_path(std::string("plain_") + std::to_string(t) + ".csv");
      const auto x = temp_path(std::string("perm_") + std::to_string(t) + ".csv");
      write_permuted(p, c, same);
      write_permuted(x, c, t % 2 ? reverse : rotate);
      plain.push_back(p.string());
      mixed.push_back(t == 0 ? p.string() : x.string());
      every.push_back(x.string());
    }
    const auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& f : v) s += (s.empty() ? "" : ",") + q(f);
      return s;
    };
    const auto names_as_plain = [&](std::string text) {  // input names aside
      for (int t = 1; t < 4; ++t)  // the paths, and the file names of the credit line
        text = replaced(text, std::filesystem::path(every[std::size_t(t)]).filename().string(),
                        std::filesystem::path(plain[std::size_t(t)]).filename().string());
      return text;
    };
    const std::string options = " --folds by-input --stabilize auto --regions-by-prefix --stride 5 --counts 6,10 "
                                "--methods seed,farthest,qr,variance,optimized --json ";
    const auto e0 = temp_path("perm_plain.json"), e1 = temp_path("perm_mixed.json"), e2 = temp_path("perm_every.json");
    for (const auto& [inputs, out] : {std::pair{list(plain), e0}, std::pair{list(mixed), e1}, std::pair{list(every), e2}}) {
      const auto r = run_cli("evaluate --quiet --inputs " + inputs + options + q(out));
      INFO(r.output);
      REQUIRE(r.exit_code == 0);
    }
    // The first capture as it was: byte for byte the unpermuted run's.
    CHECK(names_as_plain(read_text(e1)) == read_text(e0));
    // Every capture permuted: the canonical order is the first's, so the same layouts (as sets
    // of names) and the same errors to rounding.
    const auto j0 = nlohmann::json::parse(read_text(e0)), j2 = nlohmann::json::parse(read_text(e2));
    REQUIRE(j0["results"].size() == j2["results"].size());
    for (std::size_t i = 0; i < j0["results"].size(); ++i) {
      const auto& r0 = j0["results"][i];
      const auto& r2 = j2["results"][i];
      CAPTURE(r0["method"]);
      CAPTURE(r0["count"]);
      CHECK(double(r2["rmse_mm_nested"]) == doctest::Approx(double(r0["rmse_mm_nested"])).epsilon(1e-9));
      auto s0 = r0["markers"].get<std::vector<std::string>>(), s2 = r2["markers"].get<std::vector<std::string>>();
      std::sort(s0.begin(), s0.end());
      std::sort(s2.begin(), s2.end());
      CHECK(s0 == s2);
    }
    // layout --inputs: the same, byte for byte with the first take as it was.
    const auto l0 = temp_path("perm_layout_plain.json"), l1 = temp_path("perm_layout_mixed.json");
    for (const auto& [inputs, out] : {std::pair{list(plain), l0}, std::pair{list(mixed), l1}}) {
      const auto r = run_cli("layout --quiet --inputs " + inputs + " --stabilize auto --regions-by-prefix --method "
                             "optimized --target-count 10 --json " + q(out));
      INFO(r.output);
      REQUIRE(r.exit_code == 0);
    }
    CHECK(names_as_plain(read_text(l1)) == read_text(l0));
  }
}
