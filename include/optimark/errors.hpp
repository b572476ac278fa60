// Error types. Bad user input throws optimark::invalid_input (an std::invalid_argument);
// a file that cannot be read throws optimark::parse_error, which also says where.
//
// Every message starts with a stable id in brackets, e.g.
//   "[optimark.region.too_few_frames] region 'nose': 1 usable frame(s) ..."
// so that callers and tests can match on it (the nlohmann/json convention).
#pragma once

#include <cassert>
#include <cstdint>
#include <stdexcept>
#include <string>

/// Internal invariants (never user input). Override before including optimark to, e.g., throw.
#ifndef OPTIMARK_ASSERT
#define OPTIMARK_ASSERT(cond) assert(cond)
#endif

namespace optimark {

/// Bad input given to the library through its API (parameters, names, sizes).
class invalid_input : public std::invalid_argument {
 public:
  invalid_input(const std::string& id, const std::string& what)
      : std::invalid_argument("[optimark." + id + "] " + what), id_(id) {}
  /// The stable part of the message, e.g. "region.too_few_frames".
  const std::string& id() const noexcept { return id_; }

 private:
  std::string id_;
};

/// A file (or stream) that does not hold what its format promises.
/// `location` is "line N" for text formats and "byte N" for binary ones.
class parse_error : public invalid_input {
 public:
  parse_error(const std::string& id, const std::string& file, const std::string& location,
              const std::string& what)
      : invalid_input(id, file + (location.empty() ? "" : ", " + location) + ": " + what),
        file_(file),
        location_(location) {}
  const std::string& file() const noexcept { return file_; }
  const std::string& location() const noexcept { return location_; }

 private:
  std::string file_;
  std::string location_;
};

/// A file that could not be opened, read or written (the OS said no).
class io_error : public std::runtime_error {
 public:
  explicit io_error(const std::string& what) : std::runtime_error("[optimark.io] " + what) {}
};

}  // namespace optimark
