// The tool at dense-capture scale: --min-spacing (checked from the JSON's rest positions),
// memory refused with its id (exit 2, never an internal error), frame space chosen by size,
// synth --kind and the seed method's target-count bisection on what it writes, and --version.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>
#include <optimark/io/csv.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>
#include <optimark/synth/face_4d.hpp>
#include <optimark/io/capture_file.hpp>

#include "test_support.hpp"

using optimark_test::read_text;
using optimark_test::run_cli;
using optimark_test::expect_error;
using optimark_test::q;
using optimark_test::temp_path;

namespace {
/// The smallest rest distance between two layout markers of a layout JSON (mm).
double closest_pair(const nlohmann::json& layout) {
  std::vector<std::array<double, 3>> p;
  for (const auto& m : layout["layout"])
    p.push_back({m["position"][0].get<double>(), m["position"][1].get<double>(), m["position"][2].get<double>()});
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      best = std::min(best, std::hypot(p[i][0] - p[j][0], p[i][1] - p[j][1], p[i][2] - p[j][2]));
  return best;
}
constexpr bool asan = optimark_test::under_asan;
}  // namespace

TEST_SUITE("cli") {
  TEST_CASE("--version prints the version") {
    const auto r = run_cli("--version");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(r.output.find("optimark 0.") != std::string::npos);
  }

  TEST_CASE("layout --min-spacing: every chosen pair at least that far apart at rest - refusals name the reason") {
    const auto plain = temp_path("spacing_plain.json"), spaced = temp_path("spacing_12.json");
    const auto r0 = run_cli("layout --quiet --method variance --target-count 12 --stride 25 --json " + q(plain));
    INFO(r0.output);
    REQUIRE(r0.exit_code == 0);
    const auto r1 =
        run_cli("layout --quiet --method variance --target-count 12 --stride 25 --min-spacing 18 --json " + q(spaced));
    INFO(r1.output);
    REQUIRE(r1.exit_code == 0);
    const auto a = nlohmann::json::parse(read_text(plain)), b = nlohmann::json::parse(read_text(spaced));
    CHECK(a["parameters"].count("min_spacing_mm") == 0);
    CHECK(b["parameters"]["min_spacing_mm"] == 18.0);
    CHECK(b["layout"].size() == 12);
    CHECK(closest_pair(a) < 18.0);  // without the spacing the layout has a closer pair: the option binds
    CHECK(closest_pair(b) >= 18.0);
    // optimized honours it through its candidate variance.
    const auto opt = temp_path("spacing_opt.json");
    const auto r2 = run_cli("layout --quiet --method optimized --target-count 8 --stride 25 --min-spacing 18 --json " + q(opt));
    INFO(r2.output);
    REQUIRE(r2.exit_code == 0);
    CHECK(closest_pair(nlohmann::json::parse(read_text(opt))) >= 18.0);
    // Two fixed markers closer than the spacing (the built-in capture's two closest markers).
    const optimark::SynthCapture s = optimark::synthesize_face();
    double d = std::numeric_limits<double>::infinity();
    std::string m1, m2;
    for (optimark::Index i = 0; i < s.capture.markers(); ++i)
      for (optimark::Index j = 0; j < i; ++j) {
        const double dij = (s.capture.positions.block<1, 3>(0, 3 * i) - s.capture.positions.block<1, 3>(0, 3 * j)).norm();
        if (dij < d) {
          d = dij;
          m1 = s.capture.marker_names[std::size_t(i)];
          m2 = s.capture.marker_names[std::size_t(j)];
        }
      }
    expect_error(run_cli("layout --quiet --method variance --target-count 6 --stride 25 --fixed " + m1 + "," + m2 +
                         " --min-spacing " + std::to_string(d * 2 + 1)),
                 "[optimark.select.min_spacing]");
    // K markers cannot fit at that spacing on a face of about 150 mm.
    expect_error(run_cli("layout --quiet --method variance --target-count 40 --stride 25 --min-spacing 200"),
                 "[optimark.select.min_spacing]");
    // Methods that do not honour constraints are refused it, and so is the seed method.
    expect_error(run_cli("layout --quiet --method qr --target-count 6 --stride 25 --min-spacing 10"),
                 "[optimark.select.unsupported]");
    expect_error(run_cli("layout --quiet --min-spacing 10"), "[optimark.cli.method_options]");
    expect_error(run_cli("layout --quiet --method variance --target-count 6 --min-spacing -1"), "[optimark.cli.min_spacing]");
  }

  TEST_CASE("evaluate --min-spacing: the honouring rows record it and keep it - plain and nested") {
    const auto out = temp_path("spacing_eval.json");
    const auto r = run_cli("evaluate --quiet --stride 25 --counts 6,10 --methods qr,variance,optimized --nested "
                           "--min-spacing 15 --json " + q(out));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(read_text(out));
    const optimark::SynthCapture s = optimark::synthesize_face();
    const auto rest = [&](const std::string& name) {
      for (optimark::Index i = 0; i < s.capture.markers(); ++i)
        if (s.capture.marker_names[std::size_t(i)] == name) return Eigen::Vector3d(s.capture.positions.block<1, 3>(0, 3 * i).transpose());
      FAIL("unknown marker " << name);
      return Eigen::Vector3d();
    };
    const auto closest = [&](const nlohmann::json& names) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t a = 0; a < names.size(); ++a)
        for (std::size_t b = 0; b < a; ++b)
          best = std::min(best, (rest(names[a].get<std::string>()) - rest(names[b].get<std::string>())).norm());
      return best;
    };
    int honouring = 0;
    for (const auto& row : j["results"]) {
      if (row["method"] == "qr") {
        CHECK(row.count("min_spacing_mm") == 0);
        continue;
      }
      ++honouring;
      CHECK(row["min_spacing_mm"] == 15.0);
      CHECK(closest(row["markers"]) >= 15.0);
      for (const auto& l : row["nested_layouts"]) CHECK(closest(l) >= 15.0);
    }
    CHECK(honouring == 4);
    for (const auto& rec : j["recommended"]) CHECK(rec["method"] != "qr");  // among the honouring methods
    expect_error(run_cli("evaluate --quiet --stride 25 --counts 6 --methods qr --min-spacing 15"),
                 "[optimark.cli.constraints]");
  }

  TEST_CASE("memory: a request past an address-space limit exits 2 with the memory id - not an internal error") {
    if (asan) {
      MESSAGE("SKIPPED: the sanitizer runtime reserves terabytes of address space, so ulimit -v cannot be tested under it");
      return;
    }
    // 2,000 markers x 40 frames: dense (at most dense_marker_limit = 2048 markers), where greedy's
    // per-block Grams need 6 x [6000, 6000] doubles (1.7 GB). 2,500 markers (a 2.4 MB CSV): the
    // seed method's region matrices [2500, 2500] fit, its layout of every marker does not.
    const auto dense_csv = temp_path("memory_2000.csv"), csv = temp_path("memory_2500.csv");
    optimark::io::write_csv(dense_csv.string(), optimark::synthesize_dense(2000, 40, 3));
    optimark::io::write_csv(csv.string(), optimark::synthesize_dense(2500, 40, 3));
    const std::string cli = std::string("'") + OPTIMARK_CLI + "'";
    const auto limited = [&](long kb, const std::string& args) {  // the tool under ulimit -v kb
      const auto out = temp_path("memory_out.txt");
      const std::string cmd = "sh -c \"ulimit -v " + std::to_string(kb) + "; " + cli + " " + args + "\" > '" +
                              out.string() + "' 2>&1";
      const int status = std::system(cmd.c_str());
      optimark_test::CliResult r;
      r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      r.output = read_text(out);
      return r;
    };
    // The estimate refuses before any allocation (the greedy's Grams, above the limit).
    expect_error(limited(1500000, "evaluate --quiet --input " + q(dense_csv) + " --stride 1 --counts 10 --methods greedy"),
                 "[optimark.memory.too_large]");
    // An allocation no estimate guards (the dense similarity of a layout of every marker in one
    // region, under a tighter limit) is std::bad_alloc: reported with the same id, exit 2.
    expect_error(limited(250000, "layout --quiet --input " + q(csv) + " --stride 1 --target-count 30"),
                 "[optimark.memory.too_large]");
  }

  TEST_CASE("the allocator's tuning changes no byte: evaluate's JSON under glibc's defaults is the same - both forms") {
    // optimark/allocator.hpp: the tool raises glibc's mmap and trim thresholds unless the user
    // set the allocator; MALLOC_TOP_PAD_ at its default value (128 KiB) is such a setting, so
    // that run keeps glibc's defaults. Frame space (2,600 markers) and the dense built-in capture.
    if (asan) {
      MESSAGE("SKIPPED: the sanitizers' allocator replaces glibc's, whose settings are then not used");
      return;
    }
    const auto csv = temp_path("alloc_2600.csv");
    optimark::io::write_csv(csv.string(), optimark::synthesize_dense(2600, 30, 5));
    const std::string cli = std::string("'") + OPTIMARK_CLI + "'";
    for (const std::string& input : {"--input " + q(csv) + " --stride 1", std::string("--stride 10")}) {
      CAPTURE(input);
      const auto tuned = temp_path("alloc_tuned.json"), plain = temp_path("alloc_plain.json");
      const std::string args = " evaluate --quiet " + input + " --counts 6,10 --methods qr,variance,optimized --nested --json ";
      REQUIRE(std::system((cli + args + q(tuned)).c_str()) == 0);
      REQUIRE(std::system(("MALLOC_TOP_PAD_=131072 " + cli + args + q(plain)).c_str()) == 0);
      const std::string a = read_text(tuned), b = read_text(plain);
      CHECK(a.size() > 1000);
      CHECK(a == b);
    }
  }

  TEST_CASE("evaluate on a capture above the dense limit runs in frame space: six methods nested") {
    // 2,600 markers x 30 frames: above dense_marker_limit (2048) with N < 3M, so frame space.
    const auto csv = temp_path("frame_2600.csv"), out = temp_path("frame_2600.json");
    optimark::io::write_csv(csv.string(), optimark::synthesize_dense(2600, 30, 5));
    const auto r = run_cli("evaluate --quiet --input " + q(csv) + " --stride 1 --counts 8 --methods "
                           "random,farthest,kmedoids,qr,variance,optimized --nested --draws 2 --json " + q(out));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(read_text(out));
    CHECK(j["results"].size() == 6);
    for (const auto& row : j["results"]) {
      CHECK(row["markers"].size() == 8);
      CHECK(row["rmse_mm_nested"].get<double>() > 0);
    }
  }
}

