// C3D reader and writer (c3d.org, "The C3D File Format User Guide").
//
// Usage:
//   1. optimark::io::CaptureReadResult r = optimark::io::read_c3d("take.c3d");
//      r.capture (positions in mm), r.warnings (what was read around, e.g. a truncated file)
//   2. or, for the header facts and the parameter tree:
//        optimark::io::C3DFile f = optimark::io::read_c3d_file("take.c3d");
//        f.processor, f.scale, f.first_frame, f.parameter("POINT", "RATE"), f.camera_masks ...
//        optimark::Capture c = f.to_capture();
//   3. optimark::io::write_c3d("out.c3d", c);                          // Intel, float storage
//      optimark::io::write_c3d("out.c3d", f);   // same storage, scale, units, masks: exact
//   From memory: parse_c3d(bytes, name) / parse_c3d_file(bytes, name); to memory:
//   format_c3d(c) / format_c3d(f) (the bytes write_c3d writes).
//
// Data layout (as everywhere in optimark):
//   positions  size = [T, 3*M], millimetres, column 3*m + a = marker m, axis a (0 x, 1 y, 2 z);
//              NaN = missing sample (all three coordinates).
//   residuals  size = [T, M], millimetres (residual byte x |POINT:SCALE| x unit); -1 = invalid.
//   camera_masks size = [T, M], the high byte of the 4th word (0..127); -1 = invalid.
//
// Reading rules (each one documented where it is applied below):
//   * Processor from byte 4 of the parameter section: 84 Intel (little-endian IEEE),
//     85 DEC (little-endian words, VAX F floats), 86 MIPS/SGI (big-endian IEEE).
//   * POINT:SCALE < 0: float storage, coordinates already in POINT:UNITS; the 4th float is
//     truncated to an integer and read as a 16-bit word. POINT:SCALE > 0: int16 storage,
//     coordinate = word x SCALE.
//   * A sample is invalid (missing) when its 4th word is negative as a 16-bit value: for
//     float storage, truncated values < 0 or in 32768..65535. A truncated value above 65535
//     counts as valid with residual 0 and camera mask 0. Missing samples and NaN coordinates
//     become NaN, never zeros. An infinite coordinate in a valid sample is a parse_error
//     (c3d.infinite, with its byte).
//   * The parameter section ends at the larger of (header data-start block) and (parameter
//     start block + its block count), and never past the file. A "next record" offset that
//     points past that end stops the parameter walk (warning recorded, as for c3d.org's
//     sgi_real.c3d); a negative one is an error.
//   * Frame count: header words 4-5 (first, last frame; unsigned 16-bit). When the header
//     cannot hold the count (last frame saturated at 65535, or last < first), the largest of
//     POINT:FRAMES (unsigned 16-bit, or float), POINT:LONG_FRAMES and
//     TRIAL:ACTUAL_END_FIELD - ACTUAL_START_FIELD + 1 (two 16-bit words each, low word first)
//     is used, and TRIAL:ACTUAL_START_FIELD then gives the first frame.
//   * DATA_START rule: the candidates are header word 9 and POINT:DATA_START (unsigned
//     16-bit); likewise the point count (POINT:USED, header word 2) and the analog words per
//     frame (ANALOG:USED x round(ANALOG:RATE / POINT:RATE), header word 3). A candidate
//     combination is *valid* when its data start lies after the last parameter record and
//     inside the file, and *consistent* when the data section then holds exactly the declared
//     frames, with less than one 512-byte block left over. The first consistent combination
//     wins, in this order of preference: parameters before header for the counts, header
//     before POINT:DATA_START for the data start (the header word is always there; the
//     parameter is 16-bit and often left stale by editing tools). If none is consistent
//     (a truncated file), the first valid one wins. If none is valid: parse_error.
//   * Truncated data section policy (C3DReadOptions::truncated_data): by default the complete
//     frames are read, the partial one is dropped, `truncated` is set and a warning
//     "file holds only K complete frames of N" is recorded (this is what the independent
//     reader of the shared truth files does for Optotrak.c3d: 29 of 1149 frames). With
//     C3DTruncatedData::refuse it is a parse_error. A data section without one complete frame
//     is always a parse_error.
//   * Every other truncation, and every count that points past the end of the file, is a
//     parse_error naming the file, the byte offset and what was expected.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "capture_read_result.hpp"
#include "detail/file_io.hpp"
#include "detail/text.hpp"

namespace optimark {
namespace io {

/// The processor type byte of a C3D file (parameter section byte 4).
enum class C3DProcessor : int { intel = 84, dec = 85, mips = 86 };

inline const char* to_string(C3DProcessor p) {
  switch (p) {
    case C3DProcessor::intel: return "intel";
    case C3DProcessor::dec: return "dec";
    case C3DProcessor::mips: return "mips";
  }
  return "?";
}

/// One parameter of the parameter section.
struct C3DParameter {
  std::string name;         ///< as stored (upper case by convention)
  std::string description;
  int type = 0;             ///< -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;    ///< dimensions as stored; empty = scalar
  bool locked = false;      ///< name length stored negative
  std::vector<double> numbers;       ///< type 1/2/4: the values (int8/int16 signed), in order
  std::vector<std::string> strings;  ///< type -1: the strings (dims[0] wide), trimmed
  std::size_t offset = 0;   ///< byte offset of the record in the file

