// Helpers shared by the tests: where the shared data is, temporary paths, running the CLI.
#pragma once

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace optimark_test {

/// Whether this binary runs under AddressSanitizer (gcc defines __SANITIZE_ADDRESS__, clang
/// answers __has_feature): some tests skip there, with a printed reason.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool under_asan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool under_asan = true;
#else
inline constexpr bool under_asan = false;
#endif
#else
inline constexpr bool under_asan = false;
#endif

/// ../shared next to the source tree (set by CMake), or $OPTIMARK_SHARED_DIR when set (the
/// hygiene test points it at a missing folder to check that absent data is reported skipped).
inline std::filesystem::path shared_dir() {
  const char* env = std::getenv("OPTIMARK_SHARED_DIR");
  return env && *env ? std::filesystem::path(env) : std::filesystem::path(OPTIMARK_SHARED_DIR);
}

/// Path of a file under ../shared/data, or empty (with a printed reason) when absent.
/// Use: `auto p = shared_data("c3d-samples/Vicon.c3d"); if (p.empty()) return;`
inline std::filesystem::path shared_data(const std::string& relative) {
  const auto p = shared_dir() / "data" / relative;
  if (!std::filesystem::exists(p)) {
    std::cout << "SKIPPED: shared data file " << p.string()
              << " is absent (the shared/ folder is not next to the source tree)\n";
    return {};
  }
  return p;
}

/// A fresh path in this test process's scratch folder (per process: ctest -j runs test
/// cases of one binary side by side).
inline std::filesystem::path temp_path(const std::string& name) {
  const auto dir = std::filesystem::path(OPTIMARK_TEST_TMP) / std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::filesystem::remove_all(p);
  return p;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// Result of running the optimark CLI.
struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// Runs `optimark <args>` (args already shell-quoted as needed), capturing its output.
inline CliResult run_cli(const std::string& args) {
  const auto out = temp_path("cli_output.txt");
  const std::string cmd =
      std::string("\"") + OPTIMARK_CLI + "\" " + args + " > \"" + out.string() + "\" 2>&1";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read_text(out);
  return r;
}

/// `p` in single quotes, for the shell command lines run_cli takes (q: it is at every call site).
inline std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

/// A refused command: exit 2, the single error line naming `id`, never an internal error.
inline void expect_error(const CliResult& r, const std::string& id) {
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find(id) != std::string::npos);
  CHECK(r.output.find("optimark: error: ") != std::string::npos);
  CHECK(r.output.find("internal error") == std::string::npos);
}

/// A small capture as CSV text: `markers` markers over `frames` frames at 60 Hz, mm, smooth
/// and different per marker: enough for layout, influence, drive, evaluate.
inline std::string wavy_csv(int markers = 6, int frames = 60) {
  std::string s = "frame,time";
  for (int m = 0; m < markers; ++m) s += ",m" + std::to_string(m) + "_x,m" + std::to_string(m) + "_y,m" + std::to_string(m) + "_z";
  s += "\n";
  for (int t = 0; t < frames; ++t) {
    s += std::to_string(t) + "," + std::to_string(double(t) / 60.0);
    for (int m = 0; m < markers; ++m)
      for (int a = 0; a < 3; ++a) {
        const double v = 10.0 * m + 5.0 * a + std::sin(0.21 * t * (m % 3 + 1) + a) * (1 + m % 2);
        s += "," + std::to_string(v);
      }
    s += "\n";
  }
  return s;
}

/// The data (JSON) of a viewer page written by include/optimark/html/page.hpp.
inline nlohmann::json viewer_page_data(const std::string& text) {
  const std::string open = "<script type=\"application/json\" id=\"optimark-data\">";
  const auto b = text.find(open);
  REQUIRE(b != std::string::npos);
  const auto e = text.find("</script>", b);
  return nlohmann::json::parse(text.substr(b + open.size(), e - b - open.size()));
}

}  // namespace optimark_test
