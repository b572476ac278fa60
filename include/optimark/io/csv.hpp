// Wide CSV: one row per frame, three columns per marker.
//
// Reading (read_csv / parse_csv):
//   - a header row; optional leading `frame` and/or `time` columns (any case); then for every
//     marker three columns `<name>_x,<name>_y,<name>_z`; the suffixes `.x`, `:X` and ` X` are
//     accepted too, in any case; the triple's columns may come in any order;
//   - separator `,`, `;` or tab, detected from the header row (the most frequent of the three
//     outside quotes); double quotes around a cell are honoured;
//   - an empty cell, `NaN` or `NA` (any case) is a missing sample; a row shorter than the
//     header is missing in its trailing columns;
//   - columns that are not part of a complete x/y/z triple are ignored and listed in
//     CaptureReadResult::warnings;
//   - coordinates are millimetres; the frame rate comes from the `time` column (seconds) when
//     there is one (the median step), else from `default_frame_rate`.
// Anything else (a cell that is not a number, a row longer than the header, no marker at
// all, a time column that does not increase) is a parse_error naming the file, line and
// column.
//
// Writing (write_csv, or format_csv for the text): `frame,time,<name>_x,<name>_y,<name>_z,...`, shortest round-trip
// decimal numbers, empty cells for missing samples; written to a temporary file and renamed,
// so a failed write never leaves a half file.
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "capture_read_result.hpp"
#include "detail/file_io.hpp"
#include "detail/text.hpp"

namespace optimark {
namespace io {

namespace csv_detail {

/// Splits one CSV line on `sep`, honouring double quotes ("" inside quotes is a quote).
inline std::vector<std::string> split_csv_line(const std::string& line, char sep) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == sep) {
      cells.emplace_back();
    } else if (c != '\r') {
      cells.back() += c;
    }
  }
  return cells;
}

inline char detect_separator(const std::string& header) {
  std::size_t counts[3] = {0, 0, 0};
  const char seps[3] = {',', ';', '\t'};
  bool quoted = false;
  for (char c : header) {
    if (c == '"') quoted = !quoted;
    for (int k = 0; k < 3; ++k)
      if (!quoted && c == seps[k]) ++counts[k];
  }
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (counts[k] > counts[best]) best = k;
  return seps[best];
}

/// Splits "<name><sep><axis>" with sep in {'_', '.', ':', ' '} and axis in {x, y, z} (any
/// case). Returns the axis 0..2, or -1 when the column is not a coordinate.
inline int split_axis_suffix(const std::string& column, std::string& name) {
  if (column.size() < 3) return -1;
  const char axis = char(std::tolower(static_cast<unsigned char>(column.back())));
  const char sep = column[column.size() - 2];
  if ((axis != 'x' && axis != 'y' && axis != 'z') ||
      (sep != '_' && sep != '.' && sep != ':' && sep != ' '))
    return -1;
  name = detail::trim(column.substr(0, column.size() - 2));
  if (name.empty()) return -1;
  return axis - 'x';
}

/// Parses a cell as a double (locale-independent). Empty, NaN, NA -> NaN. false = not a number.
/// Works on a view of the cell: no allocation (the data rows of a capture are millions of cells).
inline bool parse_cell(std::string_view raw, double& value) {
  const std::size_t a = raw.find_first_not_of(detail::line_blanks);
  if (a == std::string_view::npos) {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const std::string_view cell = raw.substr(a, raw.find_last_not_of(detail::line_blanks) - a + 1);
  const auto is = [&](std::string_view word) {  // ASCII case-insensitive equality
    if (cell.size() != word.size()) return false;
    for (std::size_t i = 0; i < cell.size(); ++i) {
      char c = cell[i];
      if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
      if (c != word[i]) return false;
    }
    return true;
  };
  if (is("nan") || is("na") || is("-nan") || is("+nan")) {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  if (*first == '+') ++first;
  const auto res = std::from_chars(first, last, value);
  return res.ec == std::errc() && res.ptr == last;
}

/// Splits one data line on `sep` into views of `line` when it has no quote and no carriage
/// return but a final one (the common case: then the cells are plain substrings), reusing
/// `cells`; false = the line needs split_csv_line.
inline bool split_plain_line(std::string_view line, char sep, std::vector<std::string_view>& cells) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.find_first_of("\"\r") != std::string_view::npos) return false;
  cells.clear();
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = line.find(sep, begin);
    if (end == std::string_view::npos) {
      cells.push_back(line.substr(begin));
      return true;
    }
    cells.push_back(line.substr(begin, end - begin));
    begin = end + 1;
  }
}

