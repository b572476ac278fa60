// A polygon mesh: what influence weights are computed for and what drive() deforms.
//
// Data layout:
//   Mesh::vertices   size = [V, 3], mm, row v = vertex v's position (x, y, z), in the
//                    capture's frame and units (no unit conversion anywhere: a mesh in metres
//                    must be scaled to mm before use).
//   Mesh::texcoords  size = [VT, 2] (u, v), optional.
//   Mesh::normals    size = [VN, 3], optional.
//   Mesh::faces      polygons (>= 3 corners); each corner indexes a vertex and optionally a
//                    texture coordinate and a normal (0-based; -1 = none).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../types.hpp"

namespace optimark {

/// One polygon. `vertex` has >= 3 entries; `texcoord` and `normal` are empty (none) or have
/// one entry per corner.
struct MeshFace {
  std::vector<Index> vertex;
  std::vector<Index> texcoord;
  std::vector<Index> normal;
};

struct Mesh {
  Eigen::MatrixXd vertices;   // size = [V, 3], mm
  Eigen::MatrixXd texcoords;  // size = [VT, 2] or empty
  Eigen::MatrixXd normals;    // size = [VN, 3] or empty
  std::vector<MeshFace> faces;

  Index vertex_count() const { return vertices.rows(); }
};

/// Checks sizes and indices; throws invalid_input "mesh.*" naming the face and the index.
inline void validate_mesh(const Mesh& mesh) {
  if (mesh.vertices.cols() != 3)
    throw invalid_input("mesh.size", "mesh vertices must be [V, 3], got [" + std::to_string(mesh.vertices.rows()) +
                                         ", " + std::to_string(mesh.vertices.cols()) + "]");
  for (Index v = 0; v < mesh.vertices.rows(); ++v)
    if (!mesh.vertices.row(v).allFinite())
      throw invalid_input("mesh.not_finite", "mesh vertex " + std::to_string(v) + " has a non-finite coordinate");
  const auto check = [](const std::vector<Index>& ix, Index n, std::size_t corners, const char* what, std::size_t f) {
    if (!ix.empty() && ix.size() != corners)
      throw invalid_input("mesh.face", "face " + std::to_string(f) + ": " + std::to_string(ix.size()) + " " + what +
                                           " indices for " + std::to_string(corners) + " corners");
    for (Index i : ix)
      if (i < 0 || i >= n)
        throw invalid_input("mesh.index", "face " + std::to_string(f) + ": " + what + " index " + std::to_string(i) +
                                              " outside [0, " + std::to_string(n) + ")");
  };
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const MeshFace& face = mesh.faces[f];
    if (face.vertex.size() < 3)
      throw invalid_input("mesh.face", "face " + std::to_string(f) + " has " + std::to_string(face.vertex.size()) +
                                           " corner(s); at least 3 are needed");
    check(face.vertex, mesh.vertices.rows(), face.vertex.size(), "vertex", f);
    check(face.texcoord, mesh.texcoords.rows(), face.vertex.size(), "texcoord", f);
    check(face.normal, mesh.normals.rows(), face.vertex.size(), "normal", f);
  }
}

/// Triangles of the faces by fan triangulation (corner 0, i, i+1), size = [F, 3] vertex indices.
inline Eigen::Matrix<Index, Eigen::Dynamic, 3> triangulate(const Mesh& mesh) {
  Index n = 0;
  for (const MeshFace& f : mesh.faces) n += Index(f.vertex.size()) - 2;
  Eigen::Matrix<Index, Eigen::Dynamic, 3> tri(n, 3);
  Index r = 0;
  for (const MeshFace& f : mesh.faces)
    for (std::size_t i = 1; i + 1 < f.vertex.size(); ++i) tri.row(r++) << f.vertex[0], f.vertex[i], f.vertex[i + 1];
  return tri;
}

}  // namespace optimark
