// Bad-input catalogue through the public API: hostile or degenerate inputs, each with its
// documented outcome. Two kinds of rows:
//   * refusals: a typed exception (optimark::invalid_input; parse_error for a file, which
//     also names the file and the line or byte) with a stable id (errors.hpp);
//   * policies: a degenerate but legal input and the rule the library applies to it
//     (zero-variance rule, one marker = one cluster, target count 0 = off, ...).
// Every hostile file is built here, byte by byte or from a tiny capture written by our own
// writer and then patched; no shared file is needed. The CLI rows are
// tests/cli/cli_catalogue.cpp; the fuzz targets that found some of these are fuzz/.
//
// Already covered elsewhere and not repeated: the 18 real C3D files, truncation of five of
// them at every 512-byte block and around the data start, 2000 random corruptions of
// sgi_real.c3d, TRIAL-field 2^31 frames (tests/io/c3d.cpp); a real Maya take cut anywhere
// (tests/io/maya_ascii.cpp); CSV and TRC error lines (tests/io/csv.cpp, tests/io/trc.cpp).
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <optimark/optimark.hpp>
#include <optimark/io/c3d.hpp>
#include <optimark/io/csv.hpp>
#include <optimark/io/json.hpp>
#include <optimark/io/maya_ascii.hpp>
#include <optimark/io/obj.hpp>
#include <optimark/io/trc.hpp>
#include <optimark/rig/mesh.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "test_support.hpp"

using namespace optimark;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

/// M markers "m0".."m{M-1}" over T frames, x/y/z = f(t, m, axis), mm.
Capture make_capture(Index markers, Index frames, const std::function<double(Index, Index, int)>& f) {
  Capture c;
  for (Index m = 0; m < markers; ++m) c.marker_names.push_back("m" + std::to_string(m));
  c.positions.resize(frames, 3 * markers);
  for (Index t = 0; t < frames; ++t)
    for (Index m = 0; m < markers; ++m)
      for (int a = 0; a < 3; ++a) c.positions(t, 3 * m + a) = f(t, m, a);
  c.source = "catalogue";
  return c;
}

/// Markers moving independently enough to give several clusters.
double wavy(Index t, Index m, int a) {
  return 10.0 * double(m) + std::sin(0.37 * double(t) * double(m % 4 + 1) + double(a)) * double(1 + m % 3);
}

/// A tiny valid C3D (2 markers, 4 frames, float storage) and a way to patch its parameters.
struct C3DFixture {
  std::string bytes;
  io::C3DFile file;
  C3DFixture() {
    Capture c = make_capture(2, 4, wavy);
    bytes = io::format_c3d(c);
    file = io::parse_c3d_file(bytes, "good.c3d");
  }
  /// Byte offset of the data of parameter GROUP:NAME in `bytes`.
  std::size_t data_of(const char* group, const char* name) const {
    const io::C3DParameter* p = file.parameter(group, name);
    REQUIRE(p != nullptr);
    return p->offset + 2 + p->name.size() + 2 + 2 + p->dims.size();
  }
  std::size_t first_sample() const { return std::size_t(file.data_start_block - 1) * 512; }
};

void put_u16(std::string& b, std::size_t at, unsigned v) {
  b[at] = char(v & 0xFF);
  b[at + 1] = char((v >> 8) & 0xFF);
}
void put_f32(std::string& b, std::size_t at, float v) {
  char raw[4];
  std::memcpy(raw, &v, 4);
  for (int k = 0; k < 4; ++k) b[at + std::size_t(k)] = raw[k];
}

std::string trc_text(const std::string& keys, const std::string& values, const std::string& names,
                     const std::string& rows) {
  return "PathFileType\t4\t(X/Y/Z)\tx.trc\n" + keys + "\n" + values + "\n" + names + "\n" + rows;
}
const char* kTrcKeys = "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits";

std::string maya_text(const std::string& unit_line, const std::string& body, bool closed = true) {
  return "//Maya ASCII 2017ff05 scene\n" + unit_line + "\n" + body + (closed ? "// End of x.ma\n" : "");
}
const char* kMayaOneMarker =
    "createNode transform -n \"A\";\n"
    "createNode animCurveTL -n \"cx\";\n"
    "\tsetAttr -s 3 \".ktv[0:2]\" 0 1 0.5 2 1 3 ;\n"
    "connectAttr \"cx.o\" \"A.tx\";\n";

