// Maya ASCII (.ma) reader for baked marker animation: transform nodes whose translate
// attributes are driven by animCurveTL curves.
//
// Usage:
//   optimark::Capture c = optimark::io::read_maya_ascii("JawMoCap.ma").capture;   // mm, 60 Hz
//   optimark::io::MayaAsciiTake take = optimark::io::read_maya_ascii_take("JawMoCap.ma");
//   take.key_times[f]  // Maya time of frame f, take.time_unit == "film", ...
// From memory: parse_maya_ascii(text, name) / parse_maya_ascii_take(text, name). There is no
// writer. The reader has no warnings (CaptureReadResult::warnings stays empty): what it
// cannot map exactly is a parse_error.
//
// What is read (everything else is skipped):
//   * `currentUnit -l <linear> -t <time>`: linear mm/cm/m/in/ft/yd (and their long names);
//     time game 15, film 24, pal 25, ntsc 30, show 48, palf 50, ntscf 60, millisec 1000,
//     sec 1, min 1/60, hour 1/3600, and "<N>fps" / "<N>df" (e.g. 23.976fps, 60fps, 29.97df).
//     Maya's defaults (cm, film) apply when the statement is absent.
//   * `createNode transform -n "<name>" [-p "<parent>"]` and its `setAttr ".t" -type
//     "double3" x y z` / `".tx"` / `".ty"` / `".tz"`. A parent with a non-identity rotation,
//     scale, shear or joint orient (`.r`, `.s`, `.sh`, `.jo`; pivots do not matter without
//     them) is refused: only the translations of the parent chain are applied.
//     A transform, joint or curve without a name (`-n`) is refused (maya.unnamed_node).
//   * `createNode animCurveTL -n "<curve>"` with `setAttr -s N ".ktv"` and
//     `setAttr ".ktv[a:b]" t_a v_a ... t_b v_b` chunks (a single `.ktv[a]` too).
//   * `connectAttr "<curve>.o" "<transform>.tx"` (also `.output`, `.translateX`, `.t.tx`,
//     and `|`-separated DAG paths). Curves are mapped to markers through these lines only,
//     never through the curve names.
//
// Markers: the transforms that have at least one translate axis connected to an animCurveTL,
// in the order of their createNode statements. An axis without a curve keeps its static
// translate value at every frame.
//
// Time -> frame mapping: the key times of all connected curves are merged (times within
// 1e-6 time units of each other are one time). Their smallest spacing `step` defines a
// uniform grid t_f = t_0 + f * step from the first to the last key time; every key time must
// lie on that grid (within 1e-3 step), otherwise parse_error. Frame f is grid time t_f; a
// marker with no key at t_f on one of its curves is missing (NaN) at frame f. The frame rate
// is (time units per second) / step, snapped to a multiple of 0.001 Hz when within 1e-9 of
// it: AnimFace's film-time keys at 0, 0.4, 0.8, ... give 24 / 0.4 = 60 Hz. Curves are baked
// (a key per sample), so no interpolation is ever done. A grid more than 64 times longer
// than the number of distinct key times (a stray key far away) is refused.
//
// Truncation: the file must end with Maya's closing comment "// End of <file>.ma"; a file
// cut anywhere else is a parse_error (maya.truncated).
//
// Positions: world translation = curve (or static) value + the translations of every
// ancestor transform, converted from the linear unit to mm.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "capture_read_result.hpp"
#include "detail/file_io.hpp"

namespace optimark {
namespace io {

/// A Maya ASCII take and how its time was mapped to frames.
struct MayaAsciiTake {
  Capture capture;                 ///< positions [T, 3*M] mm, NaN = missing key
  std::vector<double> key_times;   ///< size T: Maya time (in `time_unit`) of each frame
  std::string linear_unit = "centimeter";  ///< as in currentUnit -l
  std::string time_unit = "film";          ///< as in currentUnit -t
  double units_per_second = 24;            ///< time units per second (film: 24)
  double mm_per_unit = 10;                 ///< linear unit in mm
};

namespace detail {

struct MaToken {
  std::string text;
  bool quoted = false;
  std::size_t line = 0;
};

/// Splits Maya ASCII text into statements of tokens (`;` outside strings ends one).
class MaLexer {
 public:
  MaLexer(const std::string& text, const std::string& name) : s_(text), name_(name) {}

