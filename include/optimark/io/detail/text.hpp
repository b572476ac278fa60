// Shared by the text readers in optimark/io (CSV, TRC, C3D labels, mesh and capture file
// names): trimming and ASCII lower-casing. Users never include this header.
#pragma once

#include <string>
#include <string_view>

namespace optimark {
namespace io {
namespace detail {

/// The blanks of the line-based formats: space, tab, carriage return (a CRLF file's '\r').
inline constexpr std::string_view line_blanks = " \t\r";

/// `s` without leading and trailing characters from `blanks`.
inline std::string trim(const std::string& s, std::string_view blanks = line_blanks) {
  const std::size_t a = s.find_first_not_of(blanks.data(), 0, blanks.size());
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(blanks.data(), std::string::npos, blanks.size());
  return s.substr(a, b - a + 1);
}

/// ASCII lower case. Keywords, units and extensions of the formats are ASCII; bytes >= 0x80
/// (UTF-8 names) pass unchanged, whatever the locale.
inline std::string to_lower(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return s;
}

}  // namespace detail
}  // namespace io
}  // namespace optimark
