// Shared pieces of the libFuzzer targets (fuzz/fuzz_*.cpp).
//
// Contract checked by every target:
//   * a reader either returns, or throws optimark::invalid_input (parse_error included) or
//     optimark::io_error: those are the expected rejections of a hostile input;
//   * anything else (another exception type, an assertion, a sanitizer report, a leak, a
//     timeout, an allocation above -rss_limit_mb) is a finding;
//   * what a reader returns is a valid value: validate_capture / validate_mesh accept it
//     (a reader must refuse what the rest of the library refuses, with its file and line);
//   * the matching writer either writes it or refuses it with one of the documented writer
//     limits (ids listed per target), and what it writes reads back with the same marker
//     count, frame count, names and missing-sample pattern.
// A broken invariant calls fuzz_fail(), which prints what broke and aborts, so that libFuzzer
// saves the input as a crash-* artifact.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>

#include <optimark/errors.hpp>
#include <optimark/types.hpp>

namespace optimark_fuzz {

[[noreturn]] inline void fuzz_fail(const std::string& what) {
  std::fprintf(stderr, "optimark fuzz invariant broken: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

inline std::string as_string(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs `parse` (a reader call); true when the reader refused the input the documented way
/// (invalid_input, parse_error among them, or io_error), which ends the run; anything else
/// it throws escapes to libFuzzer as a crash.
template <typename Parse>
bool refused(Parse&& parse) {
  try {
    parse();
  } catch (const optimark::invalid_input&) {
    return true;
  } catch (const optimark::io_error&) {
    return true;
  }
  return false;
}

/// True when `id` starts with one of `prefixes` (ids of documented writer refusals).
inline bool id_in(const std::string& id, std::initializer_list<const char*> prefixes) {
  for (const char* p : prefixes)
    if (id.rfind(p, 0) == 0) return true;
  return false;
}

/// validate_capture must accept what a reader returned.
inline void expect_valid(const optimark::Capture& c, const char* reader) {
  try {
    optimark::validate_capture(c);
  } catch (const optimark::invalid_input& e) {
    fuzz_fail(std::string(reader) + " returned a capture that validate_capture refuses: " + e.what());
  }
}

/// The invariants of a write + read round trip.
inline void expect_same_shape(const optimark::Capture& a, const optimark::Capture& b, const char* what,
                              bool names_and_gaps = true) {
  if (a.markers() != b.markers())
    fuzz_fail(std::string(what) + ": marker count " + std::to_string(a.markers()) + " became " +
              std::to_string(b.markers()));
  if (a.frames() != b.frames())
    fuzz_fail(std::string(what) + ": frame count " + std::to_string(a.frames()) + " became " +
              std::to_string(b.frames()));
  if (b.positions.cols() != 3 * b.markers()) fuzz_fail(std::string(what) + ": positions is not [T, 3*M]");
  if (!names_and_gaps) return;
  for (optimark::Index m = 0; m < a.markers(); ++m)
    if (a.marker_names[std::size_t(m)] != b.marker_names[std::size_t(m)])
      fuzz_fail(std::string(what) + ": marker " + std::to_string(m) + " '" + a.marker_names[std::size_t(m)] +
                "' became '" + b.marker_names[std::size_t(m)] + "'");
  for (optimark::Index t = 0; t < a.frames(); ++t)
    for (optimark::Index m = 0; m < a.markers(); ++m)
      if (a.present(t, m) != b.present(t, m))
        fuzz_fail(std::string(what) + ": marker " + std::to_string(m) + " frame " + std::to_string(t) +
                  (a.present(t, m) ? " was present and became missing" : " was missing and became present"));
}

}  // namespace optimark_fuzz
