// Tests of optimark/io/c3d.hpp: the 18 real files against their truth JSON, hand-built
// buffers for every processor and storage, LABELS2, analog skipping, a wrong DATA_START,
// truncations, and write -> read round trips.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <optimark/io/c3d.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <set>

#include "test_support.hpp"

using optimark::Capture;
using optimark::Index;
using optimark::parse_error;
using namespace optimark::io;

namespace {

const char* const kRealFiles[] = {
    "ART-Human_2persons_integer.c3d", "BTS.c3d", "Eb015pi.c3d", "Eb015pr.c3d", "Eb015si.c3d",
    "Eb015vr.c3d", "Gait.c3d", "Optotrak.c3d", "Qualisys.c3d", "Vicon.c3d", "Walk1.c3d",
    "Walking_Hybrid_2.c3d", "codamotion_gaitwands_20150204.c3d", "dec_int.c3d",
    "kinematics_tennis_serve.c3d", "pyCGM2_lower_limb_CGM24_Walking01.c3d", "sgi_real.c3d",
    "walking2.c3d"};

double json_num(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

bool same(double a, double b, double rel) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= rel * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

bool same_capture(const Capture& a, const Capture& b) {
  if (a.marker_names != b.marker_names || a.frame_rate != b.frame_rate) return false;
  if (a.positions.rows() != b.positions.rows() || a.positions.cols() != b.positions.cols())
    return false;
  for (Index i = 0; i < a.positions.size(); ++i) {
    const double x = a.positions.data()[i], y = b.positions.data()[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return a.residuals == b.residuals;
}

// ---- a tiny independent C3D encoder for hand-built buffers (all three processors) ----------

struct Enc {
  C3DProcessor proc = C3DProcessor::intel;
  std::string b;
  void u8(int v) { b.push_back(static_cast<char>(v & 0xFF)); }
  void i16(int v) {
    const unsigned u = static_cast<unsigned>(v) & 0xFFFF;
    if (proc == C3DProcessor::mips) { u8(int(u >> 8)); u8(int(u & 0xFF)); }
    else { u8(int(u & 0xFF)); u8(int(u >> 8)); }
  }
  // IEEE float -> the file's float format.
  void f32(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    if (proc == C3DProcessor::intel) {
      for (int k = 0; k < 4; ++k) u8(int((u >> (8 * k)) & 0xFF));
    } else if (proc == C3DProcessor::mips) {
      for (int k = 3; k >= 0; --k) u8(int((u >> (8 * k)) & 0xFF));
    } else {  // VAX F: exponent + 2, words little-endian, high word first. f must be normal or 0.
      if (f == 0) { for (int k = 0; k < 4; ++k) u8(0); return; }
      const std::uint32_t s = u >> 31, e = ((u >> 23) & 0xFF) + 2, m = u & 0x7FFFFF;
      REQUIRE(e <= 255);
      const std::uint32_t w0 = (s << 15) | (e << 7) | (m >> 16), w1 = m & 0xFFFF;
      u8(int(w0 & 0xFF)); u8(int(w0 >> 8)); u8(int(w1 & 0xFF)); u8(int(w1 >> 8));
    }
  }
  void pad() { b.resize((b.size() + 511) / 512 * 512, '\0'); }
};

struct Spec {
  C3DProcessor proc = C3DProcessor::intel;
  bool floats = false;
  float scale = 0.5f;  // sign set from `floats`
  int points = 3;
  int frames = 5;
  int first = 1;
  int analog = 0;      // channels
  int spf = 0;         // analog samples per frame
  float rate = 100;
  int labels_per_param = 255;
  int header_ds_delta = 0;  // added to the header's data start
  int param_ds_delta = 0;   // added to POINT:DATA_START
  bool groups_last = false; // write the group records after their parameters
  std::string units = "mm";
};

// Value of marker m, axis a at frame t; sample (t, m) is a gap when (t + m) % 4 == 3.
float value(int t, int m, int a) { return static_cast<float>(100 * m + 10 * a + t) * 0.5f; }
bool gap(int t, int m) { return (t + m) % 4 == 3; }

std::string build(const Spec& s) {
  Enc p;
  p.proc = s.proc;
  const float scale = s.floats ? -std::abs(s.scale) : std::abs(s.scale);
  std::vector<std::string> recs;  // complete records without their next-offset patched
  auto group = [&](const std::string& n, int id) {
    Enc r; r.proc = s.proc;
    r.u8(int(n.size())); r.u8(-id); r.b += n; r.i16(0); r.u8(0);
    recs.push_back(r.b);
  };
  auto param = [&](int gid, const std::string& n, int type, std::vector<int> dims,
                   const std::function<void(Enc&)>& data) {
    Enc r; r.proc = s.proc;
    r.u8(-int(n.size()));  // locked, to exercise negative name lengths
    r.u8(gid); r.b += n; r.i16(0); r.u8(type); r.u8(int(dims.size()));
    for (int d : dims) r.u8(d);
    data(r);
    r.u8(0);
    recs.push_back(r.b);
  };
  // Parameters; DATA_START is patched after the layout is known.
  if (!s.groups_last) { group("POINT", 1); group("ANALOG", 2); }
  param(1, "USED", 2, {}, [&](Enc& r) { r.i16(s.points); });
  param(1, "SCALE", 4, {}, [&](Enc& r) { r.f32(scale); });
  param(1, "RATE", 4, {}, [&](Enc& r) { r.f32(s.rate); });
  param(1, "FRAMES", 2, {}, [&](Enc& r) { r.i16(s.frames); });
  param(1, "UNITS", -1, {int(s.units.size())}, [&](Enc& r) { r.b += s.units; });
  const std::size_t ds_rec = recs.size();
  param(1, "DATA_START", 2, {}, [&](Enc& r) { r.i16(0); });
  for (int k = 0, start = 0; start < s.points; ++k, start += s.labels_per_param) {
    const int n = std::min(s.labels_per_param, s.points - start);
    param(1, k == 0 ? "LABELS" : "LABELS" + std::to_string(k + 1), -1, {6, n}, [&](Enc& r) {
      for (int i = start; i < start + n; ++i) {
        std::string l = "M" + std::to_string(i);
        l.resize(6, ' ');
        r.b += l;
      }
    });
  }
  param(2, "USED", 2, {}, [&](Enc& r) { r.i16(s.analog); });
  param(2, "RATE", 4, {}, [&](Enc& r) { r.f32(s.rate * float(std::max(1, s.spf))); });
  if (s.groups_last) { group("POINT", 1); group("ANALOG", 2); }
  // Link the records: offset = bytes from the offset field to the next record.
  std::string section;
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    starts.push_back(section.size());
    section += recs[i];
  }
  auto patch16 = [&](std::string& str, std::size_t pos, int v) {
    Enc e; e.proc = s.proc; e.i16(v);
    str[pos] = e.b[0]; str[pos + 1] = e.b[1];
  };
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const std::size_t name_len = std::size_t(std::abs(static_cast<signed char>(recs[i][0])));
    const std::size_t off = starts[i] + 2 + name_len;
    const int next = i + 1 < recs.size() ? int(starts[i + 1] - off) : 0;
    patch16(section, off, next);
  }
  const std::size_t nblocks = (section.size() + 4 + 511) / 512;
  const int ds = int(2 + nblocks);
  {
    const std::size_t name_len = 10;
    const std::size_t data = starts[ds_rec] + 2 + name_len + 2 + 2;
    patch16(section, data, ds + s.param_ds_delta);
  }
  Enc h; h.proc = s.proc;
  h.u8(2); h.u8(0x50);
  h.i16(s.points); h.i16(s.analog * s.spf); h.i16(s.first); h.i16(s.first + s.frames - 1);
  h.i16(0); h.f32(scale); h.i16(ds + s.header_ds_delta); h.i16(s.spf); h.f32(s.rate);
  h.pad();
  Enc ph; ph.proc = s.proc;
  ph.u8(1); ph.u8(0x50); ph.u8(int(nblocks)); ph.u8(static_cast<int>(s.proc));
  std::string out = h.b + ph.b + section;
  out.resize(512 * std::size_t(ds - 1), '\0');
  Enc d; d.proc = s.proc;
  for (int t = 0; t < s.frames; ++t) {
    for (int m = 0; m < s.points; ++m) {
      const bool g = gap(t, m);
      const int word = g ? -1 : ((m % 100) << 8) | (t % 200);  // mask m, residual byte t
      if (s.floats) {
        for (int a = 0; a < 3; ++a) d.f32(g ? 0.0f : value(t, m, a));
        d.f32(static_cast<float>(word));
      } else {
        for (int a = 0; a < 3; ++a) d.i16(g ? 0 : int(std::lround(value(t, m, a) / scale)));
        d.i16(word);
      }
    }
    for (int k = 0; k < s.analog * s.spf; ++k) {
      if (s.floats) d.f32(12345.0f + float(k)); else d.i16(-12345 + k);  // never read
    }
  }
  out += d.b;
  return out;
}

void check_built(const C3DFile& f, const Spec& s) {
  const float scale = s.floats ? -std::abs(s.scale) : std::abs(s.scale);
  CHECK(f.processor == s.proc);
  CHECK(f.float_storage == s.floats);
  CHECK(f.scale == double(scale));
  REQUIRE(f.frames() == s.frames);
  REQUIRE(f.point_count == s.points);
  CHECK(f.analog_channels == s.analog);
  CHECK(f.analog_samples_per_frame == s.spf);
  CHECK(f.first_frame == s.first);
  CHECK(f.frame_rate == double(s.rate));
  const double unit = s.units == "m" ? 1000 : s.units == "cm" ? 10 : 1;
  for (int m = 0; m < s.points; ++m) CHECK(f.labels[std::size_t(m)] == "M" + std::to_string(m));
  for (int t = 0; t < s.frames; ++t)
    for (int m = 0; m < s.points; ++m) {
      if (gap(t, m)) {
        CHECK(std::isnan(f.positions(t, 3 * m)));
        CHECK(f.residuals(t, m) == -1);
        CHECK(f.camera_masks(t, m) == -1);
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        const double expect = s.floats ? double(value(t, m, a))
                                       : std::lround(value(t, m, a) / scale) * double(scale);
        CHECK(f.positions(t, 3 * m + a) == doctest::Approx(expect * unit).epsilon(1e-12));
      }
      CHECK(f.camera_masks(t, m) == m % 100);
      CHECK(f.residuals(t, m) == doctest::Approx((t % 200) * std::abs(double(scale)) * unit));
    }
}

}  // namespace

TEST_SUITE("io") {

TEST_CASE("c3d: every real sample matches its truth file") {
  for (const char* name : kRealFiles) {
    const auto path = optimark_test::shared_data(std::string("c3d-samples/") + name);
    if (path.empty()) return;
    CAPTURE(name);
    const auto truth = nlohmann::json::parse(optimark_test::read_text(path.string() + ".truth.json"));
    const C3DFile f = read_c3d_file(path.string());
    CHECK(to_string(f.processor) == truth["processor"].get<std::string>());
    CHECK(f.float_storage == (truth["storage"] == "float"));
    CHECK(f.scale == truth["scale"].get<double>());
    CHECK(f.point_count == truth["n_points"].get<Index>());
    CHECK(f.labels == truth["labels"].get<std::vector<std::string>>());
    CHECK(f.units == truth["units"].get<std::string>());
    CHECK(f.frame_rate == truth["frame_rate"].get<double>());
    CHECK(f.first_frame == truth["first_frame"].get<Index>());
    CHECK(f.last_frame == truth["last_frame"].get<Index>());
    REQUIRE(f.frames() == truth["n_frames"].get<Index>());
    CHECK(f.declared_frames == truth["frame_count_sources"]["header"].get<Index>());
    CHECK(f.truncated == (f.declared_frames != f.frames()));
    CHECK(f.data_start_block == truth["data_start_block"].get<Index>());
    CHECK(f.trailing_bytes == truth["bytes_after_last_frame"].get<std::size_t>());
    CHECK(f.analog_channels == truth["analog"]["n_channels"].get<Index>());
    CHECK(f.analog_samples_per_frame == truth["analog"]["samples_per_frame"].get<Index>());
    CHECK(f.max_interpolation_gap == truth["max_interp_gap"].get<Index>());
    std::set<std::string> groups, truth_groups;
    for (const auto& g : f.groups) groups.insert(g.name);
    for (const auto& g : truth["groups"]) truth_groups.insert(g.get<std::string>());
    CHECK(groups == truth_groups);
    if (truth["analog"]["n_channels"].get<int>() > 0) {
      std::vector<std::string> al;
      for (int k = 1;; ++k) {
        const auto* p = f.parameter("ANALOG", k == 1 ? "LABELS" : "LABELS" + std::to_string(k));
        if (!p) break;
        al.insert(al.end(), p->strings.begin(), p->strings.end());
      }
      al.resize(truth["analog"]["labels"].size());
      CHECK(al == truth["analog"]["labels"].get<std::vector<std::string>>());
    }
    for (const auto& w : truth["warnings"]) {
      const auto s = w.get<std::string>();
      CHECK_MESSAGE(std::find(f.warnings.begin(), f.warnings.end(), s) != f.warnings.end(), s);
    }
    CHECK(f.warnings.size() == truth["warnings"].size());

    const double unit = f.mm_per_unit;
    for (const char* which : {"first", "middle", "last"}) {
      const auto& fs = truth["frames_sampled"][which];
      const Index t = fs["index"].get<Index>();
      CAPTURE(which);
      CHECK(f.first_frame + t == fs["frame_number"].get<Index>());
      for (Index m = 0; m < f.point_count; ++m) {
        const auto& pt = fs["points"][std::size_t(m)];
        const double res = json_num(pt[3]);
        const int mask = fs["camera_mask"][std::size_t(m)].get<int>();
        CAPTURE(m);
        CHECK(f.camera_masks(t, m) == mask);
        if (res < 0) {
          CHECK(f.residuals(t, m) == -1);
          for (int a = 0; a < 3; ++a) CHECK(std::isnan(f.positions(t, 3 * m + a)));
          continue;
        }
        CHECK(same(f.residuals(t, m), res * unit, 1e-12));
        for (int a = 0; a < 3; ++a)
          CHECK(same(f.positions(t, 3 * m + a), json_num(pt[std::size_t(a)]) * unit, 1e-15));
      }
    }
    // Counts over every frame and point.
    double sum = 0;
    Index invalid_total = 0;
    for (Index m = 0; m < f.point_count; ++m) {
      Index invalid = 0, nan = 0, zero = 0;
      for (Index t = 0; t < f.frames(); ++t) {
        if (f.residuals(t, m) < 0) { ++invalid; continue; }
        const double x = f.positions(t, 3 * m), y = f.positions(t, 3 * m + 1),
                     z = f.positions(t, 3 * m + 2);
        if (std::isnan(x) || std::isnan(y) || std::isnan(z)) { ++nan; continue; }
        if (x == 0 && y == 0 && z == 0) ++zero;
        sum += (x + y + z) / unit;
      }
      invalid_total += invalid;
      CHECK(invalid == truth["invalid_count_per_point"][std::size_t(m)].get<Index>());
      CHECK(nan == truth["nan_count_per_point"][std::size_t(m)].get<Index>());
      CHECK(zero == truth["zero_xyz_valid_count_per_point"][std::size_t(m)].get<Index>());
    }
    CHECK(invalid_total == truth["invalid_total"].get<Index>());
    CHECK(sum == doctest::Approx(truth["valid_xyz_sum"].get<double>()).epsilon(1e-9));

    // The Capture view: NaN wherever missing, unique names, residual -1 where missing.
    const Capture c = f.to_capture();
    CHECK_NOTHROW(optimark::validate_capture(c));
    for (Index t = 0; t < c.frames(); ++t)
      for (Index m = 0; m < c.markers(); ++m)
        CHECK((c.present(t, m) == (c.residuals(t, m) >= 0)));
  }
}

TEST_CASE("c3d: named values published by BTK and ezc3d") {
  {
    const auto p = optimark_test::shared_data("c3d-samples/Vicon.c3d");
    if (p.empty()) return;
    const Capture c = read_c3d(p.string()).capture;
    CHECK(c.positions(0, 0) == 44.16278839111328);
    CHECK(c.positions(c.frames() - 1, 3 * 50 + 2) == 99.682586669921875);
    CHECK(c.frame_rate == 100);
  }
  // BTK: Eb015pi point 0 at frame index 8 has x = 250.4166; point 17 at index 16 is
  // (285, 222.4166, 564.4166). Same data in all four Eb015 variants.
  for (const char* n : {"Eb015pi.c3d", "Eb015pr.c3d", "Eb015si.c3d", "Eb015vr.c3d"}) {
    const auto p = optimark_test::shared_data(std::string("c3d-samples/") + n);
    if (p.empty()) return;
    CAPTURE(n);
    const Capture c = read_c3d(p.string()).capture;
    CHECK(c.positions(8, 0) == doctest::Approx(250.4166).epsilon(1e-6));
    CHECK(c.point(16, 17).x() == doctest::Approx(285).epsilon(1e-6));
    CHECK(c.point(16, 17).y() == doctest::Approx(222.4166).epsilon(1e-6));
    CHECK(c.point(16, 17).z() == doctest::Approx(564.4166).epsilon(1e-6));
  }
}

TEST_CASE("c3d: duplicate and empty labels become unique capture names") {
  const auto p = optimark_test::shared_data("c3d-samples/Gait.c3d");
  if (p.empty()) return;
  const Capture c = read_c3d(p.string()).capture;
  // Gait.c3d labels: ..., 'RKNE' (12), ..., 'RKNE' (22), ...
  CHECK(c.marker_names[11] == "RKNE");
  CHECK(c.marker_names[22] == "RKNE#2");
  CHECK_NOTHROW(optimark::validate_capture(c));
}

TEST_CASE("c3d: hand-built buffers for every processor and storage") {
  for (auto proc : {C3DProcessor::intel, C3DProcessor::dec, C3DProcessor::mips})
    for (bool floats : {false, true}) {
      CAPTURE(to_string(proc));
      CAPTURE(floats);
      Spec s;
      s.proc = proc;
      s.floats = floats;
      s.analog = 3;
      s.spf = 4;
      s.first = 7;
      const C3DFile f = parse_c3d_file(build(s), "built.c3d");
      check_built(f, s);
      CHECK(f.warnings.empty());
    }
}

TEST_CASE("c3d: groups after their parameters - metres - analog counts from 1 to 69 x 20") {
  Spec s;
  s.groups_last = true;
  s.units = "m";
  s.floats = true;
  check_built(parse_c3d_file(build(s), "g.c3d"), s);
  for (int ch : {1, 7, 69})
    for (int spf : {1, 3, 20}) {
      Spec a;
      a.analog = ch;
      a.spf = spf;
      a.floats = (ch + spf) % 2 == 0;
      a.proc = ch == 7 ? C3DProcessor::dec : C3DProcessor::intel;
      CAPTURE(ch);
      CAPTURE(spf);
      check_built(parse_c3d_file(build(a), "a.c3d"), a);
    }
}

TEST_CASE("c3d: more than 255 points through LABELS2 and LABELS3") {
  Spec s;
  s.points = 600;
  s.frames = 3;
  s.floats = true;
  s.labels_per_param = 255;
  const C3DFile f = parse_c3d_file(build(s), "many.c3d");
  check_built(f, s);
  CHECK(f.parameter("POINT", "LABELS3") != nullptr);
  CHECK(f.labels[599] == "M599");
}

TEST_CASE("c3d: VAX F-float decoding edge cases") {
  using optimark::io::detail::vax_f_to_double;
  CHECK(vax_f_to_double(0, 0, 0, 0) == 0.0);
  CHECK(vax_f_to_double(0x80, 0x40, 0, 0) == 1.0);   // exponent 129, mantissa 0
  CHECK(vax_f_to_double(0x80, 0xC0, 0, 0) == -1.0);
  CHECK(vax_f_to_double(0x00, 0x41, 0, 0) == 2.0);   // exponent 130
  CHECK(vax_f_to_double(0xC0, 0x40, 0, 0) == 1.5);   // mantissa 0x400000
  // Exponent 1: 2^-128, below the IEEE single normal range; decoded exactly in double.
  CHECK(vax_f_to_double(0x80, 0x00, 0, 0) == std::ldexp(1.0, -128));
  CHECK(vax_f_to_double(0xFF, 0x00, 0xFF, 0xFF) == std::ldexp(2.0 - std::ldexp(1.0, -23), -128));
  // Exponent 255: 1.7e38, which the IEEE reinterpretation would turn into infinity.
  CHECK(vax_f_to_double(0xFF, 0x7F, 0xFF, 0xFF) == std::ldexp(2.0 - std::ldexp(1.0, -23), 126));
  CHECK(std::isnan(vax_f_to_double(0x00, 0x80, 0, 0)));  // reserved operand
}

TEST_CASE("c3d: 4th-word conventions for float storage") {
  // 65535.0 and 32768.0 are negative as 16-bit words: gaps. 70000.0 is too large for 16
  // bits: valid with residual 0 and mask 0. 32767 is the largest valid word.
  Spec s;
  s.floats = true;
  s.points = 1;
  s.frames = 1;
  std::string b = build(s);
  const std::size_t data = b.size() - 16;
  auto set4th = [&](float v) {
    std::string c = b;
    std::memcpy(&c[data + 12], &v, 4);
    return parse_c3d_file(c, "w.c3d");
  };
  CHECK(set4th(65535.0f).residuals(0, 0) == -1);
  CHECK(set4th(32768.0f).residuals(0, 0) == -1);
  CHECK(set4th(-0.5f).residuals(0, 0) == 0);  // truncates to 0: valid
  CHECK(set4th(-32768.0f).residuals(0, 0) == -1);
  const C3DFile big = set4th(70000.0f);
  CHECK(big.residuals(0, 0) == 0);
  CHECK(big.camera_masks(0, 0) == 0);
  CHECK(set4th(32767.0f).camera_masks(0, 0) == 127);
  CHECK(set4th(32767.9f).residuals(0, 0) == 255 * 0.5);
  // NaN coordinates with a valid word: missing in the capture.
  std::string c = b;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&c[data], &nan, 4);
  const C3DFile nf = parse_c3d_file(c, "n.c3d");
  CHECK(nf.residuals(0, 0) == 0);
  CHECK_FALSE(nf.to_capture().present(0, 0));
  CHECK(nf.to_capture().residuals(0, 0) == -1);
}

TEST_CASE("c3d: DATA_START rule when the header and POINT:DATA_START disagree") {
  for (auto proc : {C3DProcessor::intel, C3DProcessor::mips}) {
    Spec s;
    s.proc = proc;
    s.param_ds_delta = 3;  // parameter wrong (points past the data): the header is consistent
    C3DFile f = parse_c3d_file(build(s), "p.c3d");
    check_built(f, s);
    CHECK(f.data_start_source == "header");
    CHECK(f.warnings.size() == 1);
    Spec h = s;
    h.param_ds_delta = 0;
    h.header_ds_delta = -1;  // header wrong (points into the parameter section)
    f = parse_c3d_file(build(h), "h.c3d");
    check_built(f, h);
    CHECK(f.data_start_source == "POINT:DATA_START");
    Spec late = h;
    late.frames = 40;
    late.header_ds_delta = 1;  // header one block late: both valid, only the parameter fits
    f = parse_c3d_file(build(late), "late.c3d");
    check_built(f, late);
    CHECK(f.data_start_source == "POINT:DATA_START");
    late.header_ds_delta = 0;
    late.param_ds_delta = 1;
    f = parse_c3d_file(build(late), "late2.c3d");
    check_built(f, late);
    CHECK(f.data_start_source == "header");
    Spec z = s;
    z.param_ds_delta = -1000;  // a nonsense parameter (Phoenix files write 0)
    check_built(parse_c3d_file(build(z), "z.c3d"), z);
  }
}

TEST_CASE("c3d: hostile headers and parameter sections are refused with a location") {
  Spec s;
  const std::string good = build(s);
  auto fails_with = [](const std::string& bytes, const std::string& id) {
    try {
      parse_c3d_file(bytes, "bad.c3d");
    } catch (const parse_error& e) {
      CHECK(e.id() == id);
      CHECK(e.file() == "bad.c3d");
      CHECK(e.location().rfind("byte ", 0) == 0);
      return;
    }
    FAIL("no parse_error for " << id);
  };
  fails_with(std::string(), "c3d.truncated");
  std::string b = good;
  b[0] = 0;
  fails_with(b, "c3d.bad_header");
  b = good;
  b[0] = 100;  // parameter section past the end of the file
  fails_with(b, "c3d.truncated");
  b = good;
  b[512 + 3] = 90;
  fails_with(b, "c3d.processor");
  // group POINT: 1+1+5+2+1 = 10 bytes, group ANALOG: 11 bytes; USED: len,gid,name(4),next,type
  b = good;
  b[512 + 4 + 10 + 11 + 2 + 4 + 2] = 7;
  fails_with(b, "c3d.bad_parameter");
  b = good;
  b[512 + 4 + 10 + 11 + 2 + 4 + 2 + 1] = char(200);  // 200 dimensions of 0..255 elements
  for (int k = 0; k < 200; ++k) b[512 + 4 + 10 + 11 + 2 + 4 + 4 + std::size_t(k)] = char(255);
  fails_with(b, "c3d.truncated");
  // A saturated header last frame (65535) with POINT:FRAMES 2: the header's 65535 frames
  // stand, the file holds 2, and the truncation policy applies.
  Spec big;
  big.frames = 2;
  std::string t = build(big);
  t[8] = char(0xFF);
  t[9] = char(0xFF);
  CHECK(parse_c3d_file(t, "t.c3d").truncated);
  CHECK_THROWS_AS(parse_c3d_file(t, "t.c3d", {C3DTruncatedData::refuse}), parse_error);
}

TEST_CASE("c3d: absurd frame counts are refused") {
  Capture c;
  c.marker_names = {"A"};
  c.positions.setZero(2, 3);
  c.source = "x";
  std::string b = format_c3d(c);
  // TRIAL:ACTUAL_END_FIELD high word -> 2^31 frames; header last frame saturated.
  const C3DFile f = parse_c3d_file(b, "x.c3d");
  const auto* te = f.parameter("TRIAL", "ACTUAL_END_FIELD");
  REQUIRE(te);
  const std::size_t data = te->offset + 2 + te->name.size() + 2 + 2 + 1;
  b[data + 2] = 0x00;
  b[data + 3] = char(0x80);
  b[8] = char(0xFF);
  b[9] = char(0xFF);
  CHECK_THROWS_WITH_AS(parse_c3d_file(b, "x.c3d"), doctest::Contains("c3d.too_large"), parse_error);
}

TEST_CASE("c3d: truncated real files throw parse_error or keep the complete frames") {
  for (const char* name : {"Eb015vr.c3d", "Eb015si.c3d", "sgi_real.c3d", "Vicon.c3d", "Gait.c3d"}) {
    const auto path = optimark_test::shared_data(std::string("c3d-samples/") + name);
    if (path.empty()) return;
    CAPTURE(name);
    const std::string bytes = optimark_test::read_text(path);
    const C3DFile whole = parse_c3d_file(bytes, name);
    const std::size_t ds = std::size_t(whole.data_start_block - 1) * 512;
    std::vector<std::size_t> cuts;
    for (std::size_t c = 0; c < bytes.size(); c += 512) cuts.push_back(c);
    for (std::size_t c : {1, 2, 3, 511, 513, 515, 517, 600, 1023, 1025})
      if (c < bytes.size()) cuts.push_back(c);
    for (std::size_t c = ds; c < std::min(bytes.size(), ds + 4096); c += 37) cuts.push_back(c);
    cuts.push_back(bytes.size() - 1);
    for (std::size_t cut : cuts) {
      CAPTURE(cut);
      const std::string part = bytes.substr(0, cut);
      const std::size_t bpf =
          std::size_t(whole.point_count * 4 + whole.analog_words_per_frame) * (whole.float_storage ? 4 : 2);
      if (cut >= ds + bpf) {
        const C3DFile f = parse_c3d_file(part, name);
        const Index complete = std::min(whole.frames(), Index((cut - ds) / bpf));
        CHECK(f.frames() == complete);
        CHECK(f.truncated == (complete < whole.frames()));
        CHECK(f.positions.topRows(f.frames()).cwiseEqual(whole.positions.topRows(f.frames())).count() +
                  f.positions.array().isNaN().count() ==
              f.positions.size());
        if (f.truncated) {
          CHECK_THROWS_AS(parse_c3d_file(part, name, {C3DTruncatedData::refuse}), parse_error);
          CHECK(f.warnings.back() == "file holds only " + std::to_string(complete) +
                                         " complete frames of " + std::to_string(whole.frames()));
        }
      } else {
        CHECK_THROWS_AS(parse_c3d_file(part, name), parse_error);
      }
    }
  }
}

TEST_CASE("c3d: random corruption never crashes") {
  const auto path = optimark_test::shared_data("c3d-samples/sgi_real.c3d");
  if (path.empty()) return;
  const std::string bytes = optimark_test::read_text(path);
  std::mt19937 rng(12345);
  const std::size_t end = 13 * 512 + 256;  // header, parameters, start of the data
  for (int trial = 0; trial < 2000; ++trial) {
    std::string b = bytes;
    const int n = 1 + int(rng() % 8);
    for (int k = 0; k < n; ++k) b[rng() % end] = static_cast<char>(rng() & 0xFF);
    try {
      const C3DFile f = parse_c3d_file(b, "fuzz.c3d");
      CHECK(f.positions.cols() == 3 * f.point_count);
    } catch (const parse_error&) {
    }
  }
}

TEST_CASE("c3d: write -> read round trip is exact on every real sample") {
  for (const char* name : kRealFiles) {
    const auto path = optimark_test::shared_data(std::string("c3d-samples/") + name);
    if (path.empty()) return;
    CAPTURE(name);
    const C3DFile f = read_c3d_file(path.string());
    const auto out = optimark_test::temp_path(std::string("rt_") + name);
    write_c3d(out.string(), f);
    const C3DFile g = read_c3d_file(out.string());
    CHECK(same_capture(f.to_capture(), g.to_capture()));
    CHECK(g.scale == f.scale);
    CHECK(g.first_frame == f.first_frame);
    CHECK(g.units == (f.units.empty() ? "mm" : f.units));
    CHECK(g.warnings.empty());
    for (Index t = 0; t < f.frames(); ++t)
      for (Index m = 0; m < f.point_count; ++m)
        if (g.residuals(t, m) >= 0) CHECK(g.camera_masks(t, m) == f.camera_masks(t, m));
    // Default options (float storage, mm): exact for float files in mm, within float
    // rounding otherwise; a second pass is then exact.
    const Capture c = f.to_capture();
    const Capture c1 = parse_c3d(format_c3d(c), "c1").capture;
    CHECK(c1.marker_names == c.marker_names);
    bool close = true;
    for (Index i = 0; i < c.positions.size(); ++i) {
      const double x = c.positions.data()[i], y = c1.positions.data()[i];
      if (std::isnan(x) != std::isnan(y) || (!std::isnan(x) && std::abs(x - y) > 1e-6 * std::max(1.0, std::abs(x))))
        close = false;
    }
    CHECK(close);
    if (f.float_storage && f.mm_per_unit == 1)
      CHECK(c1.positions.cwiseEqual(c.positions).count() + c.positions.array().isNaN().count() ==
            c.positions.size());
    const Capture c2 = parse_c3d(format_c3d(c1), "c2").capture;
    CHECK(same_capture(c1, Capture{c2.marker_names, c2.positions, c2.frame_rate, c2.residuals, "c1"}));
  }
}

TEST_CASE("c3d: write -> read round trip on generated captures") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2000, 2000);
  for (Index M : {Index(0), Index(1), Index(40), Index(300), Index(700)}) {
    for (Index T : {Index(0), Index(1), Index(17)}) {
      CAPTURE(M);
      CAPTURE(T);
      Capture c;
      c.source = "generated";
      c.frame_rate = 59.94;
      for (Index m = 0; m < M; ++m) c.marker_names.push_back("marker_with_a_long_name_" + std::to_string(m));
      c.positions.resize(T, 3 * M);
      c.residuals.resize(T, M);
      for (Index t = 0; t < T; ++t)
        for (Index m = 0; m < M; ++m) {
          const bool missing = rng() % 7 == 0;
          for (int a = 0; a < 3; ++a)
            c.positions(t, 3 * m + a) =
                missing ? std::numeric_limits<double>::quiet_NaN() : double(float(u(rng)));
          c.residuals(t, m) = missing ? -1 : double(rng() % 256);
        }
      C3DWriteOptions o;
      o.first_frame = 1000;
      const auto path = optimark_test::temp_path("gen.c3d");
      write_c3d(path.string(), c, o);
      const C3DFile f = read_c3d_file(path.string());
      CHECK(f.first_frame == 1000);
      CHECK(f.frame_rate == double(float(59.94)));
      c.frame_rate = f.frame_rate;
      CHECK(same_capture(f.to_capture(), Capture{c.marker_names, c.positions, c.frame_rate, c.residuals, path.string()}));
      if (M > 255) CHECK(f.parameter("POINT", "LABELS2") != nullptr);
    }
  }
}