  /// The next statement's tokens; false at end of input.
  bool next(std::vector<MaToken>& out) {
    out.clear();
    while (true) {
      skip_space();
      if (i_ >= s_.size()) {
        if (!out.empty())
          throw parse_error("maya.truncated", name_, "line " + std::to_string(out[0].line),
                            "expected ';' to end the statement starting '" + out[0].text +
                                "', found the end of the file");
        return false;
      }
      const char c = s_[i_];
      if (c == ';') {
        ++i_;
        if (out.empty()) continue;
        return true;
      }
      if (c == '/' && i_ + 1 < s_.size() && s_[i_ + 1] == '/') {  // comment to end of line
        while (i_ < s_.size() && s_[i_] != '\n') ++i_;
        continue;
      }
      MaToken t;
      t.line = line_;
      if (c == '"') {
        t.quoted = true;
        ++i_;
        while (true) {
          if (i_ >= s_.size())
            throw parse_error("maya.truncated", name_, "line " + std::to_string(t.line),
                              "expected '\"' to close the string, found the end of the file");
          const char d = s_[i_++];
          if (d == '"') break;
          if (d == '\n') ++line_;
          if (d == '\\' && i_ < s_.size()) {
            const char e = s_[i_++];
            t.text.push_back(e == 'n' ? '\n' : e == 't' ? '\t' : e);
            continue;
          }
          t.text.push_back(d);
        }
      } else {
        while (i_ < s_.size()) {
          const char d = s_[i_];
          if (d == ';' || d == '"' || d == ' ' || d == '\t' || d == '\n' || d == '\r') break;
          t.text.push_back(d);
          ++i_;
        }
      }
      out.push_back(std::move(t));
    }
  }

