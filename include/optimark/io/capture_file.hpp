// Reading and writing a capture by file extension (the CLI's --input / --out).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "c3d.hpp"
#include "capture_read_result.hpp"
#include "csv.hpp"
#include "files.hpp"
#include "maya_ascii.hpp"
#include "trc.hpp"

namespace optimark {
namespace io {

namespace detail {
using CaptureParser = CaptureReadResult (*)(const std::string& bytes, const std::string& name);

/// The capture reader for the extension of `name` (.c3d, .trc, .ma, .csv / .tsv / .txt), chosen
/// before any byte is read. Throws invalid_input "io.unknown_format".
inline CaptureParser capture_parser(const std::string& name) {
  const std::string ext = extension_of(name);
  if (ext == "csv" || ext == "tsv" || ext == "txt")
    return [](const std::string& b, const std::string& n) { return parse_csv(b, n); };
  if (ext == "c3d") return [](const std::string& b, const std::string& n) { return parse_c3d(b, n); };
  if (ext == "trc") return [](const std::string& b, const std::string& n) { return parse_trc(b, n); };
  if (ext == "ma") return [](const std::string& b, const std::string& n) { return parse_maya_ascii(b, n); };
  throw invalid_input("io.unknown_format", "cannot read '" + name + "': unknown extension '" + ext +
                                               "' (known: .c3d, .trc, .ma, .csv, .tsv, .txt)");
}
}  // namespace detail

/// Parses capture bytes, choosing the reader by the extension of `name`, which also names
/// the source in messages. Throws invalid_input "io.unknown_format", parse_error.
inline CaptureReadResult parse_capture(const std::string& bytes, const std::string& name) {
  return detail::capture_parser(name)(bytes, name);
}

/// Reads a capture, choosing the reader by extension (an unknown one is refused before the
/// file is opened). Throws invalid_input "io.unknown_format", io_error, parse_error.
inline CaptureReadResult read_capture(const std::string& path) {
  const detail::CaptureParser parse = detail::capture_parser(path);
  return parse(read_file(path), path);
}

/// Several takes of the same markers read and put back to back (frames of the first take,
/// then the second's, ...): the marker names and their order, and the frame rate, must agree
/// (invalid_input "io.takes" naming the take that differs). Residuals are dropped (they are
/// optional and a take may lack them); `source` joins the file names with '+'; the warnings
/// are every take's, each prefixed with its file.
inline CaptureReadResult read_takes(const std::vector<std::string>& paths) {
  if (paths.empty()) throw invalid_input("io.takes", "no take to read");
  CaptureReadResult out;
  std::vector<Eigen::MatrixXd> parts;
  std::string names;
  Index frames = 0;
  for (const auto& path : paths) {
    CaptureReadResult r = read_capture(path);
    for (const auto& w : r.warnings) out.warnings.push_back(path + ": " + w);
    if (parts.empty()) {
      out.capture = r.capture;
      out.capture.residuals.resize(0, 0);
    } else if (r.capture.marker_names != out.capture.marker_names) {
      throw invalid_input("io.takes", "take '" + path + "' does not have the markers of the first take, in its order");
    } else if (std::abs(r.capture.frame_rate - out.capture.frame_rate) >
               1e-6 * std::max(1.0, std::abs(out.capture.frame_rate))) {  // C3D stores the rate as a float
      throw invalid_input("io.takes", "take '" + path + "' is at " + std::to_string(r.capture.frame_rate) +
                                          " Hz, the first at " + std::to_string(out.capture.frame_rate));
    }
    frames += r.capture.frames();
    parts.push_back(std::move(r.capture.positions));
    names += (names.empty() ? "" : "+") + std::filesystem::path(path).filename().string();
  }
  out.capture.positions.resize(frames, out.capture.positions.cols());
  Index at = 0;
  for (const auto& p : parts) {
    out.capture.positions.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  out.capture.source = names;
  return out;
}

/// The bytes write_capture writes for `name`, by its extension: .c3d, .trc (whose header
/// names the file), .csv. Throws invalid_input "io.unknown_format", and the writers' errors.
inline std::string format_capture(const Capture& capture, const std::string& name) {
  const std::string ext = extension_of(name);
  if (ext == "csv") return format_csv(capture);
  if (ext == "c3d") return format_c3d(capture);
  if (ext == "trc") return format_trc(capture, std::filesystem::path(name).filename().string());
  throw invalid_input("io.unknown_format", "cannot write '" + name + "': unknown extension '" + ext +
                                               "' (known: .c3d, .trc, .csv)");
}

/// Writes a capture, choosing the writer by extension (see format_capture), atomically.
inline void write_capture(const std::string& path, const Capture& capture) {
  write_file(path, format_capture(capture, path));
}

}  // namespace io
}  // namespace optimark