  /// Element i as an unsigned 16-bit word (int16 parameters such as POINT:DATA_START that
  /// hold counts up to 65535); the value itself for float parameters.
  double unsigned_value(std::size_t i = 0) const {
    if (i >= numbers.size()) return 0;
    if (type == 2) return static_cast<double>(static_cast<std::uint16_t>(
                        static_cast<std::int16_t>(numbers[i])));
    if (type == 1) return static_cast<double>(static_cast<std::uint8_t>(
                        static_cast<std::int8_t>(numbers[i])));
    return numbers[i];
  }
  /// Element i as a count in 0..65535 (unsigned_value, with NaN, negative and larger values
  /// of a hostile float parameter mapped to 0 and 65535).
  std::size_t count_value(std::size_t i = 0) const {
    const double v = unsigned_value(i);
    if (!(v > 0)) return 0;
    return v >= 65535 ? 65535 : static_cast<std::size_t>(v);
  }
};

/// One parameter group.
struct C3DGroup {
  int id = 0;               ///< positive group id
  std::string name;         ///< empty when the file has parameters of a group it never declares
  std::string description;
  bool locked = false;
  std::vector<C3DParameter> parameters;  ///< in file order
};

/// What to do when the data section ends before the declared frame count.
enum class C3DTruncatedData {
  read_complete_frames,  ///< keep the complete frames; set `truncated`, record a warning
  refuse                 ///< throw parse_error
};

struct C3DReadOptions {
  /// default = C3DTruncatedData::read_complete_frames
  C3DTruncatedData truncated_data = C3DTruncatedData::read_complete_frames;
};

/// Everything read from a C3D file.
struct C3DFile {
  std::string source;                       ///< file name used in messages
  C3DProcessor processor = C3DProcessor::intel;
  bool float_storage = false;               ///< POINT:SCALE < 0
  double scale = 1;                         ///< POINT:SCALE as stored (float32 value)
  Index first_frame = 1;                    ///< first frame number
  Index last_frame = 0;                     ///< first_frame + frames() - 1
  Index declared_frames = 0;                ///< frame count the file declares
  Index point_count = 0;                    ///< points per frame in the data section
  Index analog_channels = 0;
  Index analog_samples_per_frame = 0;       ///< samples per channel per point frame
  Index analog_words_per_frame = 0;         ///< analog_channels x analog_samples_per_frame
  double frame_rate = 0;                    ///< Hz (POINT:RATE, else header)
  std::string units = "mm";                 ///< POINT:UNITS as stored (lower case); "" = mm
  double mm_per_unit = 1;                   ///< 1 (mm), 10 (cm), 1000 (m)
  Index max_interpolation_gap = 0;          ///< header word 6
  Index parameter_start_block = 2;          ///< header byte 1
  Index data_start_block = 0;               ///< the data start used (1-based 512-byte block)
  std::string data_start_source;            ///< "header", "POINT:DATA_START" or "both"
  std::size_t trailing_bytes = 0;           ///< bytes after the last frame read
  bool truncated = false;                   ///< data section shorter than declared
  std::vector<std::string> warnings;        ///< irregularities that were read around
  std::vector<C3DGroup> groups;             ///< the parameter tree, groups in file order
  std::vector<std::string> labels;          ///< point_count labels (LABELS, LABELS2, ...)
  Eigen::MatrixXd positions;                ///< [T, 3*M] mm, NaN = missing
  Eigen::MatrixXd residuals;                ///< [T, M] mm, -1 = invalid
  Eigen::MatrixXi camera_masks;             ///< [T, M], -1 = invalid

  Index frames() const { return positions.rows(); }

  /// The parameter GROUP:NAME (case-insensitive), or nullptr.
  const C3DParameter* parameter(const std::string& group, const std::string& name) const {
    auto eq = [](const std::string& a, const std::string& b) {
      if (a.size() != b.size()) return false;
      for (std::size_t i = 0; i < a.size(); ++i)
        if (std::toupper(static_cast<unsigned char>(a[i])) !=
            std::toupper(static_cast<unsigned char>(b[i])))
          return false;
      return true;
    };
    for (const auto& g : groups)
      if (eq(g.name, group))
        for (const auto& p : g.parameters)
          if (eq(p.name, name)) return &p;
    return nullptr;
  }

  /// True when marker m's stored coordinates at frame t lie within +-max_coordinate_mm
  /// (types.hpp). Real files store garbage such as 1e24 mm with a valid residual word: the
  /// Capture treats such a sample as missing (parse_c3d_file warns how many there are);
  /// `positions` here keeps what the file stores.
  bool within_range(Index t, Index m) const {
    for (int a = 0; a < 3; ++a)
      if (std::abs(positions(t, 3 * m + a)) > max_coordinate_mm) return false;
    return true;
  }

