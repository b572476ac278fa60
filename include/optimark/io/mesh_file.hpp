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

namespace detail {
/// mm_per_unit for a mesh named `name` (0 = its format's own). Throws invalid_input
/// "mesh.unknown_format" / "mesh.units".
inline double mesh_mm_per_unit(const std::string& name, double mm_per_unit) {
  const double unit = mm_per_unit == 0 ? default_mm_per_unit(name) : mm_per_unit;
  if (!std::isfinite(unit) || !(unit > 0))
    throw invalid_input("mesh.units", "mesh '" + name + "': mm_per_unit must be finite and positive, got " +
                                          std::to_string(mm_per_unit));
  return unit;
}

/// An OBJ's vertices scaled to mm (the glTF reader converts by itself), then validated.
inline Mesh finish_mesh(Mesh m, bool obj, double unit) {
  if (obj && unit != 1.0) m.vertices *= unit;  // normals and texture coordinates have no length
  validate_mesh(m);
  return m;
}
}  // namespace detail

/// Reads a mesh: .obj, .gltf or .glb, vertices in mm. mm_per_unit: millimetres per unit of
/// the file (10 for a centimetre OBJ from Maya); 0 = the format's own (default_mm_per_unit).
/// default = 0. Throws invalid_input "mesh.unknown_format" / "mesh.units", parse_error.
inline Mesh read_mesh(const std::string& path, double mm_per_unit = 0) {
  const double unit = detail::mesh_mm_per_unit(path, mm_per_unit);
  const bool obj = extension_of(path) == "obj";
  return detail::finish_mesh(obj ? read_obj(path) : read_gltf(path, unit), obj, unit);
}

/// Parses mesh bytes as read_mesh reads a file, by the extension of `name` (which also names
/// the source in messages). A glTF's buffers must be embedded (see parse_gltf_mesh).
inline Mesh parse_mesh(const std::string& bytes, const std::string& name, double mm_per_unit = 0) {
  const double unit = detail::mesh_mm_per_unit(name, mm_per_unit);
  const bool obj = extension_of(name) == "obj";
  return detail::finish_mesh(obj ? parse_obj(bytes, name) : parse_gltf(bytes, name, unit), obj, unit);
}

}  // namespace io
}  // namespace optimark