TEST_SUITE("cli") {
  TEST_CASE("evaluate --nested on a 20000-marker capture completes: every method in frame space") {
    if (asan) {
      MESSAGE("SKIPPED: minutes under the sanitizers; the frame-space paths are covered there by the smaller cases");
      return;
    }
    // 20,000 markers x 30 frames (a 7 MB CSV). Timings belong to bench_select; this checks that
    // the whole nested evaluation completes with sensible rows, greedy's included (in the dense
    // form each of its per-block Grams [60000, 60000] would be 28.8 GB).
    const auto csv = temp_path("frame_20000.csv"), out = temp_path("frame_20000.json");
    optimark::io::write_csv(csv.string(), optimark::synthesize_dense(20000, 30, 9));
    const auto r = run_cli("evaluate --quiet --input " + q(csv) + " --stride 1 --counts 6 --methods "
                           "seed,random,farthest,kmedoids,qr,greedy,variance,optimized --nested --draws 2 --json " + q(out));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(read_text(out));
    REQUIRE(j["results"].size() == 8);
    for (const auto& row : j["results"]) {
      CHECK(row["rmse_mm_nested"].get<double>() > 0);
      CHECK(row["rmse_mm_nested_per_block"].size() == 5);
    }
    CHECK(j["recommended"].size() == 1);
  }
}