  /// The capture: positions and residuals as above, frame_rate, source. Residuals are -1
  /// wherever the position is NaN (NaN coordinates with a valid word count as missing, and
  /// all three coordinates of such a sample become NaN).
  /// Marker names: the labels, made unique as a Capture requires: an empty label becomes
  /// "POINT<k>" (k = 1-based point index), and the 2nd, 3rd ... use of a label becomes
  /// "<label>#2", "<label>#3" ... (Motion Analysis and Qualisys files repeat labels).
  Capture to_capture() const {
    Capture c;
    c.source = source;
    c.frame_rate = frame_rate;
    c.positions = positions;
    c.residuals = residuals;
    for (Index t = 0; t < positions.rows(); ++t)
      for (Index m = 0; m < point_count; ++m)
        if (!(std::isfinite(positions(t, 3 * m)) && std::isfinite(positions(t, 3 * m + 1)) &&
              std::isfinite(positions(t, 3 * m + 2))) ||
            !within_range(t, m)) {
          c.residuals(t, m) = -1;
          // Missing means all three coordinates NaN (types.hpp), also when only one was.
          c.positions.block<1, 3>(t, 3 * m).setConstant(std::numeric_limits<double>::quiet_NaN());
        }
    std::unordered_map<std::string, int> used;
    for (const auto& l : labels) used[l] = 0;
    std::unordered_map<std::string, int> taken;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      std::string name = labels[i].empty() ? "POINT" + std::to_string(i + 1) : labels[i];
      if (taken.count(name)) {
        int k = 2;
        std::string candidate;
        do {
          candidate = name + "#" + std::to_string(k++);
        } while (taken.count(candidate) || used.count(candidate));
        name = candidate;
      }
      taken.emplace(name, 1);
      c.marker_names.push_back(name);
    }
    return c;
  }
};

namespace detail {

/// Decodes a DEC VAX F-float: 16-bit little-endian words, the first holding sign, 8-bit
/// exponent (bias 128) and the high 7 mantissa bits, with a hidden leading 0.1 bit.
/// value = (1 + mantissa / 2^23) * 2^(exponent - 129), exactly (in double, so the values an
/// IEEE float cannot hold: exponents 1-2 (IEEE denormal range after the /4) and 255 stay exact).
/// Exponent 0: zero, or (sign set) the VAX reserved operand, returned as NaN.
inline double vax_f_to_double(std::uint8_t b0, std::uint8_t b1, std::uint8_t b2,
                              std::uint8_t b3) {
  const std::uint32_t w0 = std::uint32_t(b0) | (std::uint32_t(b1) << 8);
  const std::uint32_t w1 = std::uint32_t(b2) | (std::uint32_t(b3) << 8);
  const bool negative = (w0 >> 15) != 0;
  const int exponent = static_cast<int>((w0 >> 7) & 0xFFu);
  const std::uint32_t mantissa = ((w0 & 0x7Fu) << 16) | w1;
  if (exponent == 0) return negative ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  const double v = std::ldexp(1.0 + static_cast<double>(mantissa) / 8388608.0, exponent - 129);
  return negative ? -v : v;
}

inline double ieee_f_to_double(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, 4);
  return static_cast<double>(f);
}

/// Bounds-checked access to the bytes of a C3D file in its processor's byte order.
class C3DBytes {
 public:
  C3DBytes(const std::string& bytes, const std::string& name) : b_(bytes), name_(name) {}
  void set_processor(C3DProcessor p) { proc_ = p; }
  std::size_t size() const { return b_.size(); }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(const std::string& id, std::size_t pos, const std::string& what) const {
    throw parse_error(id, name_, "byte " + std::to_string(pos), what);
  }
  /// Throws unless [pos, pos + n) lies below `limit` (and inside the file).
  void need(std::size_t pos, std::size_t n, std::size_t limit, const std::string& what) const {
    const std::size_t end = std::min(limit, b_.size());
    if (pos > end || n > end - pos)
      fail("c3d.truncated", pos,
           "expected " + what + " (" + std::to_string(n) + " byte(s)), but " +
               (limit < b_.size() ? "the parameter section" : std::string("the file")) +
               " ends at byte " + std::to_string(end));
  }
  std::uint8_t u8(std::size_t pos) const { return static_cast<std::uint8_t>(b_[pos]); }
  std::int8_t s8(std::size_t pos) const { return static_cast<std::int8_t>(u8(pos)); }
  std::uint16_t u16(std::size_t pos) const {
    if (proc_ == C3DProcessor::mips) return std::uint16_t((u8(pos) << 8) | u8(pos + 1));
    return std::uint16_t(u8(pos) | (u8(pos + 1) << 8));
  }
  std::int16_t s16(std::size_t pos) const { return static_cast<std::int16_t>(u16(pos)); }
  double f32(std::size_t pos) const {
    switch (proc_) {
      case C3DProcessor::dec: return vax_f_to_double(u8(pos), u8(pos + 1), u8(pos + 2), u8(pos + 3));
      case C3DProcessor::mips:
        return ieee_f_to_double((std::uint32_t(u8(pos)) << 24) | (std::uint32_t(u8(pos + 1)) << 16) |
                                (std::uint32_t(u8(pos + 2)) << 8) | std::uint32_t(u8(pos + 3)));
      case C3DProcessor::intel: break;
    }
    return ieee_f_to_double(std::uint32_t(u8(pos)) | (std::uint32_t(u8(pos + 1)) << 8) |
                            (std::uint32_t(u8(pos + 2)) << 16) | (std::uint32_t(u8(pos + 3)) << 24));
  }
  std::string str(std::size_t pos, std::size_t n) const { return b_.substr(pos, n); }

 private:
  const std::string& b_;
  std::string name_;
  C3DProcessor proc_ = C3DProcessor::intel;
};

/// C3D names and strings are padded with spaces or NULs.
inline constexpr std::string_view c3d_blanks{" \0\t\r\n", 5};

/// Most frames a C3D may declare before it is refused as absurd (2^28: 74 h at 1 kHz).
constexpr std::uint64_t c3d_max_frames = std::uint64_t(1) << 28;

/// Walks the parameter section. Fills `groups`, returns the end of the last record read.
inline std::size_t c3d_read_parameters(const C3DBytes& in, std::size_t start, std::size_t limit,
                                       std::vector<C3DGroup>& groups,
                                       std::vector<std::string>& warnings) {
  std::vector<std::pair<int, C3DParameter>> params;  // group id, parameter
  std::vector<C3DGroup> declared;
  std::size_t pos = start;
  std::size_t end_of_records = start;
  while (pos + 2 <= limit) {
    const int len = in.s8(pos);
    const int gid = in.s8(pos + 1);
    if (len == 0 || gid == 0) break;  // end marker
    const std::size_t n = static_cast<std::size_t>(len < 0 ? -len : len);
    const std::size_t record = pos;
    in.need(pos + 2, n + 2, limit, "a parameter name and next-record offset");
    const std::string name = in.str(pos + 2, n);
    const std::size_t off_pos = pos + 2 + n;
    const int next = in.s16(off_pos);
    std::size_t p = off_pos + 2;
    auto read_desc = [&](std::string& desc) {
      if (p >= limit) return;  // descriptions are optional: a missing one is left empty
      const std::size_t dl = in.u8(p);
      ++p;
      const std::size_t avail = limit - p;
      desc = in.str(p, std::min(dl, avail));
      p += std::min(dl, avail);
    };
    if (gid < 0) {
      C3DGroup g;
      g.id = -gid;
      g.name = trim(name, c3d_blanks);
      g.locked = len < 0;
      read_desc(g.description);
      declared.push_back(std::move(g));
    } else {
      C3DParameter prm;
      prm.name = trim(name, c3d_blanks);
      prm.locked = len < 0;
      prm.offset = record;
      in.need(p, 2, limit, "the type and dimension count of parameter '" + prm.name + "'");
      prm.type = in.s8(p);
      const std::size_t nd = in.u8(p + 1);
      p += 2;
      if (prm.type != -1 && prm.type != 1 && prm.type != 2 && prm.type != 4)
        in.fail("c3d.bad_parameter", p - 2,
                "expected a parameter type of -1, 1, 2 or 4 for '" + prm.name + "', got " +
                    std::to_string(prm.type));
      in.need(p, nd, limit, "the dimensions of parameter '" + prm.name + "'");
      std::uint64_t count = 1;
      for (std::size_t d = 0; d < nd; ++d) {
        prm.dims.push_back(in.u8(p + d));
        count *= in.u8(p + d);  // at most 255^255 is avoided: checked against limit below
        if (count > limit) count = limit + 1;
      }
      p += nd;
      const std::uint64_t esize = static_cast<std::uint64_t>(prm.type < 0 ? 1 : prm.type);
      const std::uint64_t bytes = count * esize;
      if (bytes > limit)
        in.fail("c3d.truncated", p,
                "expected " + std::to_string(bytes) + " data byte(s) of parameter '" + prm.name +
                    "', but the parameter section ends at byte " + std::to_string(limit));
      in.need(p, static_cast<std::size_t>(bytes), limit,
              "the data of parameter '" + prm.name + "'");
      if (prm.type == -1) {
        const std::size_t width = nd == 0 ? 1 : static_cast<std::size_t>(prm.dims[0]);
        const std::size_t nstr = width == 0 ? 0 : static_cast<std::size_t>(count) / width;
        for (std::size_t s = 0; s < nstr; ++s) prm.strings.push_back(trim(in.str(p + s * width, width), c3d_blanks));
      } else {
        for (std::uint64_t k = 0; k < count; ++k) {
          const std::size_t q = p + static_cast<std::size_t>(k * esize);
          if (prm.type == 1) prm.numbers.push_back(in.s8(q));
          else if (prm.type == 2) prm.numbers.push_back(in.s16(q));
          else prm.numbers.push_back(in.f32(q));
        }
      }
      p += static_cast<std::size_t>(bytes);
      read_desc(prm.description);
      params.emplace_back(gid, std::move(prm));
    }
    end_of_records = std::max(end_of_records, p);
    if (next == 0) break;  // last record
    if (next < 0)
      in.fail("c3d.bad_parameter", off_pos,
              "expected a positive offset to the record after '" + name + "', got " +
                  std::to_string(next));
    const std::size_t np = off_pos + static_cast<std::size_t>(next);
    if (np >= limit) {
      warnings.push_back("offset after " + trim(name, c3d_blanks) +
                         " points past the parameter section; stopped there");
      break;
    }
    pos = np;
  }
  // Attach parameters to their groups (a group may be declared after its parameters; a
  // repeated group id is merged into its first declaration).
  groups.clear();
  std::unordered_map<int, std::size_t> by_id;
  for (auto& g : declared) {
    if (by_id.count(g.id)) continue;
    by_id[g.id] = groups.size();
    groups.push_back(std::move(g));
  }
  for (auto& gp : params) {
    auto it = by_id.find(gp.first);
    if (it == by_id.end()) {
      C3DGroup g;
      g.id = gp.first;
      by_id[g.id] = groups.size();
      groups.push_back(std::move(g));
      it = by_id.find(gp.first);
    }
    groups[it->second].parameters.push_back(std::move(gp.second));
  }
  return end_of_records;
}

}  // namespace detail