TEST_CASE("c3d: more than 65535 frames go through TRIAL and a float POINT:FRAMES") {
  Capture c;
  c.source = "long";
  c.marker_names = {"A"};
  const Index T = 70000;
  c.positions.resize(T, 3);
  for (Index t = 0; t < T; ++t) c.positions.row(t) << double(t), 1.0, 2.0;
  C3DWriteOptions o;
  o.first_frame = 5;
  const C3DFile f = parse_c3d_file(format_c3d(c, o), "long.c3d");
  CHECK(f.frames() == T);
  CHECK(f.first_frame == 5);
  CHECK(f.last_frame == 5 + T - 1);
  CHECK(f.positions(T - 1, 0) == double(T - 1));
  CHECK(f.warnings.empty());
}

TEST_CASE("c3d: int16 storage writer and refusals") {
  Capture c;
  c.source = "s";
  c.marker_names = {"A", "B"};
  c.positions.resize(2, 6);
  c.positions << 1, 2, 3, 4, 5, 6, 7, 8, 9, std::nan(""), std::nan(""), std::nan("");
  C3DWriteOptions o;
  o.scale = 0.5;
  const C3DFile f = parse_c3d_file(format_c3d(c, o), "i.c3d");
  CHECK_FALSE(f.float_storage);
  CHECK(f.positions(1, 2) == 9);
  CHECK(std::isnan(f.positions(1, 3)));
  CHECK(f.residuals(1, 1) == -1);
  o.scale = 0.0001;
  CHECK_THROWS_WITH_AS(format_c3d(c, o), doctest::Contains("c3d.write.range"),
                       optimark::invalid_input);
  o = C3DWriteOptions{};
  o.units = "furlong";
  CHECK_THROWS_AS(format_c3d(c, o), optimark::invalid_input);
  o = C3DWriteOptions{};
  o.camera_masks.setZero(3, 2);
  CHECK_THROWS_AS(format_c3d(c, o), optimark::invalid_input);
  // A failed write leaves no file behind.
  const auto path = optimark_test::temp_path("never.c3d");
  CHECK_THROWS(write_c3d(path.string(), c, o));
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_THROWS_AS(write_c3d((optimark_test::temp_path("no_dir") / "x.c3d").string(), c), optimark::io_error);
}

}  // TEST_SUITE
