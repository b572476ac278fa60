// A mesh file by extension: .obj (io/obj.hpp), .gltf / .glb (io/gltf.hpp, needs tinygltf).
#pragma once

#include <cmath>
#include <string>

#include "../errors.hpp"
#include "../rig/mesh.hpp"
#include "files.hpp"
#include "gltf.hpp"
#include "obj.hpp"

namespace optimark {
namespace io {

/// Millimetres per unit of a mesh file by its extension: .gltf / .glb 1000 (the glTF
/// specification's metre), .obj 1 (OBJ has no unit; optimark writes mm). Throws invalid_input
/// "mesh.unknown_format" for other extensions.
inline double default_mm_per_unit(const std::string& path) {
  const std::string e = extension_of(path);
  if (e == "obj") return 1.0;
  if (e == "gltf" || e == "glb") return gltf_mm_per_unit;
  throw invalid_input("mesh.unknown_format", "mesh '" + path + "': unknown extension '." + e +
                                                 "' (expected .obj, .gltf or .glb)");
}

/// Reads a mesh: .obj, .gltf or .glb, vertices in mm. mm_per_unit: millimetres per unit of
/// the file (10 for a centimetre OBJ from Maya); 0 = the format's own (default_mm_per_unit).
/// default = 0. Throws invalid_input "mesh.unknown_format" / "mesh.units", parse_error.
inline Mesh read_mesh(const std::string& path, double mm_per_unit = 0) {
  const double unit = mm_per_unit == 0 ? default_mm_per_unit(path) : mm_per_unit;
  if (!std::isfinite(unit) || !(unit > 0))
    throw invalid_input("mesh.units", "mesh '" + path + "': mm_per_unit must be finite and positive, got " +
                                          std::to_string(mm_per_unit));
  const std::string e = extension_of(path);
  Mesh m;
  if (e == "obj") {
    m = read_obj(path);
    if (unit != 1.0) m.vertices *= unit;  // normals and texture coordinates have no length
  } else {
    m = read_gltf(path, unit);
  }
  validate_mesh(m);
  return m;
}

}  // namespace io
}  // namespace optimark
