// The optimark command-line tool end to end: a small CSV through `layout`, the built-in
// capture through `synth` and back, determinism, and every error path's exit code 2.
#include <cmath>
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <optimark/io/csv.hpp>
#include <optimark/synth/dense.hpp>

#include "test_support.hpp"

using optimark_test::read_text;
using optimark_test::run_cli;
using optimark_test::temp_path;
using optimark_test::write_text;

namespace {
// The four-marker capture of tests/fixtures.hpp (hand_capture), as a CSV file:
// its layout at stride 1 and refinement 1 is derived by hand in tests/core/layout.cpp:
// clusters {a, b, c} around b, and {d}.
const char* kHandCsv =
    "frame,time,a_x,a_y,a_z,b_x,b_y,b_z,c_x,c_y,c_z,d_x,d_y,d_z\n"
    "0,0,0,5,0,0,1,0,3,1,0,0,4,0\n"
    "1,0.1,1,5,1,2,2,1,2,2,1,1,3,1\n"
    "2,0.2,2,5,2,4,3,2,1,3,2,0,2,2\n"
    "3,0.3,3,5,3,6,4,3,0,4,3,1,1,3\n";

using optimark_test::q;
}  // namespace

TEST_SUITE("cli") {
  TEST_CASE("layout on a small CSV: JSON as derived by hand - an SVG - a summary") {
    const auto csv = temp_path("hand.csv"), json = temp_path("hand.json"), svg = temp_path("hand.svg");
    write_text(csv, kHandCsv);
    const auto r = run_cli("layout --input " + q(csv) + " --stride 1 --json " + q(json) + " --svg " + q(svg));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("layout: 2 markers") != std::string::npos);
    const auto j = nlohmann::json::parse(read_text(json));
    CHECK(j["parameters"]["stride"] == 1);
    CHECK(j["input"]["frame_rate"].get<double>() == doctest::Approx(10.0));
    const auto& region = j["regions"][0];
    CHECK(region["name"] == "all");
    CHECK(region["clusters"][0]["representative"] == "b");
    CHECK(region["clusters"][0]["members"] == nlohmann::json({"a", "b", "c"}));
    CHECK(region["clusters"][1]["members"] == nlohmann::json({"d"}));
    CHECK(j["layout"].size() == 2);
    CHECK(read_text(svg).find("<svg") != std::string::npos);

    // --target-count 3 reaches 3 (at f = 1.5 the hand derivation gives b, c, d).
    const auto r3 = run_cli("layout --input " + q(csv) + " --stride 1 --target-count 3 --json " + q(json));
    REQUIRE(r3.exit_code == 0);
    const auto j3 = nlohmann::json::parse(read_text(json));
    CHECK(j3["layout"].size() == 3);
    CHECK(j3["target"]["exact"] == true);
  }

  TEST_CASE("deterministic: two runs write identical bytes") {
    const auto a = temp_path("a.json"), b = temp_path("b.json"), sa = temp_path("a.svg"), sb = temp_path("b.svg");
    REQUIRE(run_cli("layout --quiet --json " + q(a) + " --svg " + q(sa)).exit_code == 0);
    REQUIRE(run_cli("layout --quiet --json " + q(b) + " --svg " + q(sb)).exit_code == 0);
    CHECK(read_text(a) == read_text(b));
    CHECK(read_text(sa) == read_text(sb));
    CHECK(read_text(a).size() > 1000);
  }

  TEST_CASE("--threads: 1 and 2 threads write identical bytes - the JSON records kernel and threads") {
    // The JSON's parameters record the thread count itself, so that one line is the only
    // difference allowed; everything else (clusters, every printed correlation) byte for byte.
    // Both the built-in capture (141 markers) and a 600-marker synthetic file, large enough
    // that the kernel's team splits the column tiles. evaluate records no thread count: whole
    // files compared.
    const auto dense = temp_path("threads_dense.csv");
    optimark::io::write_csv(dense.string(), optimark::synthesize_dense(600, 300, 3));
    for (const std::string& input : {std::string(), " --input " + q(dense)}) {
      const auto a = temp_path("threads1.json"), b = temp_path("threads2.json");
      REQUIRE(run_cli("layout --quiet --threads 1" + input + " --json " + q(a)).exit_code == 0);
      REQUIRE(run_cli("layout --quiet --threads 2" + input + " --json " + q(b)).exit_code == 0);
      const auto ja = nlohmann::ordered_json::parse(read_text(a)), jb = nlohmann::ordered_json::parse(read_text(b));
      CHECK(ja["parameters"]["threads"] == 1);
      CHECK(jb["parameters"]["threads"] == 2);
      const std::string kernel = ja["parameters"]["kernel"].get<std::string>();
      CHECK(kernel.rfind("simd-", 0) == 0);
      CHECK(jb["parameters"]["kernel"] == kernel);
      std::string ta = read_text(a), tb = read_text(b);
      const auto drop = [](std::string& t, const std::string& line) {
        const auto at = t.find(line);
        REQUIRE(at != std::string::npos);
        t.erase(at, line.size());
      };
      drop(ta, "\"threads\": 1");
      drop(tb, "\"threads\": 2");
      CHECK(ta == tb);
    }
    const auto ea = temp_path("threads1_eval.json"), eb = temp_path("threads2_eval.json");
    const std::string eval = "evaluate --quiet --counts 6 --methods seed,farthest --stride 25 --json ";
    REQUIRE(run_cli(eval + q(ea) + " --threads 1").exit_code == 0);
    REQUIRE(run_cli(eval + q(eb) + " --threads 2").exit_code == 0);
    CHECK(read_text(ea) == read_text(eb));
    const auto bad = run_cli("layout --quiet --threads 0");
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("[optimark.cli.threads]") != std::string::npos);
  }

  TEST_CASE("the built-in capture: six regions - synth writes it and layout reads it back to the same layout") {
    const auto builtin = temp_path("builtin.json");
    const auto r = run_cli("layout --json " + q(builtin));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto jb = nlohmann::json::parse(read_text(builtin));
    REQUIRE(jb["regions"].size() == 6);
    CHECK(jb["regions"][0]["name"] == "eyebrow_forehead");
    CHECK(jb["input"]["markers"] == 141);

    const auto csv = temp_path("synth.csv"), regions = temp_path("synth_regions.json"), back = temp_path("back.json");
    REQUIRE(run_cli("synth --out " + q(csv) + " --regions-out " + q(regions)).exit_code == 0);
    const auto r2 = run_cli("layout --input " + q(csv) + " --regions " + q(regions) + " --json " + q(back));
    INFO(r2.output);
    REQUIRE(r2.exit_code == 0);
    const auto jr = nlohmann::json::parse(read_text(back));
    CHECK(jr["regions"] == jb["regions"]);
    CHECK(jr["layout"] == jb["layout"]);
  }

  TEST_CASE("bad input: one line naming the problem - exit code 2 - the input untouched") {
    const auto csv = temp_path("in.csv");
    write_text(csv, kHandCsv);
    auto expect_error = [](const optimark_test::CliResult& r, const std::string& what) {
      INFO(r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find(what) != std::string::npos);
      CHECK(r.output.find("optimark: error: ") != std::string::npos);
    };
    expect_error(run_cli("layout --quiet --input " + q(temp_path("absent.csv"))), "cannot open");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --refinement 0"), "[optimark.parameters.refinement]");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --refinement nan"), "refinement");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --stride 0"), "[optimark.parameters.stride]");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --stride 4"), "[optimark.region.too_few_frames]");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --stride 1 --target-count 9"), "exceeds the 4 markers");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --refinement 1 --target-count 2"), "excludes");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --metric bogus"), "--metric");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --stride 1 --metric rv --pairwise"),
                 "[optimark.parameters.pairwise_metric]");
    expect_error(run_cli("layout --quiet --input " + q(temp_path("x.xyz"))), "[optimark.io.unknown_format]");
    expect_error(run_cli("frobnicate"), "unknown command 'frobnicate'");

    const auto regions = temp_path("bad_regions.json");
    write_text(regions, R"({"regions": {"r": ["a", "zz"]}})");
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --regions " + q(regions)),
                 "region 'r' lists marker 'zz'");

    const std::string before = read_text(csv);
    expect_error(run_cli("layout --quiet --input " + q(csv) + " --json " + q(csv)), "refusing to overwrite");
    CHECK(read_text(csv) == before);

    write_text(csv, "a_x,a_y,a_z\n1,2,oops\n");
    expect_error(run_cli("layout --quiet --input " + q(csv)), "line 2");
  }

  TEST_CASE("excluded markers are reported") {
    const auto csv = temp_path("ex.csv"), regions = temp_path("ex_regions.json"), json = temp_path("ex.json");
    write_text(csv, kHandCsv);
    write_text(regions, R"({"regions": {"left": ["a", "b", "c"]}})");
    const auto r = run_cli("layout --input " + q(csv) + " --regions " + q(regions) + " --stride 1 --json " + q(json));
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("1 marker(s) in no region") != std::string::npos);
    CHECK(nlohmann::json::parse(read_text(json))["excluded"] == nlohmann::json({"d"}));
  }
}