/// One catalogue row whose outcome is a typed refusal.
struct Refusal {
  const char* row;                // what is hostile about the input
  std::function<void()> call;     // feeds it to the public API
  const char* id;                 // the stable id the exception must carry
  bool file_error;                // parse_error (names the file) rather than invalid_input
};

/// Runs `r`; checks the exception type, id, message prefix and, for a file, its name.
void check_refusal(const Refusal& r) {
  const std::string row = r.row;
  CAPTURE(row);
  try {
    r.call();
  } catch (const parse_error& e) {
    CHECK(e.id() == r.id);
    CHECK(std::string(e.what()).rfind(std::string("[optimark.") + r.id + "] ", 0) == 0);
    CHECK(r.file_error);
    CHECK(!e.file().empty());
    CHECK(std::string(e.what()).find(e.file()) != std::string::npos);
    return;
  } catch (const invalid_input& e) {
    CHECK(e.id() == r.id);
    CHECK(std::string(e.what()).rfind(std::string("[optimark.") + r.id + "] ", 0) == 0);
    CHECK(!r.file_error);
    return;
  } catch (const std::exception& e) {
    FAIL_CHECK("row '" << row << "' threw a " << typeid(e).name() << ": " << e.what());
    return;
  }
  FAIL_CHECK("row '" << row << "' was accepted; expected " << std::string(r.id));
}

Capture parse_c3d_capture(const std::string& b) { return io::parse_c3d(b, "hostile.c3d").capture; }

}  // namespace

