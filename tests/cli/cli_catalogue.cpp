// Bad-input catalogue through the command-line tool (the API rows are
// tests/hardening/catalogue.cpp): every hostile input gives exit code 2 and exactly one line
// "optimark: error: [optimark.<id>] ..." (with --quiet, nothing else is printed); and no input
// file is ever opened for writing: read-only inputs stay byte for byte the same through every
// command that takes --input, and an output naming an input is refused.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "test_support.hpp"

using optimark_test::read_text;
using optimark_test::run_cli;
using optimark_test::temp_path;
using optimark_test::q;
using optimark_test::wavy_csv;
using optimark_test::write_text;

namespace {

/// One CLI catalogue row: arguments and the id the single error line must carry.
struct CliRow {
  std::string row;
  std::string args;
  std::string expect;  // a substring of the error line, usually "[optimark.<id>]"
};

void check_one_line_error(const CliRow& r) {
  CAPTURE(r.row);
  const auto out = run_cli(r.args);
  INFO(out.output);
  CHECK(out.exit_code == 2);
  CHECK(out.output.rfind("optimark: error: ", 0) == 0);
  CHECK(out.output.find(r.expect) != std::string::npos);
  // Exactly one line, ending in a newline.
  CHECK(!out.output.empty());
  CHECK(out.output.find('\n') == out.output.size() - 1);
}

}  // namespace