TEST_SUITE("cli") {
  TEST_CASE("convert between CSV C3D and TRC keeps the trajectories") {
    const auto csv = temp_path("conv.csv"), c3d = temp_path("conv.c3d"), trc = temp_path("conv.trc"),
               back = temp_path("conv_back.csv");
    write_text(csv, kHandCsv);
    REQUIRE(run_cli("convert -q --input " + q(csv) + " --out " + q(c3d)).exit_code == 0);
    REQUIRE(run_cli("convert -q --input " + q(c3d) + " --out " + q(trc)).exit_code == 0);
    // --output is --out's alias (its former name).
    const auto r = run_cli("convert -q --input " + q(trc) + " --output " + q(back));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    // C3D stores float32: the hand values are small integers, exact in float.
    const std::string text = read_text(back);
    CHECK(text.find("a_x,a_y,a_z,b_x,b_y,b_z,c_x,c_y,c_z,d_x,d_y,d_z") != std::string::npos);
    const auto conv_json = temp_path("conv.json");
    const auto j = run_cli("layout -q --input " + q(c3d) + " --stride 1 --json " + q(conv_json));
    REQUIRE(j.exit_code == 0);
    const auto layout = nlohmann::json::parse(read_text(conv_json));
    CHECK(layout["regions"][0]["clusters"][0]["members"] == nlohmann::json({"a", "b", "c"}));
    // The RV metric on the hand capture (tests/core/correlation.cpp): a, b, c share one signal
    // (RV 1), d's RV with each is 51 / (5 sqrt 105) = 0.99542, so mu = (3 + 3 * 0.99542) / 6 =
    // 0.99771 > 0.99542: b (largest displacement, sqrt 54 mm) takes a and c, d stands alone.
    const auto rv_json = temp_path("conv_rv.json");
    REQUIRE(run_cli("layout -q --input " + q(c3d) + " --stride 1 --metric rv --json " + q(rv_json)).exit_code == 0);
    const auto rv = nlohmann::json::parse(read_text(rv_json));
    CHECK(rv["parameters"]["metric"] == "rv");
    CHECK(rv["regions"][0]["mean_correlation"].get<double>() == doctest::Approx((3 + 3 * 51 / (5 * std::sqrt(105.0))) / 6));
    REQUIRE(rv["regions"][0]["clusters"].size() == 2);
    CHECK(rv["regions"][0]["clusters"][0]["representative"] == "b");
    CHECK(rv["regions"][0]["clusters"][0]["members"] == nlohmann::json({"a", "b", "c"}));
    CHECK(rv["regions"][0]["clusters"][1]["members"] == nlohmann::json({"d"}));
    // The input is never an output.
    const std::string before = read_text(csv);
    const auto refused = run_cli("convert -q --input " + q(csv) + " --out " + q(csv));
    CHECK(refused.exit_code == 2);
    CHECK(refused.output.find("refusing to overwrite") != std::string::npos);
    CHECK(read_text(csv) == before);
    CHECK(run_cli("convert -q --input " + q(csv) + " --output " + q(temp_path("x.ma"))).exit_code == 2);
  }

  TEST_CASE("mirroring the built-in layout adds twins across the midline plane") {
    const auto json = temp_path("mirror.json");
    const auto r = run_cli("layout -q --mirror --json " + q(json));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(read_text(json));
    CHECK(j["mirror"]["plane"]["method"] == "midline");
    // The built-in midline is the plane x = 0: the normal is the x axis.
    CHECK(std::abs(j["mirror"]["plane"]["normal"][0].get<double>()) > 0.999);
    std::size_t twins = 0, originals = 0;
    for (const auto& m : j["layout"]) {
      if (!m.contains("mirror_of")) {
        ++originals;
        continue;
      }
      ++twins;
      CHECK(m["name"].get<std::string>() == m["mirror_of"].get<std::string>() + "_mirror");
      CHECK(m["position"][0].get<double>() > 0);  // the captured half has x <= 0
    }
    CHECK(twins > 0);
    CHECK(twins < originals);  // midline markers are kept once
  }

  TEST_CASE("a real take with regions by prefix and stabilisation and mirroring") {
    const auto take = optimark_test::shared_data("animface-mocap/JawMoCap.ma");
    if (take.empty()) return;
    const auto json = temp_path("jaw.json"), svg = temp_path("jaw.svg");
    const auto r = run_cli("layout --input " + q(take) + " --regions-by-prefix --stabilize auto --mirror --json " +
                           q(json) + " --svg " + q(svg));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(read_text(json));
    CHECK(j["input"]["markers"] == 41);
    CHECK(j["stabilization"]["automatic"] == true);
    CHECK(j["stabilization"]["markers"].size() >= 4);
    CHECK(j["stabilization"]["rms_residual_mm"].get<double>() < 2.0);
    CHECK(j["mirror"]["plane"]["method"] == "pairs");
    for (const auto& m : j["layout"])
      if (m.contains("mirror_of")) {
        // Twins take their real counterpart's name (Rcheek_Up <-> Lcheek_Up); a midline
        // marker that lies beyond the tolerance (ForeHead_M is 7 mm off the pairs' plane on
        // this face) has no counterpart and becomes <name>_mirror.
        const std::string a = m["name"], b = m["mirror_of"];
        const bool counterpart = a.size() == b.size() && a != b;
        CHECK((counterpart || a == b + "_mirror"));
      }
    CHECK(read_text(svg).find("mirror of") != std::string::npos);
    CHECK(read_text(svg).find("stabilisation marker") != std::string::npos);
    // Naming stable markers explicitly, and a bad name.
    CHECK(run_cli("layout -q --input " + q(take) + " --stabilize ForeHead_M,ForeHead_L,ForeHead_R,NoseTop").exit_code == 0);
    const auto bad = run_cli("layout -q --input " + q(take) + " --stabilize ForeHead_M,Nope,NoseTop");
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("stabilisation marker 'Nope'") != std::string::npos);
  }

  TEST_CASE("gap filling and pairwise correlation through the CLI") {
    const auto csv = temp_path("gappy.csv"), json = temp_path("gappy.json");
    // b misses frame 2: listwise deletion drops it; filling (1 frame) brings it back.
    write_text(csv,
               "a_x,a_y,a_z,b_x,b_y,b_z\n0,0,0,0,0,0\n1,2,0,2,1,0\n2,1,1,,,\n3,3,0,6,2,1\n4,2,2,8,5,0\n");
    REQUIRE(run_cli("layout -q --input " + q(csv) + " --stride 1 --json " + q(json)).exit_code == 0);
    CHECK(nlohmann::json::parse(read_text(json))["regions"][0]["frames_used"] == 4);
    CHECK(nlohmann::json::parse(read_text(json))["regions"][0]["frames_dropped"] == 1);
    REQUIRE(run_cli("layout -q --input " + q(csv) + " --stride 1 --fill-gaps 1 --json " + q(json)).exit_code == 0);
    auto j = nlohmann::json::parse(read_text(json));
    CHECK(j["regions"][0]["frames_used"] == 5);
    CHECK(j["regions"][0]["frames_dropped"] == 0);
    CHECK(j["regions"][0]["samples_filled"] == 1);
    CHECK(j["gap_filling"]["samples_filled"] == 1);
    CHECK(j["gap_filling"]["samples_filled_per_marker"]["b"] == 1);
    REQUIRE(run_cli("layout -q --input " + q(csv) + " --stride 1 --pairwise --json " + q(json)).exit_code == 0);
    j = nlohmann::json::parse(read_text(json));
    CHECK(j["parameters"]["gaps"] == "pairwise-complete");
    CHECK(j["regions"][0]["frames_used"] == 5);
  }
}
