// TRC (Motion Analysis / OpenSim marker trajectories, text) reader and writer.
//
// Usage:
//   optimark::Capture c = optimark::io::read_trc("walk.trc").capture;   // positions in mm
//   optimark::io::write_trc("out.trc", c);                               // tab-separated, mm
// From memory: parse_trc(text, name); to memory: format_trc(c) (the text write_trc writes).
// The reader has no warnings (CaptureReadResult::warnings stays empty): what it cannot read
// exactly is a parse_error.
//
// Data layout: positions [T, 3*M] in mm, column 3*m + a = marker m, axis a; NaN = missing.
//
// The file, line by line (blank lines are skipped anywhere; CRLF or LF; cells are separated
// by tabs, or, on a line without a tab, by runs of spaces):
//   1. "PathFileType  4  (X/Y/Z)  <name>"   (must start with PathFileType)
//   2. header keys:   DataRate CameraRate NumFrames NumMarkers Units OrigDataRate ...
//   3. their values, matched to the keys by position
//   4. "Frame#  Time  <name 1>  [empty] [empty]  <name 2> ..."  the non-empty cells after the
//      first two are the marker names, in order (unique: a repeated name is a parse_error)
//   5. optional "X1 Y1 Z1 X2 ..." axis line (recognised by its first cell matching X<digits>)
//   6. data rows: frame number, time, then x y z per marker. An empty cell, a cell "NaN" and
//      missing trailing cells mean a missing sample (all three coordinates become NaN).
// Units (case-insensitive): mm, cm, m (and millimeters, centimeters, meters); converted to mm.
// The frame rate is DataRate (else CameraRate). NumMarkers, when given, must equal the
// number of names, and NumFrames, when given, the number of data rows: a mismatch is a
// parse_error naming the line (a truncated export is refused, not silently shortened).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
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

namespace detail {

/// Cells of a line: split at tabs when it has one (empty cells kept), else at space runs.
inline std::vector<std::string> trc_cells(const std::string& line) {
  std::vector<std::string> out;
  if (line.find('\t') != std::string::npos) {
    std::size_t start = 0;
    while (true) {
      const std::size_t tab = line.find('\t', start);
      out.push_back(trim(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start)));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    return out;
  }
  return split_words(line, " \r");
}

/// Shortest text that reads back as exactly `v`.
inline std::string trc_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace detail

/// Parses TRC text (see the format notes at the top of this header) as a capture, no warnings.
/// `name` is used in messages. Throws parse_error.
inline CaptureReadResult parse_trc(const std::string& text, const std::string& name) {
  auto fail = [&](std::size_t line, const std::string& id, const std::string& what) {
    throw parse_error(id, name, "line " + std::to_string(line), what);
  };
  // Lines, with their 1-based numbers, blank ones dropped.
  std::vector<std::pair<std::size_t, std::string>> lines;
  {
    std::size_t start = 0, no = 0;
    std::string l;
    while (detail::next_line(text, start, l)) {
      ++no;
      if (!detail::trim(l).empty()) lines.emplace_back(no, l);
    }
  }
  std::size_t k = 0;
  auto need_line = [&](const std::string& what) -> const std::pair<std::size_t, std::string>& {
    if (k >= lines.size()) {
      const std::size_t last = lines.empty() ? 1 : lines.back().first + 1;
      throw parse_error("trc.truncated", name, "line " + std::to_string(last),
                        "expected " + what + ", found the end of the file");
    }
    return lines[k++];
  };
  {
    const auto& l = need_line("the 'PathFileType' line");
    const auto cells = detail::trc_cells(l.second);
    if (cells.empty() || detail::to_lower(cells[0]) != "pathfiletype")
      fail(l.first, "trc.header", "expected the first line to start with 'PathFileType', got '" +
                                      l.second.substr(0, 40) + "'");
  }
  const auto& keys_line = need_line("the header keys line (DataRate CameraRate NumFrames ...)");
  const auto& values_line = need_line("the header values line");
  const auto keys = detail::trc_cells(keys_line.second);
  const auto values = detail::trc_cells(values_line.second);
  double rate = 0, camera_rate = 0;
  long long num_frames = -1, num_markers = -1;
  double mm_per_unit = 0;
  bool have_units = false;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string key = detail::to_lower(keys[i]);
    if (key.empty()) continue;
    const std::string v = i < values.size() ? values[i] : "";
    auto num = [&](const std::string& what) {
      char* e = nullptr;
      const double d = std::strtod(v.c_str(), &e);
      if (v.empty() || *e != '\0' || !std::isfinite(d) || std::abs(d) > 1e15)
        fail(values_line.first, "trc.header", "expected a number for " + what + " (column " +
                                                  std::to_string(i + 1) + "), got '" + v + "'");
      return d;
    };
    if (key == "datarate") rate = num("DataRate");
    else if (key == "camerarate") camera_rate = num("CameraRate");
    else if (key == "numframes" || key == "nummarkers") {
      const char* what = key == "numframes" ? "NumFrames" : "NumMarkers";
      const double d = num(what);
      if (d < 0 || d != std::floor(d))
        fail(values_line.first, "trc.header", std::string("expected a count (a whole number >= 0) for ") + what +
                                                  ", got '" + v + "'");
      (key == "numframes" ? num_frames : num_markers) = static_cast<long long>(d);
    }
    else if (key == "units") {
      const std::string u = detail::to_lower(v);
      have_units = true;
      if (u == "mm" || u == "millimeters" || u == "millimetres") mm_per_unit = 1;
      else if (u == "cm" || u == "centimeters" || u == "centimetres") mm_per_unit = 10;
      else if (u == "m" || u == "meters" || u == "metres") mm_per_unit = 1000;
      else fail(values_line.first, "trc.units", "expected Units mm, cm or m, got '" + v + "'");
    }
  }
  if (!have_units)
    fail(keys_line.first, "trc.header", "expected a 'Units' key in the header keys line");
  if (!(rate > 0)) rate = camera_rate;
  if (!(rate > 0))
    fail(values_line.first, "trc.header", "expected a positive DataRate or CameraRate");

