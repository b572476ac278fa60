// Shared by the readers and writers in optimark/io: whole-file reads and atomic writes.
// Users never include this header.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <system_error>

#include "../../errors.hpp"
#include "../../types.hpp"

namespace optimark {
namespace io {
namespace detail {

/// Readers refuse what validate_capture refuses: a coordinate beyond +-max_coordinate_mm
/// (types.hpp) after the unit conversion is a parse_error naming the file, marker and frame.
inline void require_coordinate_range(const Capture& c, const std::string& file) {
  for (Index col = 0; col < c.positions.cols(); ++col)
    for (Index t = 0; t < c.frames(); ++t)
      if (std::abs(c.positions(t, col)) > max_coordinate_mm)
        throw parse_error("io.out_of_range", file, "",
                          "marker '" + c.marker_names[std::size_t(col / 3)] + "' frame " + std::to_string(t) +
                              ": coordinate " + std::to_string(c.positions(t, col)) +
                              " mm is beyond +-1e12 mm (is the unit wrong?)");
}

/// The bytes of the file at `path`. Throws io_error when it cannot be opened or read.
inline std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw io_error("cannot read '" + path + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io_error("cannot open '" + path + "' for reading: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw io_error("error while reading '" + path + "'");
  return s.str();
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so
/// that a failed write never leaves a half-written file under `path`. Throws io_error.
inline void write_file_atomically(const std::string& path, const std::string& bytes) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::random_device rd;
  const fs::path tmp =
      target.parent_path() /
      ("." + target.filename().string() + ".tmp" + std::to_string(rd() & 0xFFFFFFu));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw io_error("cannot open '" + tmp.string() + "' for writing: " + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw io_error("error while writing '" + tmp.string() + "' (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw io_error("cannot rename '" + tmp.string() + "' to '" + path + "': " + ec.message());
  }
}

}  // namespace detail
}  // namespace io
}  // namespace optimark
