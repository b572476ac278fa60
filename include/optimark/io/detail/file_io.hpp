// Shared by the readers in optimark/io: the coordinate range check.
// Users never include this header.
#pragma once

#include <cmath>
#include <string>

#include "../../errors.hpp"
#include "../../types.hpp"
#include "../files.hpp"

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

}  // namespace detail
}  // namespace io
}  // namespace optimark