  const auto& names_line = need_line("the 'Frame# Time <marker names>' line");
  std::vector<std::string> names;
  {
    const auto cells = detail::trc_cells(names_line.second);
    if (cells.size() < 2 || detail::to_lower(cells[0]).rfind("frame", 0) != 0)
      fail(names_line.first, "trc.header", "expected the marker line to start with 'Frame#' and 'Time'");
    for (std::size_t i = 2; i < cells.size(); ++i)
      if (!cells[i].empty()) names.push_back(cells[i]);
    // A Capture's names are unique (validate_capture): a repeated one is refused here, with its line.
    std::unordered_map<std::string, std::size_t> first_use;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto ins = first_use.emplace(names[i], i);
      if (!ins.second)
        fail(names_line.first, "trc.duplicate_name", "marker name '" + names[i] + "' is used by markers " +
                                                         std::to_string(ins.first->second + 1) + " and " +
                                                         std::to_string(i + 1));
    }
  }
  if (num_markers >= 0 && static_cast<long long>(names.size()) != num_markers)
    fail(names_line.first, "trc.header", "expected " + std::to_string(num_markers) +
                                             " marker names (NumMarkers), found " + std::to_string(names.size()));
  const std::size_t M = names.size();
  // Optional X1 Y1 Z1 line.
  if (k < lines.size()) {
    const auto cells = detail::trc_cells(lines[k].second);
    for (const auto& c : cells) {
      if (c.empty()) continue;
      if ((c[0] == 'X' || c[0] == 'x') && c.size() > 1 &&
          std::all_of(c.begin() + 1, c.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); }))
        ++k;
      break;
    }
  }
  std::vector<std::vector<double>> rows;
  std::vector<std::size_t> row_lines;
  for (; k < lines.size(); ++k) {
    const auto cells = detail::trc_cells(lines[k].second);
    if (cells.size() > 2 + 3 * M)
      fail(lines[k].first, "trc.row", "expected at most " + std::to_string(2 + 3 * M) +
                                          " cells (Frame#, Time, x y z per marker), got " +
                                          std::to_string(cells.size()));
    std::vector<double> row(3 * M, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t c = 2; c < cells.size(); ++c) {
      const std::string& s = cells[c];
      if (s.empty() || detail::to_lower(s) == "nan") continue;
      char* e = nullptr;
      const double d = std::strtod(s.c_str(), &e);
      if (*e != '\0' || std::isinf(d))
        fail(lines[k].first, "trc.row", "expected a number in column " + std::to_string(c + 1) +
                                            " (marker '" + names[(c - 2) / 3] + "'), got '" + s + "'");
      if (std::isinf(d * mm_per_unit))
        fail(lines[k].first, "trc.row", "column " + std::to_string(c + 1) + " (marker '" + names[(c - 2) / 3] +
                                            "'): " + s + " overflows a double when converted to mm");
      row[c - 2] = d * mm_per_unit;
    }
    rows.push_back(std::move(row));
    row_lines.push_back(lines[k].first);
  }
  if (num_frames >= 0 && static_cast<long long>(rows.size()) != num_frames)
    fail(rows.empty() ? values_line.first : row_lines.back(), "trc.frames",
         "expected " + std::to_string(num_frames) + " data rows (NumFrames), found " +
             std::to_string(rows.size()));
  Capture c;
  c.source = name;
  c.frame_rate = rate;
  c.marker_names = names;
  const Index T = static_cast<Index>(rows.size());
  c.positions.resize(T, static_cast<Index>(3 * M));
  for (Index t = 0; t < T; ++t)
    for (std::size_t m = 0; m < M; ++m) {
      const auto& r = rows[std::size_t(t)];
      const bool present = std::isfinite(r[3 * m]) && std::isfinite(r[3 * m + 1]) && std::isfinite(r[3 * m + 2]);
      for (int a = 0; a < 3; ++a)
        c.positions(t, static_cast<Index>(3 * m) + a) =
            present ? r[3 * m + std::size_t(a)] : std::numeric_limits<double>::quiet_NaN();
    }
  detail::require_coordinate_range(c, name);
  return {std::move(c), {}};
}