 private:
  void skip_space() {
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\n') ++line_;
      else if (c != ' ' && c != '\t' && c != '\r') break;
      ++i_;
    }
  }
  const std::string& s_;
  std::string name_;
  std::size_t i_ = 0;
  std::size_t line_ = 1;
};

inline std::string ma_last_component(const std::string& path) {
  const auto p = path.rfind('|');
  return p == std::string::npos ? path : path.substr(p + 1);
}

}  // namespace detail

/// Parses Maya ASCII text (see the rules at the top of this header). `name` is used in
/// messages. Throws parse_error.
inline MayaAsciiTake parse_maya_ascii_take(const std::string& text, const std::string& name) {
  using detail::MaToken;
  struct Transform {
    std::string name, parent;
    double t[3] = {0, 0, 0};
    bool rotated_or_scaled = false;
    std::size_t line = 0;
    std::string curve[3];  // connected animCurveTL per axis
  };
  struct Curve {
    std::vector<double> times, values;
    std::vector<char> set;
    long long declared = -1;
    std::size_t line = 0;
  };
  MayaAsciiTake take;
  std::vector<Transform> transforms;
  std::unordered_map<std::string, std::size_t> transform_index;
  std::unordered_map<std::string, Curve> curves;
  enum class Current { none, transform, curve } current = Current::none;
  std::string current_name;
  std::vector<std::pair<std::string, std::string>> connections;  // source, destination
  std::vector<std::size_t> connection_lines;

  auto fail = [&](std::size_t line, const std::string& id, const std::string& what) -> void {
    throw parse_error(id, name, "line " + std::to_string(line), what);
  };
  auto number = [&](const MaToken& t, const std::string& what) {
    const char* b = t.text.c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (t.quoted || e == b || *e != '\0' || !std::isfinite(v))
      fail(t.line, "maya.bad_number", "expected " + what + ", got '" + t.text + "'");
    return v;
  };

  {
    // Maya ends every .ma file with "// End of <name>.ma": without it the file is truncated
    // (a cut between statements would otherwise silently lose curves or connections).
    std::size_t end = text.size();
    while (end > 0 && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
    const std::size_t start = text.rfind('\n', end == 0 ? 0 : end - 1);
    const std::size_t first = start == std::string::npos ? 0 : start + 1;
    if (text.compare(first, 9, "// End of") != 0) {
      const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n')) + 1;
      throw parse_error("maya.truncated", name, "line " + std::to_string(lines),
                        "expected the closing comment '// End of <file>.ma' as the last line; "
                        "the file is truncated");
    }
  }
  detail::MaLexer lex(text, name);
  std::vector<MaToken> st;
  while (lex.next(st)) {
    const std::string& cmd = st[0].text;
    const std::size_t line = st[0].line;
    if (cmd == "currentUnit") {
      for (std::size_t k = 1; k + 1 < st.size(); ++k) {
        const std::string& flag = st[k].text;
        const std::string& v = st[k + 1].text;
        if (flag == "-l" || flag == "-linear") {
          static const std::map<std::string, double> lin = {
              {"mm", 1}, {"millimeter", 1}, {"cm", 10}, {"centimeter", 10}, {"m", 1000},
              {"meter", 1000}, {"in", 25.4}, {"inch", 25.4}, {"ft", 304.8}, {"foot", 304.8},
              {"yd", 914.4}, {"yard", 914.4}, {"km", 1e6}, {"kilometer", 1e6}};
          const auto it = lin.find(v);
          if (it == lin.end())
            fail(st[k + 1].line, "maya.unit", "expected a linear unit (mm, cm, m, in, ft, yd), got '" + v + "'");
          take.linear_unit = v;
          take.mm_per_unit = it->second;
          ++k;
        } else if (flag == "-t" || flag == "-time") {
          static const std::map<std::string, double> tim = {
              {"game", 15}, {"film", 24}, {"pal", 25}, {"ntsc", 30}, {"show", 48},
              {"palf", 50}, {"ntscf", 60}, {"millisec", 1000}, {"sec", 1},
              {"min", 1.0 / 60}, {"hour", 1.0 / 3600}};
          double ups = 0;
          const auto it = tim.find(v);
          if (it != tim.end()) ups = it->second;
          else {
            std::size_t suffix = v.size() >= 3 && v.compare(v.size() - 3, 3, "fps") == 0 ? 3
                                 : v.size() >= 2 && v.compare(v.size() - 2, 2, "df") == 0 ? 2 : 0;
            if (suffix) {
              const std::string num = v.substr(0, v.size() - suffix);
              char* e = nullptr;
              const double r = std::strtod(num.c_str(), &e);
              if (!num.empty() && e && *e == '\0' && std::isfinite(r) && r > 0) ups = r;
            }
          }
          if (!(ups > 0))
            fail(st[k + 1].line, "maya.unit", "expected a time unit (film, ntsc, pal, 60fps, ...), got '" + v + "'");
          take.time_unit = v;
          take.units_per_second = ups;
          ++k;
        }
      }
      current = Current::none;
    } else if (cmd == "createNode") {
      std::string type = st.size() > 1 ? st[1].text : "";
      std::string node, parent;
      for (std::size_t k = 2; k + 1 < st.size(); ++k) {
        if (st[k].text == "-n" || st[k].text == "-name") node = st[++k].text;
        else if (st[k].text == "-p" || st[k].text == "-parent") parent = st[++k].text;
      }
      current = Current::none;
      // A node read here must have a name: markers are named by their transforms, and
      // curves and transforms are matched by name (an empty one would match `connectAttr
      // "c.o" ".tx"`, and give a marker without a name).
      if ((type == "transform" || type == "joint" || type == "animCurveTL") && node.empty())
        fail(line, "maya.unnamed_node", "expected createNode " + type + " -n \"<name>\", got no name");
      if (type == "transform" || type == "joint") {
        Transform tr;
        tr.name = node;
        tr.parent = detail::ma_last_component(parent);
        tr.line = line;
        if (!transform_index.count(node)) {
          transform_index[node] = transforms.size();
          transforms.push_back(tr);
        }
        current = Current::transform;
        current_name = node;
      } else if (type == "animCurveTL") {
        if (curves.count(node)) fail(line, "maya.duplicate", "curve '" + node + "' is created twice");
        Curve c;
        c.line = line;
        curves[node] = c;
        current = Current::curve;
        current_name = node;
      }
    } else if (cmd == "setAttr" && current != Current::none) {
      // setAttr [-s N] [-k on] [-type "t"] ".attr" values...
      long long size = -1;
      std::string attr;
      std::size_t k = 1;
      std::vector<const MaToken*> values;
      for (; k < st.size(); ++k) {
        const MaToken& t = st[k];
        if (!t.quoted && !t.text.empty() && t.text[0] == '-' &&
            !(t.text.size() > 1 && (std::isdigit(static_cast<unsigned char>(t.text[1])) || t.text[1] == '.'))) {
          if (t.text == "-s" || t.text == "-size") {
            if (k + 1 >= st.size()) fail(t.line, "maya.syntax", "expected a size after -s");
            const double sz = number(st[++k], "a size after -s");
            if (!(sz >= 0 && sz <= static_cast<double>(text.size())))
              fail(st[k].line, "maya.too_large", "expected a size that fits the file, got " + st[k].text);
            size = static_cast<long long>(sz);
          } else if (t.text == "-type" || t.text == "-typ" || t.text == "-k" || t.text == "-l" ||
                     t.text == "-cb" || t.text == "-ca" || t.text == "-c") {
            ++k;  // flag with an argument
          }
          continue;
        }
        if (attr.empty() && t.quoted) { attr = t.text; continue; }
        values.push_back(&t);
      }
      if (current == Current::transform) {
        Transform& tr = transforms[transform_index[current_name]];
        auto set_axis = [&](int a, const MaToken* v) { tr.t[a] = number(*v, "a translation value"); };
        if (attr == ".t" || attr == ".translate") {
          if (values.size() != 3) fail(line, "maya.syntax", "expected 3 values for " + attr);
          for (int a = 0; a < 3; ++a) set_axis(a, values[std::size_t(a)]);
        } else if (attr == ".tx" || attr == ".ty" || attr == ".tz") {
          if (values.size() != 1) fail(line, "maya.syntax", "expected 1 value for " + attr);
          set_axis(attr[2] - 'x', values[0]);
        } else if (attr == ".r" || attr == ".rotate" || attr == ".rx" || attr == ".ry" ||
                   attr == ".rz" || attr == ".s" || attr == ".scale" || attr == ".sx" ||
                   attr == ".sy" || attr == ".sz" || attr == ".sh" || attr == ".jo") {
          double identity = (attr[1] == 's' && attr != ".sh") ? 1 : 0;
          for (const auto* v : values)
            if (number(*v, "a value of " + attr) != identity) tr.rotated_or_scaled = true;
        }
      } else {
        Curve& c = curves[current_name];
        if (attr == ".ktv" && size >= 0) {
          if (size > static_cast<long long>(text.size()))
            fail(line, "maya.too_large", "expected a key count that fits the file, got " + std::to_string(size));
          c.declared = size;
          if (c.times.size() < static_cast<std::size_t>(size)) {
            c.times.resize(static_cast<std::size_t>(size));
            c.values.resize(static_cast<std::size_t>(size));
            c.set.resize(static_cast<std::size_t>(size), 0);
          }
        } else if (attr.rfind(".ktv[", 0) == 0) {
          const std::string range = attr.substr(5, attr.size() - 6);
          char* e = nullptr;
          const long long a = std::strtoll(range.c_str(), &e, 10);
          long long b = a;
          if (e && *e == ':') b = std::strtoll(e + 1, &e, 10);
          if (!e || *e != '\0' || attr.back() != ']' || a < 0 || b < a ||
              b >= static_cast<long long>(text.size()))
            fail(line, "maya.syntax", "expected .ktv[a] or .ktv[a:b], got '" + attr + "'");
          const std::size_t n = static_cast<std::size_t>(b - a + 1);
          if (values.size() != 2 * n)
            fail(line, "maya.truncated",
                 "expected " + std::to_string(2 * n) + " numbers (time, value) for " + attr +
                     " of curve '" + current_name + "', got " + std::to_string(values.size()));
          if (c.declared >= 0 && b >= c.declared)
            fail(line, "maya.syntax", attr + " exceeds the declared key count " + std::to_string(c.declared));
          if (static_cast<std::size_t>(b) >= c.times.size()) {
            c.times.resize(static_cast<std::size_t>(b) + 1);
            c.values.resize(static_cast<std::size_t>(b) + 1);
            c.set.resize(static_cast<std::size_t>(b) + 1, 0);
          }
          for (std::size_t i = 0; i < n; ++i) {
            const std::size_t idx = static_cast<std::size_t>(a) + i;
            c.times[idx] = number(*values[2 * i], "a key time");
            c.values[idx] = number(*values[2 * i + 1], "a key value");
            c.set[idx] = 1;
          }
        }
      }
    } else if (cmd == "connectAttr") {
      std::vector<std::string> plugs;
      for (std::size_t k = 1; k < st.size(); ++k)
        if (st[k].quoted) plugs.push_back(st[k].text);
      if (plugs.size() >= 2) {
        connections.emplace_back(plugs[0], plugs[1]);
        connection_lines.push_back(line);
      }
      current = Current::none;
    } else if (cmd != "rename" && cmd != "addAttr" && cmd != "lockNode" && cmd != "setAttr") {
      current = Current::none;  // select, requires, fileInfo, relationship, ...
    }
  }

  // Connections: "<curve>.o" -> "<transform>.tx".
  for (std::size_t i = 0; i < connections.size(); ++i) {
    const auto& src = connections[i].first;
    const auto& dst = connections[i].second;
    const auto sd = src.find('.');
    const auto dd = dst.find('.');
    if (sd == std::string::npos || dd == std::string::npos) continue;
    const std::string cname = detail::ma_last_component(src.substr(0, sd));
    const std::string sattr = src.substr(sd);
    if (!curves.count(cname) || (sattr != ".o" && sattr != ".output")) continue;
    const std::string tname = detail::ma_last_component(dst.substr(0, dd));
    const std::string dattr = dst.substr(dd);
    int axis = -1;
    if (dattr == ".tx" || dattr == ".translateX" || dattr == ".t.tx" || dattr == ".translate.translateX") axis = 0;
    else if (dattr == ".ty" || dattr == ".translateY" || dattr == ".t.ty" || dattr == ".translate.translateY") axis = 1;
    else if (dattr == ".tz" || dattr == ".translateZ" || dattr == ".t.tz" || dattr == ".translate.translateZ") axis = 2;
    if (axis < 0) continue;
    const auto it = transform_index.find(tname);
    if (it == transform_index.end())
      fail(connection_lines[i], "maya.unknown_node",
           "expected a transform node '" + tname + "' for connection from '" + src + "'");
    Transform& tr = transforms[it->second];
    if (!tr.curve[axis].empty())
      fail(connection_lines[i], "maya.duplicate",
           "two curves drive '" + dst + "': '" + tr.curve[axis] + "' and '" + cname + "'");
    tr.curve[axis] = cname;
  }

  // Markers and their keys.
  std::vector<std::size_t> markers;
  for (std::size_t i = 0; i < transforms.size(); ++i)
    if (!transforms[i].curve[0].empty() || !transforms[i].curve[1].empty() || !transforms[i].curve[2].empty())
      markers.push_back(i);
  if (markers.empty())
    throw parse_error("maya.no_markers", name, "",
                      "expected transform nodes animated by animCurveTL curves (connectAttr "
                      "\"<curve>.o\" \"<transform>.tx\"), found none");
  std::vector<double> all;
  for (auto& kv : curves) {
    Curve& c = kv.second;
    for (std::size_t k = 0; k < c.set.size(); ++k)
      if (!c.set[k])
        fail(c.line, "maya.truncated",
             "expected " + std::to_string(c.set.size()) + " keys in curve '" + kv.first +
                 "', key " + std::to_string(k) + " is missing");
  }
  for (std::size_t i : markers)
    for (int a = 0; a < 3; ++a)
      if (!transforms[i].curve[a].empty()) {
        const Curve& c = curves[transforms[i].curve[a]];
        all.insert(all.end(), c.times.begin(), c.times.end());
      }
  std::sort(all.begin(), all.end());
  std::vector<double> times;
  for (double t : all)
    if (times.empty() || t - times.back() > 1e-6) times.push_back(t);
  Index T = 0;
  double t0 = 0, step = 1;
  if (!times.empty()) {
    t0 = times.front();
    if (times.size() > 1) {
      step = std::numeric_limits<double>::infinity();
      for (std::size_t k = 1; k < times.size(); ++k) step = std::min(step, times[k] - times[k - 1]);
      const double span = times.back() - t0;
      // Finite key times can still be further apart than a double holds (-1e308 and 1e308):
      // the span and the frame count would be inf / NaN, and a NaN frame count passes every
      // comparison below, so refuse it first.
      if (!std::isfinite(span))
        throw parse_error("maya.bad_times", name, "",
                          "expected key times on a regular grid; the keys from " + std::to_string(t0) +
                              " to " + std::to_string(times.back()) + " span more than a double holds");
      const double n = std::round(span / step);
      if (!(n + 1 <= 64.0 * static_cast<double>(times.size())))
        throw parse_error("maya.bad_times", name, "",
                          "expected key times on a regular grid; the smallest spacing " +
                              std::to_string(step) + " would give " + std::to_string(n + 1) +
                              " frames for " + std::to_string(times.size()) + " key times");
      step = span / n;  // the grid spacing, averaged over the whole span
      T = static_cast<Index>(n) + 1;
    } else {
      T = 1;
    }
  }
  auto frame_of = [&](double t, std::size_t line, const std::string& curve) -> Index {
    const double f = (t - t0) / step;
    const double r = std::round(f);
    if (std::abs(f - r) > 1e-3)
      fail(line, "maya.bad_times",
           "expected the key times of curve '" + curve + "' on the grid " + std::to_string(t0) +
               " + k * " + std::to_string(step) + ", got time " + std::to_string(t));
    return static_cast<Index>(r);
  };

  const Index M = static_cast<Index>(markers.size());
  Capture& cap = take.capture;
  cap.source = name;
  cap.positions.setConstant(T, 3 * M, std::numeric_limits<double>::quiet_NaN());
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> missing =
      Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(T, M, false);
  for (Index m = 0; m < M; ++m) {
    const Transform& tr = transforms[markers[std::size_t(m)]];
    cap.marker_names.push_back(tr.name);
    // Ancestor translation.
    double offset[3] = {0, 0, 0};
    std::string p = tr.parent;
    for (int depth = 0; !p.empty(); ++depth) {
      const auto it = transform_index.find(p);
      if (it == transform_index.end() || depth > 1000) break;  // parent outside the file
      const Transform& pt = transforms[it->second];
      if (pt.rotated_or_scaled)
        fail(pt.line, "maya.unsupported",
             "parent '" + pt.name + "' of marker '" + tr.name +
                 "' is rotated or scaled; only translated parents are supported");
      for (int a = 0; a < 3; ++a) offset[a] += pt.t[a];
      p = pt.parent;
    }
    for (int a = 0; a < 3; ++a) {
      if (tr.curve[a].empty()) {
        for (Index t = 0; t < T; ++t) cap.positions(t, 3 * m + a) = (tr.t[a] + offset[a]) * take.mm_per_unit;
        continue;
      }
      const Curve& c = curves[tr.curve[a]];
      std::vector<char> has(static_cast<std::size_t>(T), 0);
      for (std::size_t k = 0; k < c.times.size(); ++k) {
        const Index f = frame_of(c.times[k], c.line, tr.curve[a]);
        if (has[std::size_t(f)])
          fail(c.line, "maya.duplicate", "curve '" + tr.curve[a] + "' has two keys at time " + std::to_string(c.times[k]));
        has[std::size_t(f)] = 1;
        cap.positions(f, 3 * m + a) = (c.values[k] + offset[a]) * take.mm_per_unit;
      }
      for (Index t = 0; t < T; ++t)
        if (!has[std::size_t(t)]) missing(t, m) = true;
    }
  }
  for (Index t = 0; t < T; ++t)
    for (Index m = 0; m < M; ++m)
      if (missing(t, m))
        for (int a = 0; a < 3; ++a) cap.positions(t, 3 * m + a) = std::numeric_limits<double>::quiet_NaN();
  // Finite values in the file can still overflow once offsets and the unit are applied
  // (1e308 cm): a Capture holds no infinity (validate_capture), so refuse them here.
  for (Index m = 0; m < M; ++m)
    for (Index t = 0; t < T; ++t)
      for (int a = 0; a < 3; ++a)
        if (std::isinf(cap.positions(t, 3 * m + a)))
          fail(transforms[markers[std::size_t(m)]].line, "maya.bad_number",
               "marker '" + cap.marker_names[std::size_t(m)] + "': its translation at frame " + std::to_string(t) +
                   " overflows a double when converted to mm");
  double rate = take.units_per_second / step;
  const double snapped = std::round(rate * 1000) / 1000;
  if (std::abs(rate - snapped) <= 1e-9 * rate) rate = snapped;
  if (!std::isfinite(rate))
    throw parse_error("maya.bad_times", name, "",
                      "time unit '" + take.time_unit + "' and key spacing " + std::to_string(step) +
                          " give no finite frame rate");
  cap.frame_rate = rate;
  take.key_times.resize(static_cast<std::size_t>(T));
  for (Index t = 0; t < T; ++t) take.key_times[std::size_t(t)] = t0 + static_cast<double>(t) * step;
  detail::require_coordinate_range(take.capture, name);
  return take;
}

/// Reads a Maya ASCII file with its time mapping. Throws io_error, parse_error.
inline MayaAsciiTake read_maya_ascii_take(const std::string& path) {
  return parse_maya_ascii_take(read_file(path), path);
}

/// Parses Maya ASCII text as a capture (positions [T, 3*M] in mm, NaN = missing key), no
/// warnings; `name` names the source in messages. Throws parse_error.
inline CaptureReadResult parse_maya_ascii(const std::string& text, const std::string& name) {
  return {parse_maya_ascii_take(text, name).capture, {}};
}

/// Reads a Maya ASCII file as a capture, no warnings. Throws io_error, parse_error.
inline CaptureReadResult read_maya_ascii(const std::string& path) { return parse_maya_ascii(read_file(path), path); }

}  // namespace io
}  // namespace optimark
