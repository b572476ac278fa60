// What every capture reader returns (read_c3d, read_trc, read_csv, read_maya_ascii,
// read_capture, and their parse_X forms from memory): the capture and the irregularities the
// reader read around. One type for every format, so that code switching formats does not
// change; a format whose reader has nothing to warn about (TRC, Maya ASCII) gives no warnings.
#pragma once

#include <string>
#include <vector>

#include "../types.hpp"

namespace optimark {
namespace io {

/// A capture read from a file or from bytes in memory.
struct CaptureReadResult {
  /// positions [T, 3*M] in mm, NaN = missing (types.hpp).
  Capture capture;
  /// What the reader read around, one sentence each, in the order met (e.g. a truncated C3D
  /// data section, CSV columns that are not part of an x/y/z triple). Empty when none.
  std::vector<std::string> warnings;
};

}  // namespace io
}  // namespace optimark
