// optimark version: the single place it is written (CMake parses it from here).
#pragma once

#define OPTIMARK_VERSION_MAJOR 0
#define OPTIMARK_VERSION_MINOR 1
#define OPTIMARK_VERSION_PATCH 0

namespace optimark {
/// "MAJOR.MINOR.PATCH" of the headers in use.
inline constexpr const char* version_string = "0.1.0";
}  // namespace optimark