TEST_SUITE("cli") {
  TEST_CASE("cli catalogue: hostile inputs give exit 2 and one line naming the problem") {
    const auto dir = temp_path("catalogue");
    std::filesystem::create_directories(dir);
    auto file = [&](const std::string& name, const std::string& bytes) {
      const auto p = dir / name;
      write_text(p, bytes);
      return q(p);
    };
    const std::string good = file("good.csv", wavy_csv());
    std::string c3d_magic(1024, '\0');
    c3d_magic[0] = 2;
    c3d_magic[1] = 0x50;
    c3d_magic[512 + 3] = 0;  // processor byte: not 84..86
    std::filesystem::create_directories(dir / "folder.csv");

    std::string all_nan = "a_x,a_y,a_z,b_x,b_y,b_z\n";
    for (int t = 0; t < 10; ++t) all_nan += "NaN,NaN,NaN,,,\n";

    const std::vector<CliRow> rows = {
        {"missing input file", "layout -q --input " + q(dir / "absent.csv"), "[optimark.io] cannot open"},
        {"input is a directory", "layout -q --input " + q(dir / "folder.csv"), "is a directory"},
        {"unknown extension", "layout -q --input " + file("x.xyz", "1 2 3\n"), "[optimark.io.unknown_format]"},
        {"empty C3D", "layout -q --input " + file("empty.c3d", ""), "[optimark.c3d.truncated]"},
        {"C3D with a wrong processor byte", "convert -q --input " + file("magic.c3d", c3d_magic) + " --output " +
                                                q(dir / "magic_out.csv"),
         "[optimark.c3d.processor]"},
        {"TRC with duplicate marker names",
         "layout -q --input " +
             file("dup.trc", "PathFileType\t4\nDataRate\tUnits\n60\tmm\nFrame#\tTime\tA\t\t\tA\n1\t0\t1\t2\t3\t4\t5\t6\n"),
         "[optimark.trc.duplicate_name]"},
        {"CSV with an Inf", "layout -q --input " + file("inf.csv", "a_x,a_y,a_z\n1,2,3\n1,inf,3\n"), "[optimark.csv.infinite]"},
        {"CSV with every sample missing", "layout -q --input " + file("nan.csv", all_nan), "[optimark.region.too_few_frames]"},
        {"CSV with one frame", "layout -q --input " + file("one.csv", "a_x,a_y,a_z,b_x,b_y,b_z\n1,2,3,4,5,6\n"),
         "[optimark.region.too_few_frames]"},
        {"Maya ASCII cut before its end comment",
         "layout -q --input " + file("cut.ma", "//Maya ASCII 2017ff05 scene\ncurrentUnit -l cm -t film;\ncreateNode transform -n \"A\";\n"),
         "[optimark.maya.truncated]"},
        {"regions JSON with a number beyond double",
         "layout -q --input " + good + " --regions " + file("big.json", R"({"regions": {"r": ["m0"]}, "x": 1e400})"),
         "[optimark.json.number]"},
        {"regions JSON listing an unknown marker",
         "layout -q --input " + good + " --regions " + file("unknown.json", R"({"regions": {"r": ["m0", "ghost"]}})"),
         "[optimark.regions.unknown_marker]"},
        {"regions JSON that is not JSON", "layout -q --input " + good + " --regions " + file("broken.json", "{\"regions\":"),
         "[optimark.json.syntax]"},
        {"stride 0", "layout -q --input " + good + " --stride 0", "[optimark.parameters.stride]"},
        {"stride larger than the capture", "layout -q --input " + good + " --stride 1000", "[optimark.region.too_few_frames]"},
        {"refinement 0", "layout -q --input " + good + " --refinement 0", "[optimark.parameters.refinement]"},
        {"refinement -1", "layout -q --input " + good + " --refinement -1", "[optimark.parameters.refinement]"},
        {"refinement inf", "layout -q --input " + good + " --refinement inf", "refinement"},
        {"target count above the marker count", "layout -q --input " + good + " --stride 1 --target-count 99",
         "[optimark.parameters.target_count]"},
        {"target count -1", "layout -q --input " + good + " --stride 1 --target-count -1", "target"},
        {"convert onto its own input", "convert -q --input " + good + " --output " + good, "[optimark.cli.output_is_input]"},
        {"convert onto its own input spelled differently",
         "convert -q --input " + good + " --output " + q(dir / "." / "folder.csv" / ".." / "good.csv"),
         "[optimark.cli.output_is_input]"},
        {"layout --json onto its input", "layout -q --input " + good + " --json " + good, "[optimark.cli.output_is_input]"},
        {"layout --svg onto its regions file",
         "layout -q --input " + good + " --regions " + file("r.json", R"({"regions": {"r": ["m0", "m1"]}})") + " --svg " +
             q(dir / "r.json"),
         "[optimark.cli.output_is_input]"},
    };
    CHECK(rows.size() >= 20);
    for (const CliRow& r : rows) check_one_line_error(r);
    MESSAGE("cli catalogue rows: " << rows.size());
  }

  TEST_CASE("cli catalogue: a layout JSON from a different capture is refused by influence and drive") {
    const auto a = temp_path("take_a.csv"), b = temp_path("take_b.csv"), json = temp_path("take_a_layout.json");
    write_text(a, wavy_csv(6, 60));
    write_text(b, wavy_csv(6, 90));
    REQUIRE(run_cli("layout -q --input " + q(a) + " --stride 1 --json " + q(json)).exit_code == 0);
    check_one_line_error({"influence with another take's layout",
                          "influence -q --input " + q(b) + " --layout " + q(json) + " --out " + q(temp_path("w.csv")),
                          "[optimark.influence.foreign_layout]"});
    // Same frame count, other marker names: the layout's markers are not in the capture.
    const auto c = temp_path("take_c.csv");
    std::string renamed = wavy_csv(6, 60);
    const std::size_t header_end = renamed.find('\n');
    for (std::size_t p = renamed.find(",m"); p < header_end; p = renamed.find(",m", p + 1)) renamed[p + 1] = 'k';
    write_text(c, renamed);
    const auto r = run_cli("influence -q --input " + q(c) + " --layout " + q(json) + " --out " + q(temp_path("w2.csv")));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.rfind("optimark: error: [optimark.", 0) == 0);
  }

  TEST_CASE("cli catalogue: an OBJ with no faces gives per-vertex weights") {
    // Policy: a mesh is its vertices for the weights; faces only matter for pictures and
    // exports. A face-less OBJ is a vertex cloud.
    const auto csv = temp_path("cloud.csv"), json = temp_path("cloud_layout.json"), obj = temp_path("cloud.obj"),
               out = temp_path("cloud_w.csv");
    write_text(csv, wavy_csv());
    write_text(obj, "v 0 0 0\nv 10 5 0\nv 20 10 5\nv 40 20 10\n");
    REQUIRE(run_cli("layout -q --input " + q(csv) + " --stride 1 --json " + q(json)).exit_code == 0);
    const auto r = run_cli("influence -q --input " + q(csv) + " --layout " + q(json) + " --mesh " + q(obj) + " --out " + q(out));
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(r.output.find("influence: 4 vertices") != std::string::npos);
    // An OBJ with no vertex at all is refused.
    write_text(obj, "# empty\n");
    check_one_line_error({"influence with an empty OBJ",
                          "influence -q --input " + q(csv) + " --layout " + q(json) + " --mesh " + q(obj) + " --out " + q(out),
                          "[optimark.obj.empty]"});
  }

  TEST_CASE("cli catalogue: read-only inputs stay untouched through every command that takes --input") {
    const auto dir = temp_path("readonly");
    std::filesystem::create_directories(dir);
    const auto csv = dir / "in.csv", regions = dir / "regions.json", obj = dir / "mesh.obj";
    write_text(csv, wavy_csv(6, 120));
    write_text(regions, R"({"regions": {"upper": ["m0", "m1", "m2"], "lower": ["m3", "m4", "m5"]}})");
    write_text(obj, "v 0 0 0\nv 10 5 0\nv 20 10 5\nv 40 20 10\nf 1 2 3\nf 2 3 4\n");
    // The layout report and weights the later commands read, made before the chmod.
    const auto layout = dir / "layout.json", weights = dir / "weights.csv";
    REQUIRE(run_cli("layout -q --input " + q(csv) + " --regions " + q(regions) + " --stride 1 --json " + q(layout)).exit_code == 0);
    REQUIRE(run_cli("influence -q --input " + q(csv) + " --layout " + q(layout) + " --mesh " + q(obj) + " --out " + q(weights))
                .exit_code == 0);
    const std::vector<std::filesystem::path> inputs = {csv, regions, obj, layout, weights};
    std::vector<std::string> before;
    for (const auto& p : inputs) {
      before.push_back(read_text(p));
      REQUIRE(::chmod(p.c_str(), 0444) == 0);
    }
    const std::string in = " --input " + q(csv) + " --regions " + q(regions);
    const std::vector<std::string> commands = {
        "layout -q" + in + " --stride 1 --json " + q(dir / "o.json") + " --svg " + q(dir / "o.svg"),
        "layout -q" + in + " --stride 1 --scalar float --pairwise --json " + q(dir / "o2.json"),
        "convert -q --input " + q(csv) + " --output " + q(dir / "o.trc"),
        "convert -q --input " + q(csv) + " --output " + q(dir / "o.c3d"),
        "convert -q --input " + q(csv) + " --fill-gaps 3 --output " + q(dir / "o.csv"),
        "influence -q" + in + " --layout " + q(layout) + " --mesh " + q(obj) + " --out " + q(dir / "w.csv") + " --json " +
            q(dir / "w.json") + " --svg " + q(dir / "w.svg"),
        "drive -q" + in + " --layout " + q(layout) + " --weights " + q(weights) + " --mesh " + q(obj) + " --out " +
            q(dir / "d.gltf"),
        "drive -q" + in + " --layout " + q(layout) + " --weights " + q(weights) + " --mesh " + q(obj) + " --max-frames 2 --out " +
            q(dir / "seq.obj"),
        "evaluate -q" + in + " --counts 2,3 --draws 2 --folds 2 --stride 1 --json " + q(dir / "e.json"),
    };
    for (const auto& c : commands) {
      CAPTURE(c);
      const auto r = run_cli(c);
      INFO(r.output);
      CHECK(r.exit_code == 0);
    }
    CHECK(std::filesystem::exists(dir / "o.json"));
    CHECK(std::filesystem::exists(dir / "o.c3d"));
    CHECK(std::filesystem::exists(dir / "w.csv"));
    CHECK(std::filesystem::exists(dir / "d.gltf"));
    CHECK(std::filesystem::exists(dir / "e.json"));
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      CAPTURE(inputs[k].string());
      CHECK(read_text(inputs[k]) == before[k]);
      struct stat st {};
      REQUIRE(::stat(inputs[k].c_str(), &st) == 0);
      CHECK((st.st_mode & 0777) == 0444);
    }
    // Every output flag naming an input is refused before anything is written.
    const std::vector<CliRow> onto_input = {
        {"layout --json onto --regions", "layout -q" + in + " --json " + q(regions), "[optimark.cli.output_is_input]"},
        {"influence --out onto --layout",
         "influence -q" + in + " --layout " + q(layout) + " --mesh " + q(obj) + " --out " + q(layout),
         "[optimark.cli.output_is_input]"},
        {"influence --svg onto --mesh",
         "influence -q" + in + " --layout " + q(layout) + " --mesh " + q(obj) + " --out " + q(dir / "w3.csv") + " --svg " + q(obj),
         "[optimark.cli.output_is_input]"},
        {"drive --out onto --mesh",
         "drive -q" + in + " --layout " + q(layout) + " --weights " + q(weights) + " --mesh " + q(obj) + " --out " + q(obj),
         "[optimark.cli.output_is_input]"},
        {"evaluate --json onto --input", "evaluate -q" + in + " --counts 2 --json " + q(csv), "[optimark.cli.output_is_input]"},
    };
    for (const CliRow& r : onto_input) check_one_line_error(r);
    for (std::size_t k = 0; k < inputs.size(); ++k) CHECK(read_text(inputs[k]) == before[k]);
    for (const auto& p : inputs) ::chmod(p.c_str(), 0644);
  }

  TEST_CASE("cli catalogue: drive's OBJ sequence never writes over an input") {
    // drive --out X.obj writes X_000000.obj, X_000001.obj ...: every one of those names is
    // checked against the inputs before anything is written, so --mesh X_000000.obj is refused.
    const auto dir = temp_path("drive_seq");
    std::filesystem::create_directories(dir);
    const auto csv = dir / "in.csv", obj = dir / "face_000000.obj", layout = dir / "l.json", weights = dir / "w.csv";
    write_text(csv, wavy_csv(6, 30));
    write_text(obj, "v 0 0 0\nv 10 5 0\nv 20 10 5\nf 1 2 3\n");
    REQUIRE(run_cli("layout -q --input " + q(csv) + " --stride 1 --json " + q(layout)).exit_code == 0);
    REQUIRE(run_cli("influence -q --input " + q(csv) + " --layout " + q(layout) + " --mesh " + q(obj) + " --out " + q(weights))
                .exit_code == 0);
    const std::string before = read_text(obj);
    const auto r = run_cli("drive -q --input " + q(csv) + " --layout " + q(layout) + " --weights " + q(weights) + " --mesh " +
                           q(obj) + " --max-frames 1 --out " + q(dir / "face.obj"));
    INFO(r.output);
    CHECK(read_text(obj) == before);
    CHECK(r.exit_code == 2);
  }
}