/// Shortest decimal text that reads back as exactly `v`.
inline std::string format_number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace csv_detail

/// Parses wide-CSV `text` as a capture, with warnings for the columns ignored; `name` is used
/// in messages (a path, usually). Throws parse_error.
inline CaptureReadResult parse_csv(const std::string& text, const std::string& name = "<csv>",
                               double default_frame_rate = 60.0) {
  // Lines are views of `text`, split on '\n' as std::getline would: no copy per line.
  std::size_t pos = 0;
  const auto next_line = [&](std::string_view& out) {
    if (pos >= text.size()) return false;
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    out = std::string_view(text).substr(pos, end - pos);
    pos = end + 1;
    return true;
  };
  const auto blank = [](std::string_view l) { return l.find_first_not_of(detail::line_blanks) == std::string_view::npos; };
  std::string line;
  std::string_view view;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& id, std::size_t at, const std::string& what) {
    throw parse_error("csv." + id, name, "line " + std::to_string(at), what);
  };
  // Header: the first non-empty line.
  while (next_line(view)) {
    ++line_no;
    line = std::string(view);
    if (!blank(view)) break;
  }
  if (detail::trim(line).empty()) fail("empty", line_no, "expected a header row, found no text");
  if (line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // UTF-8 BOM
  const char sep = csv_detail::detect_separator(line);
  const std::vector<std::string> header = csv_detail::split_csv_line(line, sep);
  const std::size_t header_line = line_no;

  CaptureReadResult result;
  int frame_col = -1, time_col = -1;
  std::vector<std::string> names;                // markers in first-appearance order
  std::map<std::string, std::array<int, 3>> cols;  // name -> column of x, y, z
  std::vector<std::string> ignored;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string h = detail::trim(header[c]);
    const std::string l = detail::to_lower(h);
    if (names.empty() && (l == "frame" || l == "frames" || l == "frame#") && frame_col < 0) {
      frame_col = int(c);
      continue;
    }
    if (names.empty() && (l == "time" || l == "time (s)" || l == "time_s" || l == "t") && time_col < 0) {
      time_col = int(c);
      continue;
    }
    std::string marker;
    const int axis = csv_detail::split_axis_suffix(h, marker);
    if (axis < 0) {
      ignored.push_back(h.empty() ? "(column " + std::to_string(c + 1) + ", unnamed)" : h);
      continue;
    }
    auto it = cols.find(marker);
    if (it == cols.end()) {
      it = cols.emplace(marker, std::array<int, 3>{-1, -1, -1}).first;
      names.push_back(marker);
    }
    if (it->second[std::size_t(axis)] >= 0)
      fail("duplicate_column", header_line,
           "column '" + h + "' repeats marker '" + marker + "' axis " + std::string(1, char('x' + axis)));
    it->second[std::size_t(axis)] = int(c);
  }
  std::vector<std::string> markers;
  for (const std::string& n : names) {
    const auto& a = cols[n];
    if (a[0] >= 0 && a[1] >= 0 && a[2] >= 0) {
      markers.push_back(n);
    } else {
      for (int k = 0; k < 3; ++k)
        if (a[std::size_t(k)] >= 0) ignored.push_back(detail::trim(header[std::size_t(a[std::size_t(k)])]));
    }
  }
  if (markers.empty())
    fail("no_markers", header_line,
         "expected columns <name>_x,<name>_y,<name>_z for at least one marker, found none in " +
             std::to_string(header.size()) + " header cell(s)");
  if (!ignored.empty()) {
    std::string w = "ignored " + std::to_string(ignored.size()) + " column(s) that are not part of an x/y/z triple:";
    for (const auto& c : ignored) w += " '" + c + "'";
    result.warnings.push_back(w);
  }

  // Data rows: the capture column of every CSV column (-1 = not read), found once.
  std::vector<int> target(header.size(), -1);
  for (std::size_t m = 0; m < markers.size(); ++m)
    for (int a = 0; a < 3; ++a) target[std::size_t(cols[markers[m]][std::size_t(a)])] = int(3 * m) + a;
  const std::size_t width = 3 * markers.size();
  std::vector<double> values;  // row-major, width per row
  // Room for one row per line left, but never more doubles than the text has bytes (blank
  // lines make no row): grown by doubling, a 100,000-marker capture was copied over again.
  const std::size_t lines_left = std::size_t(std::count(text.begin() + std::ptrdiff_t(std::min(pos, text.size())), text.end(), '\n')) + 1;
  values.reserve(std::min(lines_left, text.size() / width) * width);
  std::vector<double> times;
  std::vector<std::string_view> cells;
  std::vector<std::string> quoted;  // a line with quotes: split_csv_line's cells
  std::size_t rows = 0;
  while (next_line(view)) {
    ++line_no;
    if (blank(view)) continue;
    if (!csv_detail::split_plain_line(view, sep, cells)) {
      quoted = csv_detail::split_csv_line(std::string(view), sep);
      cells.assign(quoted.begin(), quoted.end());
    }
    if (cells.size() > header.size())
      fail("too_many_cells", line_no,
           "expected at most " + std::to_string(header.size()) + " cells (as in the header), found " +
               std::to_string(cells.size()));
    values.resize(values.size() + width, std::numeric_limits<double>::quiet_NaN());  // short rows: missing
    double* row = values.data() + rows * width;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (target[c] < 0) continue;
      double v = 0;
      if (!csv_detail::parse_cell(cells[c], v))
        fail("not_a_number", line_no,
             "column " + std::to_string(c + 1) + " ('" + detail::trim(header[c]) +
                 "'): expected a number, empty, NaN or NA, found '" + detail::trim(std::string(cells[c])) + "'");
      if (std::isinf(v)) fail("infinite", line_no, "column " + std::to_string(c + 1) + ": infinite coordinate");
      row[target[c]] = v;
    }
    if (time_col >= 0) {
      double t = std::numeric_limits<double>::quiet_NaN();
      if (std::size_t(time_col) < cells.size() && !csv_detail::parse_cell(cells[std::size_t(time_col)], t))
        fail("not_a_number", line_no,
             "time column: expected a number, found '" + std::string(cells[std::size_t(time_col)]) + "'");
      times.push_back(t);
    }
    ++rows;
  }

  Capture& cap = result.capture;
  cap.source = name;
  cap.marker_names = markers;
  cap.positions.resize(Index(rows), Index(width));
  for (std::size_t t = 0; t < rows; ++t)
    for (std::size_t k = 0; k < width; ++k) cap.positions(Index(t), Index(k)) = values[t * width + k];
  cap.frame_rate = default_frame_rate;
  if (time_col >= 0 && times.size() >= 2) {
    std::vector<double> steps;
    for (std::size_t i = 1; i < times.size(); ++i) {
      const double s = times[i] - times[i - 1];
      if (!(s > 0))
        fail("time_not_increasing", header_line + 1 + i,
             "the time column must increase from row to row, found " + csv_detail::format_number(times[i - 1]) +
                 " then " + csv_detail::format_number(times[i]));
      steps.push_back(s);
    }
    std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
    cap.frame_rate = 1.0 / steps[steps.size() / 2];
    if (!std::isfinite(cap.frame_rate))  // a median step below 1/DBL_MAX s (5e-324)
      fail("frame_rate", header_line + 1,
           "the time column's median step " + csv_detail::format_number(steps[steps.size() / 2]) +
               " s gives no finite frame rate");
  }
  detail::require_coordinate_range(cap, name);
  return result;
}

