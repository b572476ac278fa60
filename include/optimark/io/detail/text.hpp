// Shared by the text readers in optimark/io (CSV, TRC, C3D labels, mesh and capture file
// names): trimming and ASCII lower-casing. Users never include this header.
#pragma once

#include <string>
#include <string_view>
#include <vector>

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

/// The words of `s`: the runs of characters not in `blanks` (no empty words).
inline std::vector<std::string> split_words(const std::string& s, std::string_view blanks) {
  std::vector<std::string> out;
  std::size_t i = s.find_first_not_of(blanks.data(), 0, blanks.size());
  while (i != std::string::npos) {
    const std::size_t j = s.find_first_of(blanks.data(), i, blanks.size());
    out.push_back(s.substr(i, j == std::string::npos ? std::string::npos : j - i));
    i = j == std::string::npos ? j : s.find_first_not_of(blanks.data(), j, blanks.size());
  }
  return out;
}

/// The next physical line of `text` at `pos`, without its '\n' and a CRLF file's '\r';
/// advances `pos` past it. false (and `line` untouched) when `pos` is at the end.
inline bool next_line(const std::string& text, std::size_t& pos, std::string& line) {
  if (pos >= text.size()) return false;
  std::size_t eol = text.find('\n', pos);
  if (eol == std::string::npos) eol = text.size();
  line.assign(text, pos, eol - pos);
  pos = eol + 1;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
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