TEST_SUITE("hardening") {
  TEST_CASE("catalogue: hostile files and parameters are refused with a typed error naming the problem") {
    const C3DFixture fx;
    const Capture good = make_capture(4, 30, wavy);
    auto layout = [](const Capture& c, LayoutParameters p = {}) {
      return [c, p] { (void)compute_layout(c, RegionMap::single(c), p); };
    };
    auto with_params = [&](std::function<void(LayoutParameters&)> edit) {
      LayoutParameters p;
      p.stride = 1;
      edit(p);
      return layout(good, p);
    };
    auto patched = [&](std::function<void(std::string&)> edit) {
      std::string b = fx.bytes;
      edit(b);
      return [b] { (void)parse_c3d_capture(b); };
    };

    const std::vector<Refusal> rows = {
        // ---- C3D (bytes of a tiny file written by format_c3d, then patched) ----------
        {"c3d: empty file", patched([](std::string& b) { b.clear(); }), "c3d.truncated", true},
        {"c3d: only the first 511 header bytes", patched([](std::string& b) { b.resize(511); }), "c3d.truncated",
         true},
        {"c3d: wrong magic - processor byte 0 instead of 84..86",
         patched([](std::string& b) { b[512 + 3] = 0; }), "c3d.processor", true},
        {"c3d: a text file renamed .c3d ('A' = parameter block 65: past the end)",
         [] { (void)parse_c3d_capture(std::string(2048, 'A')); }, "c3d.truncated", true},
        {"c3d: parameter block number 0", patched([](std::string& b) { b[0] = 0; }), "c3d.bad_header", true},
        {"c3d: parameter section starts past the end of the file",
         patched([](std::string& b) { b[0] = char(250); }), "c3d.truncated", true},
        {"c3d: parameter record whose dimensions point past the end of the section",
         patched([&](std::string& b) {
           const std::size_t p = fx.file.parameter("POINT", "LABELS")->offset;
           const std::size_t dims = p + 2 + 6 + 2 + 1;  // len gid "LABELS" next type -> ndims
           b[dims] = char(4);
           for (int k = 1; k <= 4; ++k) b[dims + std::size_t(k)] = char(255);
         }),
         "c3d.truncated", true},
        {"c3d: header and POINT:DATA_START both past the end of the file",
         patched([&](std::string& b) {
           put_u16(b, 16, 60000);
           put_u16(b, fx.data_of("POINT", "DATA_START"), 60000);
         }),
         "c3d.data_start", true},
        {"c3d: POINT:SCALE NaN", patched([&](std::string& b) { put_f32(b, fx.data_of("POINT", "SCALE"), float(kNaN)); }),
         "c3d.bad_scale", true},
        {"c3d: POINT:SCALE 0", patched([&](std::string& b) { put_f32(b, fx.data_of("POINT", "SCALE"), 0.0f); }),
         "c3d.bad_scale", true},
        {"c3d: POINT:RATE and header rate 0",
         patched([&](std::string& b) {
           put_f32(b, fx.data_of("POINT", "RATE"), 0.0f);
           put_f32(b, 20, 0.0f);
         }),
         "c3d.bad_rate", true},
        {"c3d: POINT:UNITS 'in' (not mm cm m)",
         patched([&](std::string& b) { b.replace(fx.data_of("POINT", "UNITS"), 2, "in"); }), "c3d.units", true},
        {"c3d: 2^31 frames in a float POINT:FRAMES (header saturated)",
         [] {
           // The writer stores a float POINT:FRAMES when the count does not fit 16 bits.
           std::string b = io::format_c3d(make_capture(1, 65536, [](Index, Index, int) { return 1.0; }));
           const io::C3DFile f = io::parse_c3d_file(b, "long.c3d");
           const io::C3DParameter* p = f.parameter("POINT", "FRAMES");
           REQUIRE(p->type == 4);
           put_f32(b, p->offset + 2 + p->name.size() + 2 + 2 + p->dims.size(), 2147483648.0f);
           (void)parse_c3d_capture(b);
         },
         "c3d.too_large", true},
        {"c3d: one declared frame whose data is cut (no complete frame)",
         patched([&](std::string& b) { b.resize(fx.first_sample() + 7); }), "c3d.truncated_data", true},

        // ---- TRC ---------------------------------------------------------------------------
        {"trc: first line is not PathFileType",
         [] { (void)io::parse_trc("Frame#\tTime\tA\n1\t0\t1\t2\t3\n", "x.trc"); }, "trc.header", true},
        {"trc: cut after the header keys", [] { (void)io::parse_trc("PathFileType\t4\nDataRate\tUnits\n", "x.trc"); },
         "trc.truncated", true},
        {"trc: no Units key",
         [] { (void)io::parse_trc(trc_text("DataRate", "60", "Frame#\tTime\tA", "1\t0\t1\t2\t3\n"), "x.trc"); },
         "trc.header", true},
        {"trc: Units 'inch'",
         [] {
           (void)io::parse_trc(trc_text("DataRate\tUnits", "60\tinch", "Frame#\tTime\tA", "1\t0\t1\t2\t3\n"), "x.trc");
         },
         "trc.units", true},
        {"trc: NumMarkers says 3 - two names",
         [] {
           (void)io::parse_trc(trc_text(kTrcKeys, "60\t60\t1\t3\tmm", "Frame#\tTime\tA\t\t\tB", "1\t0\n"), "x.trc");
         },
         "trc.header", true},
        {"trc: NumFrames 2^31 - one row (no allocation of the declared size)",
         [] {
           (void)io::parse_trc(trc_text(kTrcKeys, "60\t60\t2147483648\t1\tmm", "Frame#\tTime\tA", "1\t0\t1\t2\t3\n"),
                                      "x.trc");
         },
         "trc.frames", true},
        {"trc: NumFrames -5",
         [] {
           (void)io::parse_trc(trc_text(kTrcKeys, "60\t60\t-5\t1\tmm", "Frame#\tTime\tA", "1\t0\t1\t2\t3\n"), "x.trc");
         },
         "trc.header", true},
        {"trc: duplicate marker names",
         [] {
           (void)io::parse_trc(
               trc_text(kTrcKeys, "60\t60\t1\t2\tmm", "Frame#\tTime\tA\t\t\tA", "1\t0\t1\t2\t3\t4\t5\t6\n"), "x.trc");
         },
         "trc.duplicate_name", true},
        {"trc: Inf coordinate",
         [] {
           (void)io::parse_trc(trc_text("DataRate\tUnits", "60\tmm", "Frame#\tTime\tA", "1\t0\tinf\t2\t3\n"), "x.trc");
         },
         "trc.row", true},
        {"trc: 1e306 m overflows when converted to mm",
         [] {
           (void)io::parse_trc(trc_text("DataRate\tUnits", "60\tm", "Frame#\tTime\tA", "1\t0\t1e306\t2\t3\n"), "x.trc");
         },
         "trc.row", true},
        {"trc: row longer than the marker line",
         [] {
           (void)io::parse_trc(trc_text("DataRate\tUnits", "60\tmm", "Frame#\tTime\tA", "1\t0\t1\t2\t3\t4\n"), "x.trc");
         },
         "trc.row", true},
        {"trc: DataRate NaN and no CameraRate",
         [] {
           (void)io::parse_trc(trc_text("DataRate\tUnits", "nan\tmm", "Frame#\tTime\tA", "1\t0\t1\t2\t3\n"), "x.trc");
         },
         "trc.header", true},

        // ---- wide CSV ----------------------------------------------------------------------
        {"csv: empty text", [] { (void)io::parse_csv("\n\n", "x.csv"); }, "csv.empty", true},
        {"csv: no x/y/z triple", [] { (void)io::parse_csv("frame,time,a,b\n0,0,1,2\n", "x.csv"); }, "csv.no_markers", true},
        {"csv: a column repeated", [] { (void)io::parse_csv("a_x,a_y,a_z,a_x\n1,2,3,4\n", "x.csv"); },
         "csv.duplicate_column", true},
        {"csv: a cell that is not a number", [] { (void)io::parse_csv("a_x,a_y,a_z\n1,2,abc\n", "x.csv"); },
         "csv.not_a_number", true},
        {"csv: Inf cell", [] { (void)io::parse_csv("a_x,a_y,a_z\n1,2,-inf\n", "x.csv"); }, "csv.infinite", true},
        {"csv: 1e400 cell (overflows a double)", [] { (void)io::parse_csv("a_x,a_y,a_z\n1,2,1e400\n", "x.csv"); },
         "csv.not_a_number", true},
        {"csv: time does not increase", [] { (void)io::parse_csv("time,a_x,a_y,a_z\n0,1,2,3\n0,1,2,3\n", "x.csv"); },
         "csv.time_not_increasing", true},
        {"csv: time step 1e-320 s gives an infinite frame rate",
         [] { (void)io::parse_csv("time,a_x,a_y,a_z\n0,1,2,3\n1e-320,1,2,3\n2e-320,1,2,3\n", "x.csv"); }, "csv.frame_rate",
         true},
        {"csv: row longer than the header", [] { (void)io::parse_csv("a_x,a_y,a_z\n1,2,3,4\n", "x.csv"); },
         "csv.too_many_cells", true},

        // ---- Maya ASCII --------------------------------------------------------------------
        {"maya: no closing '// End of' comment (a cut file)",
         [] { (void)io::parse_maya_ascii(maya_text("currentUnit -l cm -t film;", kMayaOneMarker, false), "x.ma"); },
         "maya.truncated", true},
        {"maya: linear unit 'furlong'",
         [] { (void)io::parse_maya_ascii(maya_text("currentUnit -l furlong -t film;", kMayaOneMarker), "x.ma"); },
         "maya.unit", true},
        {"maya: time unit 1e308fps gives an infinite frame rate",
         [] { (void)io::parse_maya_ascii(maya_text("currentUnit -l cm -t 1e308fps;", kMayaOneMarker), "x.ma"); },
         "maya.bad_times", true},
        {"maya: key count 2^31",
         [] {
           (void)io::parse_maya_ascii(
               maya_text("currentUnit -l cm -t film;",
                         "createNode transform -n \"A\";\ncreateNode animCurveTL -n \"cx\";\n"
                         "\tsetAttr -s 2147483648 \".ktv[0:1]\" 0 1 1 2 ;\nconnectAttr \"cx.o\" \"A.tx\";\n"),
               "x.ma");
         },
         "maya.too_large", true},
        {"maya: a stray key far away (grid over 64 x the key count)",
         [] {
           (void)io::parse_maya_ascii(
               maya_text("currentUnit -l cm -t film;",
                         "createNode transform -n \"A\";\ncreateNode animCurveTL -n \"cx\";\n"
                         "\tsetAttr -s 3 \".ktv[0:2]\" 0 1 1 2 100000 3 ;\nconnectAttr \"cx.o\" \"A.tx\";\n"),
               "x.ma");
         },
         "maya.bad_times", true},
        {"maya: 1e308 m overflows when converted to mm",
         [] {
           (void)io::parse_maya_ascii(
               maya_text("currentUnit -l m -t film;",
                         "createNode transform -n \"A\";\ncreateNode animCurveTL -n \"cx\";\n"
                         "\tsetAttr -s 2 \".ktv[0:1]\" 0 1e308 1 2 ;\nconnectAttr \"cx.o\" \"A.tx\";\n"),
               "x.ma");
         },
         "maya.bad_number", true},
        {"maya: no animated transform",
         [] { (void)io::parse_maya_ascii(maya_text("currentUnit -l cm -t film;", "createNode transform -n \"A\";\n"), "x.ma"); },
         "maya.no_markers", true},

        // ---- regions JSON ------------------------------------------------------------------
        {"regions: not JSON", [] { (void)io::parse_regions_json("{\"regions\": {", "r.json"); }, "json.syntax", true},
        {"regions: duplicate key", [] { (void)io::parse_regions_json(R"({"regions": {"a": ["x"], "a": ["y"]}})", "r.json"); },
         "json.duplicate_key", true},
        {"regions: a number beyond double (1e400)",
         [] { (void)io::parse_regions_json(R"({"regions": {"a": ["m0"]}, "v": 1e400})", "r.json"); }, "json.number", true},
        {"regions: a marker name that is not a string", [] { (void)io::parse_regions_json(R"({"regions": {"a": [1]}})", "r.json"); },
         "regions.shape", true},
        {"regions: a region listing an unknown marker",
         [good] {
           (void)compute_layout(good, io::parse_regions_json(R"({"regions": {"a": ["m0", "nobody"]}})", "r.json"));
         },
         "regions.unknown_marker", false},
        {"regions: a marker in two regions",
         [good] {
           (void)compute_layout(good, io::parse_regions_json(R"({"regions": {"a": ["m0", "m1"], "b": ["m1"]}})", "r.json"));
         },
         "regions.duplicate_marker", false},
        {"regions: an empty region",
         [good] { (void)compute_layout(good, io::parse_regions_json(R"({"regions": {"a": ["m0"], "b": []}})", "r.json")); },
         "regions.empty_region", false},

        // ---- OBJ ---------------------------------------------------------------------------
        {"obj: no vertex at all", [] { (void)io::parse_obj("# nothing\nf 1 2 3\n", "m.obj"); }, "obj.index", true},
        {"obj: only comments", [] { (void)io::parse_obj("# nothing\n", "m.obj"); }, "obj.empty", true},
        {"obj: face index 0", [] { (void)io::parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "m.obj"); }, "obj.index", true},
        {"obj: face index past the vertices", [] { (void)io::parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "m.obj"); },
         "obj.index", true},
        {"obj: NaN vertex", [] { (void)io::parse_obj("v nan 0 0\n", "m.obj"); }, "obj.number", true},
        {"obj: index 2^63 overflows", [] { (void)io::parse_obj("v 0 0 0\nf 1 1 9223372036854775808\n", "m.obj"); },
         "obj.index", true},

        // ---- captures and parameters through compute_layout --------------------------------
        {"capture: every sample missing (all NaN)", layout(make_capture(3, 20, [](Index, Index, int) { return kNaN; })),
         "region.too_few_frames", false},
        {"capture: an infinite coordinate",
         layout(make_capture(3, 20, [](Index t, Index m, int a) { return t == 7 && m == 1 ? kInf : wavy(t, m, a); })),
         "capture.infinite", false},
        {"capture: one frame", layout(make_capture(3, 1, wavy)), "region.too_few_frames", false},
        {"capture: stride larger than the capture", layout(good, [] { LayoutParameters p; p.stride = 1000; return p; }()),
         "region.too_few_frames", false},
        {"capture: duplicate marker names",
         [good] {
           Capture c = good;
           c.marker_names[2] = c.marker_names[0];
           (void)compute_layout(c, RegionMap::single(c));
         },
         "capture.duplicate_name", false},
        {"capture: an empty marker name",
         [good] {
           Capture c = good;
           c.marker_names[1].clear();
           (void)compute_layout(c, RegionMap::single(c));
         },
         "capture.empty_name", false},
        {"capture: positions not [T, 3*M]",
         [good] {
           Capture c = good;
           c.positions.conservativeResize(Eigen::NoChange, c.positions.cols() - 1);
           (void)compute_layout(c, RegionMap::single(c));
         },
         "capture.size", false},
        {"capture: frame rate NaN",
         [good] {
           Capture c = good;
           c.frame_rate = kNaN;
           (void)compute_layout(c, RegionMap::single(c));
         },
         "capture.frame_rate", false},
        {"parameters: refinement 0", with_params([](LayoutParameters& p) { p.refinement = 0; }), "parameters.refinement", false},
        {"parameters: refinement -1", with_params([](LayoutParameters& p) { p.refinement = -1; }), "parameters.refinement",
         false},
        {"parameters: refinement NaN", with_params([](LayoutParameters& p) { p.refinement = kNaN; }), "parameters.refinement",
         false},
        {"parameters: refinement Inf", with_params([](LayoutParameters& p) { p.refinement = kInf; }), "parameters.refinement",
         false},
        {"parameters: stride 0", with_params([](LayoutParameters& p) { p.stride = 0; }), "parameters.stride", false},
        {"parameters: stride -3", with_params([](LayoutParameters& p) { p.stride = -3; }), "parameters.stride", false},
        {"parameters: target count -1", with_params([](LayoutParameters& p) { p.target_count = -1; }),
         "parameters.target_count", false},
        {"parameters: target count above the marker count", with_params([](LayoutParameters& p) { p.target_count = 5; }),
         "parameters.target_count", false},
        {"parameters: matrix-free threshold -1", with_params([](LayoutParameters& p) { p.matrix_free_threshold = -1; }),
         "parameters.matrix_free_threshold", false},
        {"parameters: a metric without axis weights (rv) above the matrix-free threshold",
         [good] {
           LayoutParameters p;
           p.stride = 1;
           p.matrix_free_threshold = 1;
           (void)LayoutOptimizer<double, RvCoefficient>(p).run(good, RegionMap::single(good));
         },
         "parameters.matrix_free_metric", false},
    };
    CHECK(rows.size() >= 40);
    for (const Refusal& r : rows) check_refusal(r);
    MESSAGE("catalogue refusal rows: " << rows.size());
  }

  TEST_CASE("catalogue: a small C3D cut at every byte is refused or keeps its complete frames") {
    // Extends tests/io/c3d.cpp (five real files at every 512-byte block) to every byte of a
    // hand-sized file: header, parameter section, data.
    const C3DFixture fx;
    const std::size_t bpf = std::size_t(fx.file.point_count) * 4 * 4;
    for (std::size_t cut = 0; cut < fx.bytes.size(); ++cut) {
      CAPTURE(cut);
      const std::string part = fx.bytes.substr(0, cut);
      if (cut >= fx.first_sample() + bpf) {
        const io::C3DFile f = io::parse_c3d_file(part, "cut.c3d");
        CHECK(f.frames() == Index(std::min<std::size_t>(4, (cut - fx.first_sample()) / bpf)));
        CHECK(f.truncated == (f.frames() < 4));
      } else {
        CHECK_THROWS_AS((void)io::parse_c3d_file(part, "cut.c3d"), parse_error);
      }
    }
  }

  TEST_CASE("catalogue: mixed POINT:UNITS strings are refused") {
    // The writer stores one unit; a hand-built two-string POINT:UNITS ("mm", "cm") is what a
    // hostile or broken exporter gives.
    // The writer stores one unit. A hostile exporter's two-string POINT:UNITS ("mm", "cm") is
    // made from the LABELS record (dims = (width 2, count 2) for "m0", "m1"): rename the real
    // UNITS record UNITZ, rename LABELS to UNITS (the blank is trimmed), put "mmcm" in it.
    const C3DFixture fx;
    const io::C3DParameter* p = fx.file.parameter("POINT", "UNITS");
    std::string b = fx.bytes;
    const io::C3DParameter* labels = fx.file.parameter("POINT", "LABELS");
    REQUIRE(labels->dims.size() == 2);
    b.replace(p->offset + 2, 5, "UNITZ");
    b.replace(labels->offset + 2, 6, "UNITS ");  // trailing blank is trimmed
    const std::size_t data = labels->offset + 2 + 6 + 2 + 2 + 2;
    b.replace(data, 4, "mmcm");
    CHECK_THROWS_WITH_AS((void)io::parse_c3d_file(b, "units.c3d"), doctest::Contains("c3d.units"), parse_error);
  }

  TEST_CASE("catalogue: labels with odd bytes - duplicates - blanks become unique capture names") {
    // Policy (C3DFile::to_capture): an empty label becomes POINT<k>, a repeated one <label>#2;
    // other bytes (NUL inside, 0xFF, tab) are kept as they are.
    Capture c = make_capture(4, 3, wavy);
    c.marker_names = {std::string("a\0b", 3), "\xff\xfe", "x\ty", "m3"};
    std::string b = io::format_c3d(c);
    const io::C3DFile f = io::parse_c3d_file(b, "odd.c3d");
    Capture back = f.to_capture();
    CHECK(back.marker_names == c.marker_names);
    CHECK_NOTHROW(validate_capture(back));
    // Make labels 2 and 3 equal to label 0 and label 1 blank, in the bytes.
    const io::C3DParameter* labels = f.parameter("POINT", "LABELS");
    const std::size_t w = std::size_t(labels->dims[0]);
    const std::size_t data = labels->offset + 2 + labels->name.size() + 2 + 2 + labels->dims.size();
    b.replace(data + w, w, std::string(w, ' '));
    b.replace(data + 2 * w, w, b.substr(data, w));
    b.replace(data + 3 * w, w, b.substr(data, w));
    back = io::parse_c3d(b, "odd.c3d").capture;
    CHECK(back.marker_names ==
          std::vector<std::string>{std::string("a\0b", 3), "POINT2", std::string("a\0b#2", 5), std::string("a\0b#3", 5)});
    CHECK_NOTHROW(validate_capture(back));
    // A label the TRC writer cannot put in a tab-separated file is refused, not mangled.
    CHECK_THROWS_WITH_AS((void)io::format_trc(c), doctest::Contains("trc.write.name"), invalid_input);
    // The CSV writer quotes it and reads it back.
    const Capture csv = io::parse_csv(io::format_csv(c), "odd.csv").capture;
    CHECK(csv.marker_names == c.marker_names);
  }

  TEST_CASE("catalogue: NaN or Inf coordinates in a C3D: missing sample - or refused with its byte") {
    const C3DFixture fx;
    std::string b = fx.bytes;
    put_f32(b, fx.first_sample() + 4, float(kNaN));  // frame 0, marker 0, y (its 4th word is valid)
    const Capture c = io::parse_c3d(b, "nan.c3d").capture;
    CHECK_FALSE(c.present(0, 0));
    CHECK(c.positions.block<1, 3>(0, 0).array().isNaN().all());  // all three, never a finite x
    CHECK(c.residuals(0, 0) == -1);
    CHECK(c.present(1, 0));
    // An infinite coordinate of a valid sample: parse_error c3d.infinite at its byte.
    put_f32(b, fx.first_sample() + 16, float(kInf));  // frame 0, marker 1, x
    try {
      (void)io::parse_c3d(b, "inf.c3d");
      FAIL("an infinite coordinate was accepted");
    } catch (const parse_error& e) {
      CHECK(e.id() == "c3d.infinite");
      CHECK(e.location() == "byte " + std::to_string(fx.first_sample() + 16));
    }
    // The same bytes in an invalid sample (4th word -1) are ignored: the sample is missing.
    put_f32(b, fx.first_sample() + 28, -1.0f);
    CHECK_FALSE(io::parse_c3d(b, "inf.c3d").capture.present(0, 1));
  }

  TEST_CASE("catalogue: policies for degenerate but legal captures") {
    LayoutParameters every;
    every.stride = 1;

    SUBCASE("a constant marker: zero-variance rule - correlation 0 - a cluster of its own") {
      Capture c = make_capture(4, 40, wavy);
      for (Index t = 0; t < c.frames(); ++t) c.positions.block<1, 3>(t, 6) << 5, 6, 7;  // marker 2
      const LayoutResult r = compute_layout(c, RegionMap::single(c), every);
      const auto& clustering = r.regions[0].clustering;
      const Index k = clustering.assignment[2];
      REQUIRE(k >= 0);
      CHECK(clustering.clusters[std::size_t(k)].members == std::vector<Index>{2});
      CHECK(r.regions[0].displacement(2) == 0);
      // The similarity row itself: 0 with every other marker (sum of three axes).
      const ResolvedRegions rr = resolve_regions(c, RegionMap::single(c));
      const auto s = sample_region<double>(c, rr.regions[0], 1);
      const Matrix<double> R = correlation(s);
      for (Index j = 0; j < 4; ++j) CHECK(R(2, j) == (j == 2 ? 3.0 : 0.0));
    }
    SUBCASE("every marker constant: all correlations 0 - one cluster - finite threshold") {
      const Capture c = make_capture(3, 10, [](Index, Index m, int a) { return double(m * 3 + a); });
      const LayoutResult r = compute_layout(c, RegionMap::single(c), every);
      CHECK(r.regions[0].mean_correlation == 0);
      CHECK(r.regions[0].threshold == 0);
      CHECK(std::isfinite(r.regions[0].threshold));
      CHECK(r.layout.size() >= 1);
    }
    SUBCASE("one marker: one cluster - mean correlation 0") {
      const Capture c = make_capture(1, 12, wavy);
      const LayoutResult r = compute_layout(c, RegionMap::single(c), every);
      REQUIRE(r.regions.size() == 1);
      CHECK(r.regions[0].clustering.clusters.size() == 1);
      CHECK(r.regions[0].mean_correlation == 0);
      CHECK(r.layout.size() == 1);
      CHECK(r.layout[0].name == "m0");
    }
    SUBCASE("two frames (the minimum): a layout") {
      const Capture c = make_capture(3, 2, wavy);
      CHECK(compute_layout(c, RegionMap::single(c), every).layout.size() >= 1);
    }
    SUBCASE("target count 0 is off: the same layout as the refinement path") {
      const Capture c = make_capture(8, 50, wavy);
      LayoutParameters p = every;
      p.refinement = 1.3;
      const LayoutResult a = compute_layout(c, RegionMap::single(c), p);
      p.target_count = 0;
      const LayoutResult b = compute_layout(c, RegionMap::single(c), p);
      CHECK(a.layout.size() == b.layout.size());
      CHECK(b.refinement == 1.3);
      CHECK(b.target.requested == 0);
      for (std::size_t k = 0; k < a.layout.size(); ++k) CHECK(a.layout[k].name == b.layout[k].name);
    }
    SUBCASE("target count equal to the marker count is reachable") {
      const Capture c = make_capture(6, 50, wavy);
      LayoutParameters p = every;
      p.target_count = 6;
      const LayoutResult r = compute_layout(c, RegionMap::single(c), p);
      CHECK(r.target.requested == 6);
      CHECK(r.target.achieved == 6);
      CHECK(r.target.exact);
    }
    SUBCASE("missing samples: frames with any missing marker are dropped (listwise deletion)") {
      Capture c = make_capture(3, 20, wavy);
      for (Index t = 0; t < 20; t += 2) c.positions.block<1, 3>(t, 3).setConstant(kNaN);
      const LayoutResult r = compute_layout(c, RegionMap::single(c), every);
      CHECK(r.regions[0].frames_used == 10);
      CHECK(r.regions[0].rest_frame == 1);
    }
    SUBCASE("a marker listed in no region is reported as excluded") {
      const Capture c = make_capture(3, 20, wavy);
      RegionMap map;
      map.regions.push_back(Region{"r", {"m0", "m2"}});
      const LayoutResult r = compute_layout(c, map, every);
      CHECK(r.excluded == std::vector<std::string>{"m1"});
    }
    SUBCASE("mismatched units: the same motion in m (TRC) - cm (C3D) - mm (CSV) reads the same in mm") {
      const Capture mm = make_capture(2, 5, wavy);
      io::TrcWriteOptions in_m;
      in_m.units = "m";
      const Capture from_trc = io::parse_trc(io::format_trc(mm, "x.trc", in_m), "x.trc").capture;
      io::C3DWriteOptions in_cm;
      in_cm.units = "cm";
      const Capture from_c3d = io::parse_c3d(io::format_c3d(mm, in_cm), "x.c3d").capture;
      const Capture from_csv = io::parse_csv(io::format_csv(mm), "x.csv").capture;
      CHECK(from_trc.positions.isApprox(mm.positions, 1e-12));
      CHECK(from_c3d.positions.isApprox(mm.positions, 1e-6));  // float storage
      CHECK(from_csv.positions == mm.positions);
    }
  }

  TEST_CASE("catalogue: an OBJ mesh with no faces is a vertex cloud") {
    // Policy: faces are optional (influence weights are per vertex); validate_mesh accepts it
    // and triangulate gives no triangle.
    const Mesh m = io::parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "cloud.obj");
    CHECK(m.vertex_count() == 3);
    CHECK(m.faces.empty());
    CHECK_NOTHROW(validate_mesh(m));
    CHECK(triangulate(m).rows() == 0);
  }

  TEST_CASE("catalogue: coordinates of 1e200 mm are refused before they overflow the covariance") {
    // Squares of 1e200 overflow (1e400 = inf) and would turn into NaN correlations;
    // validate_capture refuses anything beyond +-1e12 mm (types.hpp, max_coordinate_mm).
    const Capture c = make_capture(3, 6, [](Index t, Index m, int a) { return 1e200 * (double(t) * (a + 1) + double(m)); });
    LayoutParameters p;
    p.stride = 1;
    CHECK_THROWS_WITH_AS(compute_layout(c, RegionMap::single(c), p),
                         doctest::Contains("[optimark.capture.out_of_range]"), invalid_input);
    // Just inside the limit, the layout is finite.
    const Capture big = make_capture(3, 6, [](Index t, Index m, int a) { return 1e11 + 10.0 * (double(t) * (a + 1) + double(m * m)); });
    const LayoutResult r = compute_layout(big, RegionMap::single(big), p);
    CHECK(std::isfinite(r.regions[0].mean_correlation));
  }

}