/// Reads a wide-CSV file (see the top of this header). Throws io_error, parse_error.
inline CaptureReadResult read_csv(const std::string& path, double default_frame_rate = 60.0) {
  return parse_csv(read_file(path), path, default_frame_rate);
}

/// Wide-CSV text of a capture.
inline std::string format_csv(const Capture& capture) {
  std::string out = "frame,time";
  for (const auto& n : capture.marker_names) {
    const bool quote = n.find_first_of(",;\t\"") != std::string::npos;
    for (const char* axis : {"_x", "_y", "_z"}) {
      std::string cell = n + axis;
      if (quote) {
        std::string q = "\"";
        for (char c : cell) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
        cell = q + "\"";
      }
      out += "," + cell;
    }
  }
  out += '\n';
  for (Index t = 0; t < capture.frames(); ++t) {
    out += std::to_string(t) + "," + csv_detail::format_number(double(t) / capture.frame_rate);
    for (Index c = 0; c < capture.positions.cols(); ++c) {
      out += ',';
      const double v = capture.positions(t, c);
      if (std::isfinite(v)) out += csv_detail::format_number(v);
    }
    out += '\n';
  }
  return out;
}

/// Writes a capture as wide CSV (atomically: temporary file, then rename).
inline void write_csv(const std::string& path, const Capture& capture) {
  write_file(path, format_csv(capture));
}

}  // namespace io
}  // namespace optimark
