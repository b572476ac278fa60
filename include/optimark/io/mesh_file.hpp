// A mesh file by extension: .obj (io/obj.hpp), .gltf / .glb (io/gltf.hpp, needs tinygltf).
#pragma once

#include <string>

#include "../errors.hpp"
#include "../mesh.hpp"
#include "detail/text.hpp"
#include "gltf.hpp"
#include "obj.hpp"

namespace optimark {
namespace io {

namespace detail {
inline std::string lower_extension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return to_lower(path.substr(dot));
}
}  // namespace detail

/// Reads a mesh: .obj, .gltf or .glb. Throws invalid_input "mesh.unknown_format" otherwise.
inline Mesh read_mesh(const std::string& path) {
  const std::string e = detail::lower_extension(path);
  Mesh m;
  if (e == ".obj") m = read_obj(path);
  else if (e == ".gltf" || e == ".glb") m = read_gltf(path);
  else
    throw invalid_input("mesh.unknown_format", "mesh '" + path + "': unknown extension '" + e +
                                                   "' (expected .obj, .gltf or .glb)");
  validate_mesh(m);
  return m;
}

}  // namespace io
}  // namespace optimark