TEST_SUITE("cli") {
  TEST_CASE("synth --kind face4d writes the generator's capture; the seed method's bisection on it reports its rows") {
    const auto csv = temp_path("face4d_4500.csv"), a = temp_path("face4d_a.json"), b = temp_path("face4d_b.json");
    const auto w = run_cli("synth --quiet --kind face4d --markers 4500 --frames 40 --seed 3 --out " + q(csv));
    INFO(w.output);
    REQUIRE(w.exit_code == 0);
    const optimark::Capture back = optimark::io::read_capture(csv.string()).capture;
    const optimark::Capture want = optimark::synthesize_4d_face(4500, 40, 3);
    CHECK(back.marker_names == want.marker_names);
    CHECK(back.positions == want.positions);  // shortest round-trip digits: the same doubles
    // 4500 markers: above the matrix-free threshold, so --target-count bisects.
    const auto r0 = run_cli("layout --input " + q(csv) + " --stride 1 --target-count 12 --json " + q(a));
    INFO(r0.output);
    REQUIRE(r0.exit_code == 0);
    CHECK(r0.output.find("search: bisection") != std::string::npos);
    const auto r1 = run_cli("layout --quiet --input " + q(csv) + " --stride 1 --target-count 12 --row-cache-mib 0 --json " + q(b));
    INFO(r1.output);
    REQUIRE(r1.exit_code == 0);
    const auto ja = nlohmann::json::parse(read_text(a)), jb = nlohmann::json::parse(read_text(b));
    CHECK(ja["target"]["search"].get<std::string>().find("bisection") != std::string::npos);
    CHECK(ja["target"]["row_cache"]["limit_bytes"] == 256 * 1048576);
    CHECK(jb["target"]["row_cache"]["limit_bytes"] == 0);
    // Nothing kept between clusterings: at most one clustering's rows at once (a count's cap,
    // 2K = 24 rows of 4500 doubles), and at least as many rows computed as with the cache.
    CHECK(jb["target"]["row_cache"]["peak_bytes"].get<double>() <= 24.0 * 4500 * 8);
    CHECK(jb["target"]["row_cache"]["rows_computed"].get<long>() >= ja["target"]["row_cache"]["rows_computed"].get<long>());
    CHECK(ja["layout"] == jb["layout"]);  // the same layout for any bound
    CHECK(ja["regions"] == jb["regions"]);
    CHECK(ja["parameters"]["refinement"] == jb["parameters"]["refinement"]);
    // Refusals.
    expect_error(run_cli("synth --kind face4d --out " + q(temp_path("x.csv"))), "cli.synth_size");
    expect_error(run_cli("synth --kind dense --markers 10 --frames 5 --regions-out " + q(temp_path("r.json")) + " --out " +
                         q(temp_path("x.csv"))),
                 "cli.synth_options");
    expect_error(run_cli("synth --markers 10 --out " + q(temp_path("x.csv"))), "cli.synth_options");
    expect_error(run_cli("layout --input " + q(csv) + " --target-count 12 --row-cache-mib -1"), "cli.row_cache");
  }
}
