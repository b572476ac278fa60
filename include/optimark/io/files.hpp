// Whole files: read the bytes, write them atomically, and the extension that picks a format.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <system_error>

#include "../errors.hpp"
#include "detail/text.hpp"

namespace optimark {
namespace io {

/// Lower-case extension of a path's file name, without the dot ("csv" for "a/B.CSV"), or ""
/// when the name has none ("a/.obj" is a hidden file with no extension).
inline std::string extension_of(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  return detail::to_lower(e);
}

/// The bytes of the file at `path`. Throws io_error when it cannot be opened or read.
inline std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw io_error("cannot read '" + path + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io_error("cannot open '" + path + "' for reading: " + std::strerror(errno));
  // A regular file is read in one piece into a string of its size: through a stringstream it
  // was copied about three times over (its growth, then str()), each copy page-faulted anew,
  // which was 2 of the 10 s that reading a 673 MB CSV took. Whatever follows the size seen
  // (a file that grew meanwhile), or a file of no known size (a pipe), is read as a stream.
  std::string bytes;
  const std::uintmax_t size = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  if (!ec && size > 0) {
    bytes.resize(std::size_t(size));
    in.read(&bytes[0], std::streamsize(size));
    bytes.resize(std::size_t(in.gcount()));  // a file that shrank meanwhile
    if (in.bad()) throw io_error("error while reading '" + path + "'");
    if (bytes.size() < size) return bytes;
  }
  std::ostringstream rest;
  rest << in.rdbuf();
  if (in.bad()) throw io_error("error while reading '" + path + "'");
  const std::string more = rest.str();
  if (bytes.empty()) return more;
  bytes += more;
  return bytes;
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so
/// that a failed write never leaves a half-written file under `path`. Throws io_error.
inline void write_file(const std::string& path, const std::string& bytes) {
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

}  // namespace io
}  // namespace optimark
