// Reading and writing a capture by file extension (the CLI's --input / --output).
#pragma once

#include <algorithm>
#include <cctype>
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