/// Parses the bytes of a C3D file with its header facts and parameter tree. `name` is used in
/// messages. See the reading rules at the top of this header. Throws parse_error.
inline C3DFile parse_c3d_file(const std::string& bytes, const std::string& name,
                              const C3DReadOptions& options = {}) {
  detail::C3DBytes in(bytes, name);
  C3DFile f;
  f.source = name;
  const std::size_t size = in.size();
  in.need(0, 2, size, "the C3D header's parameter block number and key 0x50");
  const std::size_t ps = in.u8(0);
  if (ps == 0) in.fail("c3d.bad_header", 0, "expected a parameter section block number >= 1, got 0");
  f.parameter_start_block = static_cast<Index>(ps);
  const std::size_t param_pos = (ps - 1) * 512;
  in.need(param_pos, 4, size, "the 4-byte parameter section header at block " + std::to_string(ps));
  const int proc = in.u8(param_pos + 3);
  if (proc < 84 || proc > 86)
    in.fail("c3d.processor", param_pos + 3,
            "expected processor type 84 (Intel), 85 (DEC) or 86 (MIPS), got " + std::to_string(proc));
  f.processor = static_cast<C3DProcessor>(proc);
  in.set_processor(f.processor);
  in.need(0, 512, size, "the 512-byte C3D header");
  const std::size_t nblocks = in.u8(param_pos + 2);
  const std::size_t h_points = in.u16(2);
  const std::size_t h_analog = in.u16(4);
  const std::size_t h_first = in.u16(6);
  const std::size_t h_last = in.u16(8);
  f.max_interpolation_gap = in.u16(10);
  const double h_scale = in.f32(12);
  const std::size_t h_ds = in.u16(16);
  const std::size_t h_spf = in.u16(18);
  const double h_rate = in.f32(20);

  // Parameter section: ends at the larger of the header's data start and the declared block
  // count, never past the file.
  std::size_t limit = (ps - 1 + nblocks) * 512;
  if (h_ds > ps) limit = std::max(limit, (h_ds - 1) * 512);
  limit = std::min(limit, size);
  const std::size_t params_end =
      detail::c3d_read_parameters(in, param_pos + 4, limit, f.groups, f.warnings);

  auto P = [&](const char* g, const char* n) { return f.parameter(g, n); };
  auto loc = [](const C3DParameter* p) { return p->offset; };

  // Scale and storage.
  f.scale = h_scale;
  if (const auto* p = P("POINT", "SCALE"))
    if (!p->numbers.empty()) f.scale = p->numbers[0];
  if (!std::isfinite(f.scale) || f.scale == 0)
    in.fail("c3d.bad_scale", P("POINT", "SCALE") ? loc(P("POINT", "SCALE")) : 12,
            "expected a finite non-zero POINT:SCALE, got " + std::to_string(f.scale));
  f.float_storage = f.scale < 0;
  const std::size_t ws = f.float_storage ? 4 : 2;

  // Rate.
  f.frame_rate = h_rate;
  if (const auto* p = P("POINT", "RATE"))
    if (!p->numbers.empty() && std::isfinite(p->numbers[0]) && p->numbers[0] > 0)
      f.frame_rate = p->numbers[0];
  if (!std::isfinite(f.frame_rate) || !(f.frame_rate > 0))
    in.fail("c3d.bad_rate", P("POINT", "RATE") ? loc(P("POINT", "RATE")) : 20,
            "expected a positive frame rate (POINT:RATE or header word 11), got " +
                std::to_string(f.frame_rate));

  // Units.
  if (const auto* p = P("POINT", "UNITS")) {
    std::string u;
    for (const auto& s : p->strings) {
      std::string l = s;
      for (auto& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (u.empty()) u = l;
      else if (!l.empty() && l != u)
        in.fail("c3d.units", loc(p), "expected one unit for all points, got '" + u + "' and '" + l + "'");
    }
    f.units = u;
  }
  if (f.units.empty() || f.units == "mm" || f.units == "millimeters" || f.units == "millimetres")
    f.mm_per_unit = 1;
  else if (f.units == "cm" || f.units == "centimeters" || f.units == "centimetres")
    f.mm_per_unit = 10;
  else if (f.units == "m" || f.units == "meters" || f.units == "metres")
    f.mm_per_unit = 1000;
  else
    in.fail("c3d.units", loc(P("POINT", "UNITS")),
            "expected POINT:UNITS mm, cm or m, got '" + f.units + "'");

  // Frame count.
  std::uint64_t n_header = h_last >= h_first ? h_last - h_first + 1 : 0;
  std::uint64_t n_frames = n_header;
  f.first_frame = static_cast<Index>(h_first);
  {
    double big = 0;
    if (const auto* p = P("POINT", "FRAMES")) big = std::max(big, p->unsigned_value(0));
    if (const auto* p = P("POINT", "LONG_FRAMES"))
      if (!p->numbers.empty()) big = std::max(big, p->numbers[0]);
    const auto* ts = P("TRIAL", "ACTUAL_START_FIELD");
    const auto* te = P("TRIAL", "ACTUAL_END_FIELD");
    double trial_start = -1;
    double trial_count = 0;
    if (ts && te && ts->type == 2 && te->type == 2 && !ts->numbers.empty() && !te->numbers.empty()) {
      auto field = [](const C3DParameter* q) {
        return q->unsigned_value(0) + (q->numbers.size() > 1 ? 65536.0 * q->unsigned_value(1) : 0.0);
      };
      trial_start = field(ts);
      if (field(te) >= trial_start) trial_count = field(te) - trial_start + 1;
      big = std::max(big, trial_count);
    }
    if (!std::isfinite(big) || big < 0) big = 0;
    if ((h_last == 65535 || n_header == 0) && big > static_cast<double>(n_header)) {
      if (big > static_cast<double>(detail::c3d_max_frames))
        in.fail("c3d.too_large", 8,
                "expected at most " + std::to_string(detail::c3d_max_frames) +
                    " frames, the parameters declare " + std::to_string(big));
      n_frames = static_cast<std::uint64_t>(big);
      if (trial_count == big && trial_start >= 1) f.first_frame = static_cast<Index>(trial_start);
    }
  }
  f.declared_frames = static_cast<Index>(n_frames);

  // Candidates for the data layout (see the DATA_START rule at the top).
  struct Layout {
    std::size_t ds, points, analog, spf;
    std::string ds_source;
  };
  std::vector<std::size_t> ds_c{h_ds};
  std::vector<std::string> ds_src{"header"};
  if (const auto* p = P("POINT", "DATA_START")) {
    const auto v = p->count_value(0);
    if (v != h_ds) {
      ds_c.push_back(v);
      ds_src.push_back("POINT:DATA_START");
    } else {
      ds_src[0] = "both";
    }
  }
  std::vector<std::size_t> pt_c;
  if (const auto* p = P("POINT", "USED"))
    if (!p->numbers.empty()) pt_c.push_back(p->count_value(0));
  if (std::find(pt_c.begin(), pt_c.end(), h_points) == pt_c.end()) pt_c.push_back(h_points);
  std::vector<std::pair<std::size_t, std::size_t>> an_c;  // total words, samples per frame
  {
    const auto* used = P("ANALOG", "USED");
    const auto* arate = P("ANALOG", "RATE");
    if (used && !used->numbers.empty()) {
      const auto ch = used->count_value(0);
      std::size_t spf = 0;
      if (ch > 0 && arate && !arate->numbers.empty() && std::isfinite(arate->numbers[0]) &&
          arate->numbers[0] > 0) {
        const double ratio = arate->numbers[0] / f.frame_rate;
        if (ratio < 65536) spf = static_cast<std::size_t>(std::llround(ratio));
      }
      if (ch == 0 || spf > 0) an_c.emplace_back(ch * spf, spf);
    }
    const std::size_t hspf = h_spf > 0 ? h_spf : (h_analog > 0 ? 1 : 0);
    bool have = false;
    for (const auto& a : an_c) have = have || a.first == h_analog;
    if (!have) an_c.emplace_back(h_analog, hspf);
  }
  const Layout* chosen = nullptr;
  std::vector<Layout> layouts;
  for (auto np : pt_c)
    for (const auto& an : an_c)
      for (std::size_t i = 0; i < ds_c.size(); ++i)
        layouts.push_back(Layout{ds_c[i], np, an.first, an.second, ds_src[i]});
  auto valid = [&](const Layout& l) {
    return l.ds > ps && (l.ds - 1) * 512 >= params_end && (l.ds - 1) * 512 <= size;
  };
  auto consistent = [&](const Layout& l) {
    const std::uint64_t bpf = (std::uint64_t(l.points) * 4 + l.analog) * ws;
    const std::uint64_t avail = size - (l.ds - 1) * 512;
    const std::uint64_t need = bpf * n_frames;
    return avail >= need && avail - need < 512;
  };
  for (const auto& l : layouts)
    if (valid(l) && consistent(l)) {
      chosen = &l;
      break;
    }
  if (!chosen)
    for (const auto& l : layouts)
      if (valid(l)) {
        chosen = &l;
        break;
      }
  if (!chosen)
    in.fail("c3d.data_start", 16,
            "expected a data start block after the parameter section (which ends at byte " +
                std::to_string(params_end) + ") and inside the file (" + std::to_string(size) +
                " bytes); header word 9 says " + std::to_string(h_ds) +
                (ds_c.size() > 1 ? ", POINT:DATA_START says " + std::to_string(ds_c[1]) : std::string()));
  if (ds_c.size() > 1)
    f.warnings.push_back("header data start block " + std::to_string(h_ds) +
                         " and POINT:DATA_START " + std::to_string(ds_c[1]) + " disagree; used " +
                         std::to_string(chosen->ds) + " (" + chosen->ds_source + ")");
  f.data_start_block = static_cast<Index>(chosen->ds);
  f.data_start_source = chosen->ds_source;
  f.point_count = static_cast<Index>(chosen->points);
  f.analog_words_per_frame = static_cast<Index>(chosen->analog);
  f.analog_samples_per_frame = static_cast<Index>(chosen->spf);
  f.analog_channels = chosen->spf ? static_cast<Index>(chosen->analog / chosen->spf) : 0;

  // Labels: LABELS, LABELS2, LABELS3 ... concatenated; the first point_count are used.
  for (int k = 1;; ++k) {
    const std::string pname = k == 1 ? "LABELS" : "LABELS" + std::to_string(k);
    const auto* p = P("POINT", pname.c_str());
    if (!p) break;
    for (const auto& s : p->strings) f.labels.push_back(s);
  }
  f.labels.resize(static_cast<std::size_t>(f.point_count));

  // Data section.
  const std::size_t ds_byte = (chosen->ds - 1) * 512;
  const std::uint64_t bpf = (std::uint64_t(chosen->points) * 4 + chosen->analog) * ws;
  const std::uint64_t avail = size - ds_byte;
  std::uint64_t n_read = n_frames;
  if (bpf > 0 && avail / bpf < n_frames) {
    n_read = avail / bpf;
    const std::string what = "expected " + std::to_string(n_frames) + " frames of " +
                             std::to_string(bpf) + " bytes from byte " + std::to_string(ds_byte) +
                             ", the file holds only " + std::to_string(n_read) + " complete frames";
    if (options.truncated_data == C3DTruncatedData::refuse || n_read == 0)
      in.fail("c3d.truncated_data", static_cast<std::size_t>(ds_byte + n_read * bpf), what);
    f.truncated = true;
    f.warnings.push_back("file holds only " + std::to_string(n_read) + " complete frames of " +
                         std::to_string(n_frames));
  }
  f.trailing_bytes = static_cast<std::size_t>(avail - n_read * bpf);
  const Index T = static_cast<Index>(n_read);
  const Index M = f.point_count;
  f.last_frame = f.first_frame + T - 1;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  long long out_of_range = 0;  // valid samples beyond max_coordinate_mm (see within_range)
  f.positions.setConstant(T, 3 * M, nan);
  f.residuals.setConstant(T, M, -1);
  f.camera_masks.setConstant(T, M, -1);
  const double abs_scale = std::abs(f.scale);
  for (Index t = 0; t < T; ++t) {
    const std::size_t frame = ds_byte + static_cast<std::size_t>(t) * static_cast<std::size_t>(bpf);
    for (Index m = 0; m < M; ++m) {
      const std::size_t q = frame + static_cast<std::size_t>(m) * 4 * ws;
      double xyz[3];
      long long word;  // the 4th word, as the integer it encodes
      if (f.float_storage) {
        for (int a = 0; a < 3; ++a) xyz[a] = in.f32(q + 4 * a);
        const double w = in.f32(q + 12);
        if (std::isnan(w)) word = -1;
        else if (w >= 65536) word = 65536;  // too large for 16 bits: valid, residual 0
        else if (w <= -1) word = -1;
        else word = static_cast<long long>(w);  // truncation toward zero
        if (word >= 32768 && word <= 65535) word = -1;  // negative as a 16-bit word
      } else {
        for (int a = 0; a < 3; ++a) xyz[a] = in.s16(q + 2 * a) * f.scale;
        word = in.s16(q + 6);
      }
      if (word < 0) continue;  // invalid: NaN, residual -1, mask -1
      for (int a = 0; a < 3; ++a)
        if (std::isinf(xyz[a]))  // a Capture holds no infinity (validate_capture)
          in.fail("c3d.infinite", q + std::size_t(a) * ws,
                  "expected a finite coordinate for point " + std::to_string(m + 1) + " at frame " +
                      std::to_string(t + 1) + " of the data section, got " + (xyz[a] > 0 ? "+inf" : "-inf"));
      const long long w16 = word > 65535 ? 0 : word;
      f.residuals(t, m) = static_cast<double>(w16 & 0xFF) * abs_scale * f.mm_per_unit;
      f.camera_masks(t, m) = static_cast<int>((w16 >> 8) & 0xFF);
      for (int a = 0; a < 3; ++a) f.positions(t, 3 * m + a) = xyz[a] * f.mm_per_unit;
      if (!f.within_range(t, m)) ++out_of_range;
    }
  }
  if (out_of_range > 0)
    f.warnings.push_back(std::to_string(out_of_range) + " sample(s) with a valid residual lie beyond +-1e12 mm: "
                         "missing in the capture");
  return f;
}

/// Reads a C3D file with its header facts and parameter tree. Throws io_error, parse_error.
inline C3DFile read_c3d_file(const std::string& path, const C3DReadOptions& options = {}) {
  return parse_c3d_file(read_file(path), path, options);
}

/// Parses C3D bytes as a capture (positions [T, 3*M] in mm, NaN = missing; see
/// C3DFile::to_capture) with the file's warnings; `name` names the source in messages.
/// Throws parse_error.
inline CaptureReadResult parse_c3d(const std::string& bytes, const std::string& name,
                                   const C3DReadOptions& options = {}) {
  C3DFile f = parse_c3d_file(bytes, name, options);
  return {f.to_capture(), std::move(f.warnings)};
}

/// Reads a C3D file as a capture with the file's warnings (see parse_c3d). Throws io_error,
/// parse_error.
inline CaptureReadResult read_c3d(const std::string& path, const C3DReadOptions& options = {}) {
  return parse_c3d(read_file(path), path, options);
}

// ------------------------------------------------------------------------------------------
// Writer
// ------------------------------------------------------------------------------------------

/// How write_c3d stores a capture. The file is always Intel (processor 84).
struct C3DWriteOptions {
  /// POINT:SCALE. Negative (default = -1): float storage, |scale| is the unit of the
  /// residual byte. Positive: int16 storage, one count = scale (in `units`); coordinates
  /// that do not fit 16 bits are refused.
  double scale = -1.0;
  /// POINT:UNITS: "mm" (default), "cm" or "m". Coordinates are converted from mm.
  std::string units = "mm";
  /// First frame number (header word 4), 0..65535 (0 only with at least one frame). default = 1
  Index first_frame = 1;
  /// [T, M] camera masks (0..127) for present samples, or empty (masks 0).
  Eigen::MatrixXi camera_masks;

  /// The options that reproduce `file` exactly: its scale (storage), units, first frame
  /// and camera masks.
  static C3DWriteOptions like(const C3DFile& file) {
    C3DWriteOptions o;
    o.scale = file.scale;
    o.units = file.mm_per_unit == 1000 ? "m" : file.mm_per_unit == 10 ? "cm" : "mm";
    o.first_frame = file.first_frame;
    o.camera_masks = file.camera_masks;
    return o;
  }
};

namespace detail {

class C3DOut {
 public:
  std::string b;
  void u8(int v) { b.push_back(static_cast<char>(static_cast<std::uint8_t>(v))); }
  void u16(unsigned v) {
    u8(static_cast<int>(v & 0xFF));
    u8(static_cast<int>((v >> 8) & 0xFF));
  }
  void f32(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    u16(u & 0xFFFF);
    u16(u >> 16);
  }
  void put_u16(std::size_t pos, unsigned v) {
    b[pos] = static_cast<char>(v & 0xFF);
    b[pos + 1] = static_cast<char>((v >> 8) & 0xFF);
  }
  void put_f32(std::size_t pos, float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    put_u16(pos, u & 0xFFFF);
    put_u16(pos + 2, u >> 16);
  }
  void group(int id, const std::string& name, const std::string& desc) {
    u8(static_cast<int>(name.size()));
    u8(-id);
    b += name;
    u16(static_cast<unsigned>(3 + desc.size()));
    u8(static_cast<int>(desc.size()));
    b += desc;
  }
  /// A parameter record; `data` holds the element bytes already encoded.
  void param(int gid, const std::string& name, int type, const std::vector<int>& dims,
             const std::string& data, bool last = false) {
    u8(static_cast<int>(name.size()));
    u8(gid);
    b += name;
    u16(last ? 0u : static_cast<unsigned>(2 + 1 + 1 + dims.size() + data.size() + 1));
    u8(type);
    u8(static_cast<int>(dims.size()));
    for (int d : dims) u8(d);
    b += data;
    u8(0);  // no description
  }
  static std::string i16s(const std::vector<long long>& v) {
    C3DOut o;
    for (auto x : v) o.u16(static_cast<unsigned>(x & 0xFFFF));
    return o.b;
  }
  static std::string f32s(const std::vector<float>& v) {
    C3DOut o;
    for (auto x : v) o.f32(x);
    return o.b;
  }
};

}  // namespace detail

/// The bytes of a C3D file holding `capture` (positions [T, 3*M] in mm, NaN = missing;
/// residuals [T, M] in mm or empty). Gaps are written as x = y = z = 0 with the standard
/// invalid 4th word -1. A present sample's 4th word is camera mask x 256 + residual byte,
/// residual byte = round(residual / (|scale| x unit)) clamped to 0..255 (0 when the capture
/// has no residuals or a negative one). Labels longer than 255 characters are refused; more
/// than 255 labels go to LABELS2, LABELS3 ... (each record also kept under 32 KB).
/// Throws invalid_input.
inline std::string format_c3d(const Capture& capture, const C3DWriteOptions& options = {}) {
  validate_capture(capture);
  const Index T = capture.frames();
  const Index M = capture.markers();
  const std::string where = "write_c3d('" + capture.source + "')";
  double mm_per_unit = 0;
  if (options.units == "mm") mm_per_unit = 1;
  else if (options.units == "cm") mm_per_unit = 10;
  else if (options.units == "m") mm_per_unit = 1000;
  else throw invalid_input("c3d.write.units", where + ": units must be mm, cm or m, got '" + options.units + "'");
  const float scale = static_cast<float>(options.scale);
  if (!std::isfinite(scale) || scale == 0)
    throw invalid_input("c3d.write.scale", where + ": scale must be finite and non-zero, got " +
                                                std::to_string(options.scale));
  // The header's frame numbers are 16-bit; 1 is the norm, 0 occurs in real files (and is
  // written back as read). An empty capture is written as last = first - 1, which first
  // frame 0 cannot express.
  if (options.first_frame < 0 || options.first_frame > 65535)
    throw invalid_input("c3d.write.first_frame",
                        where + ": first_frame must be in 0..65535, got " + std::to_string(options.first_frame));
  if (options.first_frame == 0 && T == 0)
    throw invalid_input("c3d.write.first_frame",
                        where + ": a capture with no frames cannot start at frame 0 (the header would say "
                                "last frame = -1); use first_frame >= 1");
  if (M > 65535)
    throw invalid_input("c3d.write.too_many_points", where + ": a C3D holds at most 65535 points, got " + std::to_string(M));
  if (static_cast<std::uint64_t>(T) > detail::c3d_max_frames)
    throw invalid_input("c3d.write.too_many_frames", where + ": too many frames (" + std::to_string(T) + ")");
  if (options.camera_masks.size() != 0 &&
      (options.camera_masks.rows() != T || options.camera_masks.cols() != M))
    throw invalid_input("c3d.write.camera_masks",
                        where + ": camera_masks is " + std::to_string(options.camera_masks.rows()) + "x" +
                            std::to_string(options.camera_masks.cols()) + ", expected " +
                            std::to_string(T) + "x" + std::to_string(M));
  const bool floats = scale < 0;
  const double abs_scale = std::abs(static_cast<double>(scale));
  const double rate = capture.frame_rate;

  // Labels: width = longest name; at most 255 per parameter and 32000 bytes per record.
  std::size_t width = 1;
  for (const auto& n : capture.marker_names) {
    if (n.size() > 255)
      throw invalid_input("c3d.write.label", where + ": label '" + n.substr(0, 40) +
                                                 "...' is longer than 255 characters");
    width = std::max(width, n.size());
  }
  const std::size_t per_param = std::max<std::size_t>(1, std::min<std::size_t>(255, 32000 / width));

  const std::uint64_t last = static_cast<std::uint64_t>(options.first_frame) + T - 1;
  auto build_params = [&](unsigned data_start) {
    detail::C3DOut o;
    o.u8(1);
    o.u8(0x50);
    o.u8(0);  // block count, patched below
    o.u8(84);
    o.group(1, "POINT", "3-D point parameters");
    o.param(1, "USED", 2, {}, detail::C3DOut::i16s({static_cast<long long>(M)}));
    if (T <= 65535) o.param(1, "FRAMES", 2, {}, detail::C3DOut::i16s({static_cast<long long>(T)}));
    else o.param(1, "FRAMES", 4, {}, detail::C3DOut::f32s({static_cast<float>(T)}));
    o.param(1, "DATA_START", 2, {}, detail::C3DOut::i16s({static_cast<long long>(data_start)}));
    o.param(1, "SCALE", 4, {}, detail::C3DOut::f32s({scale}));
    o.param(1, "RATE", 4, {}, detail::C3DOut::f32s({static_cast<float>(rate)}));
    o.param(1, "UNITS", -1, {static_cast<int>(options.units.size())}, options.units);
    for (std::size_t k = 0, start = 0; start < capture.marker_names.size() || k == 0; ++k, start += per_param) {
      const std::size_t n = std::min(per_param, capture.marker_names.size() - start);
      std::string data;
      for (std::size_t i = start; i < start + n; ++i) {
        std::string s = capture.marker_names[i];
        s.resize(width, ' ');
        data += s;
      }
      o.param(1, k == 0 ? "LABELS" : "LABELS" + std::to_string(k + 1), -1,
              {static_cast<int>(width), static_cast<int>(n)}, data);
      if (capture.marker_names.empty()) break;
    }
    o.group(2, "ANALOG", "Analog data parameters");
    o.param(2, "USED", 2, {}, detail::C3DOut::i16s({0}));
    o.param(2, "RATE", 4, {}, detail::C3DOut::f32s({static_cast<float>(rate)}));
    o.group(3, "TRIAL", "Trial parameters");
    const std::uint64_t ff = static_cast<std::uint64_t>(options.first_frame);
    o.param(3, "ACTUAL_START_FIELD", 2, {2},
            detail::C3DOut::i16s({static_cast<long long>(ff & 0xFFFF), static_cast<long long>(ff >> 16)}));
    const std::uint64_t lf = T > 0 ? last : ff - 1;  // end < start: no frames
    o.param(3, "ACTUAL_END_FIELD", 2, {2},
            detail::C3DOut::i16s({static_cast<long long>(lf & 0xFFFF), static_cast<long long>(lf >> 16)}),
            /*last=*/true);
    const std::size_t blocks = (o.b.size() + 511) / 512;
    o.b.resize(blocks * 512, '\0');
    o.b[2] = static_cast<char>(std::min<std::size_t>(blocks, 255));
    return o.b;
  };
  std::string params = build_params(0);
  const std::size_t data_start = 2 + params.size() / 512;
  if (data_start > 65535)
    throw invalid_input("c3d.write.too_many_labels", where + ": the parameter section is too large");
  params = build_params(static_cast<unsigned>(data_start));

  detail::C3DOut out;
  out.b.assign(512, '\0');
  out.b[0] = 2;
  out.b[1] = 0x50;
  out.put_u16(2, static_cast<unsigned>(M));
  out.put_u16(4, 0);
  out.put_u16(6, static_cast<unsigned>(options.first_frame));
  out.put_u16(8, static_cast<unsigned>(T == 0 ? options.first_frame - 1 : std::min<std::uint64_t>(last, 65535)));
  out.put_u16(10, 0);
  out.put_f32(12, scale);
  out.put_u16(16, static_cast<unsigned>(data_start));
  out.put_u16(18, 0);
  out.put_f32(20, static_cast<float>(rate));
  out.b += params;
  out.b.reserve(out.b.size() + static_cast<std::size_t>(T * M) * (floats ? 16 : 8));
  for (Index t = 0; t < T; ++t) {
    for (Index m = 0; m < M; ++m) {
      if (!capture.present(t, m)) {
        if (floats) {
          for (int a = 0; a < 3; ++a) out.f32(0.0f);
          out.f32(-1.0f);
        } else {
          for (int a = 0; a < 3; ++a) out.u16(0);
          out.u16(0xFFFF);
        }
        continue;
      }
      long long byte = 0;
      if (capture.residuals.size() != 0) {
        const double r = capture.residuals(t, m);
        if (r > 0) {  // clamp before rounding: llround of a huge residual (1e37) is LLONG_MIN
          const double steps = r / (abs_scale * mm_per_unit);
          byte = steps >= 255 ? 255 : std::llround(steps);
        }
      }
      long long mask = 0;
      if (options.camera_masks.size() != 0) {
        mask = options.camera_masks(t, m);
        if (mask < 0 || mask > 127)
          throw invalid_input("c3d.write.camera_masks",
                              where + ": camera mask of marker '" + capture.marker_names[std::size_t(m)] +
                                  "' at frame " + std::to_string(t) + " is " + std::to_string(mask) +
                                  ", expected 0..127 for a present sample");
      }
      const long long word = mask * 256 + byte;
      for (int a = 0; a < 3; ++a) {
        const double v = capture.positions(t, 3 * m + a) / mm_per_unit;
        if (floats) {
          const float fv = static_cast<float>(v);
          if (!std::isfinite(fv))
            throw invalid_input("c3d.write.range", where + ": coordinate " + std::to_string(v) +
                                                       " does not fit a float");
          out.f32(fv);
        } else {
          const double q = std::round(v / static_cast<double>(scale));
          if (!(q >= -32768 && q <= 32767))
            throw invalid_input("c3d.write.range",
                                where + ": coordinate " + std::to_string(v) + " of marker '" +
                                    capture.marker_names[std::size_t(m)] + "' at frame " +
                                    std::to_string(t) + " does not fit int16 storage with scale " +
                                    std::to_string(scale));
          out.u16(static_cast<unsigned>(static_cast<long long>(q) & 0xFFFF));
        }
      }
      if (floats) out.f32(static_cast<float>(word));
      else out.u16(static_cast<unsigned>(word));
    }
  }
  return out.b;
}

/// Writes `capture` to a C3D file at `path` (through a temporary file and a rename).
/// Throws invalid_input, io_error.
inline void write_c3d(const std::string& path, const Capture& capture,
                      const C3DWriteOptions& options = {}) {
  write_file(path, format_c3d(capture, options));
}

/// The bytes of `file` with its own storage, scale, units, first frame and camera masks:
/// parse_c3d_file of them gives file.to_capture() exactly.
inline std::string format_c3d(const C3DFile& file) {
  return format_c3d(file.to_capture(), C3DWriteOptions::like(file));
}

/// Writes `file` back as format_c3d(file) does: read_c3d_file(path).to_capture() then equals
/// file.to_capture() exactly.
inline void write_c3d(const std::string& path, const C3DFile& file) { write_file(path, format_c3d(file)); }

}  // namespace io
}  // namespace optimark
