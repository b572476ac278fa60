// Reading and writing a capture by file extension (the CLI's --input / --output).
#pragma once

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"
#include "c3d.hpp"
#include "csv.hpp"
#include "files.hpp"
#include "maya_ascii.hpp"
#include "trc.hpp"

namespace optimark {
namespace io {

/// A capture read from `path`, with any warnings the reader had.
struct CaptureReadResult {
  Capture capture;
  std::vector<std::string> warnings;
};

/// Reads a capture, choosing the reader by extension. Throws invalid_input for an unknown
/// extension, io_error / parse_error from the readers.
inline CaptureReadResult read_capture(const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext == "csv" || ext == "tsv" || ext == "txt") {
    CsvReadResult r = read_csv(path);
    return {std::move(r.capture), std::move(r.warnings)};
  }
  if (ext == "c3d") {
    C3DFile f = load_c3d(path);
    return {f.to_capture(), f.warnings};
  }
  if (ext == "trc") return {read_trc(path), {}};
  if (ext == "ma") return {read_maya_ascii(path), {}};
  throw invalid_input("io.unknown_format", "cannot read '" + path + "': unknown extension '" + ext +
                                               "' (known: .c3d, .trc, .ma, .csv, .tsv, .txt)");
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

/// Writes a capture, choosing the writer by extension.
inline void write_capture(const std::string& path, const Capture& capture) {
  const std::string ext = extension_of(path);
  if (ext == "csv") return write_csv(path, capture);
  if (ext == "c3d") return write_c3d(path, capture);
  if (ext == "trc") return write_trc(path, capture);
  throw invalid_input("io.unknown_format", "cannot write '" + path + "': unknown extension '" + ext +
                                               "' (known: .c3d, .trc, .csv)");
}

}  // namespace io
}  // namespace optimark