/// Reads a TRC file as a capture (positions [T, 3*M] in mm, NaN = missing), no warnings.
/// Throws io_error, parse_error.
inline CaptureReadResult read_trc(const std::string& path) { return parse_trc(read_file(path), path); }

struct TrcWriteOptions {
  /// "mm" (default), "cm" or "m".
  std::string units = "mm";
  /// Number of the first frame (Frame# column). default = 1
  Index first_frame = 1;
};

/// TRC text for `capture` (positions [T, 3*M] mm, NaN = missing): tab-separated, LF line
/// ends, OpenSim's header keys, missing samples as empty cells, numbers in the shortest
/// form that reads back exactly. `file_name` goes on the PathFileType line. Throws
/// invalid_input.
inline std::string format_trc(const Capture& capture, const std::string& file_name = "capture.trc",
                              const TrcWriteOptions& options = {}) {
  validate_capture(capture);
  double mm = 0;
  if (options.units == "mm") mm = 1;
  else if (options.units == "cm") mm = 10;
  else if (options.units == "m") mm = 1000;
  else
    throw invalid_input("trc.write.units", "write_trc('" + capture.source + "'): units must be mm, cm or m, got '" +
                                               options.units + "'");
  for (const auto& n : capture.marker_names)
    if (n.find_first_of("\t\r\n") != std::string::npos || detail::trim(n) != n)
      throw invalid_input("trc.write.name", "write_trc('" + capture.source + "'): marker name '" + n +
                                                "' has a tab, a line break or surrounding blanks");
  const Index T = capture.frames(), M = capture.markers();
  std::string o;
  o += "PathFileType\t4\t(X/Y/Z)\t" + file_name + "\n";
  o += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  const std::string r = detail::trc_number(capture.frame_rate);
  o += r + "\t" + r + "\t" + std::to_string(T) + "\t" + std::to_string(M) + "\t" + options.units + "\t" + r +
       "\t" + std::to_string(options.first_frame) + "\t" + std::to_string(T) + "\n";
  o += "Frame#\tTime";
  for (const auto& n : capture.marker_names) o += "\t" + n + "\t\t";
  o += "\n\t";
  for (Index m = 1; m <= M; ++m) {
    const std::string i = std::to_string(m);
    o += "\tX" + i + "\tY" + i + "\tZ" + i;
  }
  o += "\n\n";
  for (Index t = 0; t < T; ++t) {
    o += std::to_string(options.first_frame + t) + "\t" +
         detail::trc_number(static_cast<double>(t) / capture.frame_rate);
    for (Index m = 0; m < M; ++m) {
      const bool present = capture.present(t, m);
      for (int a = 0; a < 3; ++a) {
        o += "\t";
        if (present) o += detail::trc_number(capture.positions(t, 3 * m + a) / mm);
      }
    }
    o += "\n";
  }
  return o;
}

/// Writes `capture` as a TRC file at `path` (through a temporary file and a rename).
/// Throws invalid_input, io_error.
inline void write_trc(const std::string& path, const Capture& capture, const TrcWriteOptions& options = {}) {
  const std::string fname = std::filesystem::path(path).filename().string();
  write_file(path, format_trc(capture, fname, options));
}

}  // namespace io
}  // namespace optimark
