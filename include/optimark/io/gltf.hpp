// glTF 2.0 in and out through tinygltf (Debian: libtinygltf-dev): a mesh in; a driven sequence
// out as one mesh with one morph target per exported frame plus an animation of the morph
// weights.
//
// tinygltf is header-only with its implementation behind a macro: define
// OPTIMARK_TINYGLTF_IMPLEMENTATION before including this header in exactly one translation
// unit (it defines TINYGLTF_IMPLEMENTATION). Images are not supported (this header defines
// TINYGLTF_NO_STB_IMAGE, TINYGLTF_NO_STB_IMAGE_WRITE and TINYGLTF_NO_EXTERNAL_IMAGE, so no
// stb headers are needed; a file's images are skipped). Without <tiny_gltf.h> the functions
// below exist and throw invalid_input "gltf.unavailable".
//
// Read: the first mesh of the file, all its primitives merged (mode TRIANGLES, or POINTS /
// no indices for a point set), POSITION as float VEC3 (byteStride honoured; a sparse accessor
// is its base, or zeros without a buffer view, with its listed elements replaced, as glTF 2.0
// "Sparse Accessors" says: an optimark rig's morph targets are; an accessor without a buffer
// view is zeros), indices of any unsigned type; NORMAL and TEXCOORD_0 kept when every primitive has
// them. The mesh is placed by the world transform of the first node (depth first from the
// default scene's roots) that instances it: matrix or translation * rotation * scale, composed
// down the node hierarchy, applied to positions (normals by its inverse transpose, morph deltas
// by its linear part); GltfMesh::node_transform says which (identity when no node instances
// the mesh). A singular or non-finite transform is refused (gltf.transform). Units: glTF's unit is the metre (glTF 2.0, "Coordinate
// System and Units"); positions and morph deltas are converted to optimark's mm on reading and
// back to metres on writing (mm_per_unit = 1000, gltf_mm_per_unit). A file that is not in
// metres (some exporters write centimetres) is read with its own mm_per_unit.
//
// Refused (parse_error, with the file's name): an accessor outside its buffer view or a view
// outside its buffer (gltf.accessor), an attribute or morph target without one element per
// vertex (gltf.accessor), a NaN or infinite float (gltf.not_finite). read_gltf_mesh reads
// external buffers from the file's folder; parse_gltf_mesh (bytes in memory) reads no file.
// read_gltf / parse_gltf give the Mesh alone. No warnings: any irregularity is an error.
//
// Write (write_gltf_animation, or format_gltf_animation for the bytes): buffers embedded
// (base64 data URI for .gltf, the BIN chunk for .glb). Mesh 0 = the rest mesh (POSITION,
// triangles by fan triangulation of the faces, or POINTS when the mesh has none), morph target
// i = frame i's displacement from the rest mesh (POSITION deltas, min/max given), mesh
// "extras": {"targetNames": ["frame_<capture frame>"]}.
// Animation 0 ("drive"): sampler input = times (s, from 0 at the first exported frame),
// output = the weights (frame i: target i weighted 1, the others 0), LINEAR, on node 0.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../errors.hpp"
#include "../rig/mesh.hpp"
#include "../rig/sequence.hpp"
#include "detail/file_io.hpp"

#if defined(__has_include)
#if __has_include(<tiny_gltf.h>)
#define OPTIMARK_HAS_TINYGLTF 1
#endif
#endif

#ifdef OPTIMARK_HAS_TINYGLTF
#ifndef TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE
#endif
#ifndef TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#endif
#ifndef TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#endif
#if defined(OPTIMARK_TINYGLTF_IMPLEMENTATION) && !defined(TINYGLTF_IMPLEMENTATION)
#define TINYGLTF_IMPLEMENTATION
// tinygltf includes nlohmann/json with hidden visibility; including it first keeps one
// (default-visibility) definition for the whole program.
#include <nlohmann/json.hpp>
#endif
#include <tiny_gltf.h>
#endif

namespace optimark {
namespace io {

/// Millimetres per glTF unit: the specification's metre.
inline constexpr double gltf_mm_per_unit = 1000.0;

/// A glTF file read back: its mesh, and its morph targets (deltas, [V, 3] each, mm) and the
/// key times of its first animation, if any.
struct GltfMesh {
  Mesh mesh;
  /// The world transform applied to the file's positions (file units). identity = none.
  Eigen::Matrix4d node_transform = Eigen::Matrix4d::Identity();
  std::vector<Eigen::MatrixXd> morph_targets;
  std::vector<double> key_times;  // s
};

namespace detail {
inline void check_mm_per_unit(double mm_per_unit, const std::string& what) {
  if (!std::isfinite(mm_per_unit) || !(mm_per_unit > 0))
    throw invalid_input("gltf.units", what + ": mm_per_unit must be finite and positive, got " +
                                          std::to_string(mm_per_unit));
}
}  // namespace detail

#ifdef OPTIMARK_HAS_TINYGLTF
namespace detail {

/// The bytes of `accessor`'s buffer view, checked. `base_of_sparse`: a sparse accessor's base
/// is read (gltf_floats applies its substitutions); otherwise sparse accessors are refused.
inline const unsigned char* gltf_data(const tinygltf::Model& m, int accessor, int components, int component_type,
                                      std::size_t& stride, std::size_t& count, const std::string& name,
                                      bool base_of_sparse = false) {
  if (accessor < 0 || accessor >= int(m.accessors.size()))
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + " does not exist");
  const tinygltf::Accessor& a = m.accessors[std::size_t(accessor)];
  if (a.sparse.isSparse && !base_of_sparse)
    throw parse_error("gltf.accessor", name, "", "sparse accessors are not supported here");
  if (component_type >= 0 && a.componentType != component_type)
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + ": component type " +
                                                     std::to_string(a.componentType) + ", expected " +
                                                     std::to_string(component_type) + " (float)");
  if (tinygltf::GetNumComponentsInType(std::uint32_t(a.type)) != components)
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + ": " +
                                                     std::to_string(tinygltf::GetNumComponentsInType(std::uint32_t(a.type))) +
                                                     " components, expected " + std::to_string(components));
  if (a.bufferView < 0 || a.bufferView >= int(m.bufferViews.size()))
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + " has no buffer view");
  const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
  if (v.buffer < 0 || v.buffer >= int(m.buffers.size()))
    throw parse_error("gltf.accessor", name, "", "buffer view " + std::to_string(a.bufferView) + " names buffer " +
                                                     std::to_string(v.buffer) + ", which does not exist");
  const tinygltf::Buffer& b = m.buffers[std::size_t(v.buffer)];
  const int component_bytes = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
  if (component_bytes <= 0)
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + ": unknown component type " +
                                                     std::to_string(a.componentType));
  const std::size_t elem = std::size_t(component_bytes) * std::size_t(components);
  stride = v.byteStride ? v.byteStride : elem;
  count = a.count;
  // Every size below comes from the file: compare by subtraction so that no sum can wrap.
  const std::size_t size = b.data.size();
  if (v.byteOffset > size || v.byteLength > size - v.byteOffset)
    throw parse_error("gltf.accessor", name, "", "buffer view " + std::to_string(a.bufferView) + " lies outside its buffer");
  if (stride < elem)
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + ": byteStride " +
                                                     std::to_string(stride) + " is shorter than its element (" +
                                                     std::to_string(elem) + " bytes)");
  const std::size_t room = v.byteLength;  // the accessor must lie inside its buffer view
  if (count > 0 && (a.byteOffset > room || elem > room - a.byteOffset ||
                    count - 1 > (room - a.byteOffset - elem) / stride))
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + " (" + std::to_string(count) +
                                                     " elements) reads past its buffer view");
  const std::size_t begin = v.byteOffset + a.byteOffset;
  return b.data.data() + begin;
}

/// A sparse accessor's substitutions applied to `out` (its base, [count, components]): every
/// index and offset checked against its buffer view; indices strictly increasing.
inline void gltf_sparse_substitute(const tinygltf::Model& m, int accessor, int components, Eigen::MatrixXd& out,
                                   const std::string& name) {
  const tinygltf::Accessor& a = m.accessors[std::size_t(accessor)];
  const auto& sp = a.sparse;
  const std::string where = "accessor " + std::to_string(accessor) + ": ";
  if (sp.count < 1 || std::size_t(sp.count) > a.count)
    throw parse_error("gltf.accessor", name, "", where + "sparse count " + std::to_string(sp.count) + " outside [1, " +
                                                     std::to_string(a.count) + "]");
  const auto span = [&](int bv, int offset, std::size_t bytes) -> const unsigned char* {
    if (bv < 0 || bv >= int(m.bufferViews.size()) || offset < 0)
      throw parse_error("gltf.accessor", name, "", where + "sparse buffer view " + std::to_string(bv) + " does not exist");
    const tinygltf::BufferView& view = m.bufferViews[std::size_t(bv)];
    if (view.buffer < 0 || view.buffer >= int(m.buffers.size()))
      throw parse_error("gltf.accessor", name, "", where + "a sparse buffer view names no buffer");
    const std::size_t size = m.buffers[std::size_t(view.buffer)].data.size();
    if (view.byteOffset > size || view.byteLength > size - view.byteOffset || std::size_t(offset) > view.byteLength ||
        bytes > view.byteLength - std::size_t(offset))
      throw parse_error("gltf.accessor", name, "", where + "sparse data outside its buffer view");
    return m.buffers[std::size_t(view.buffer)].data.data() + view.byteOffset + std::size_t(offset);
  };
  const std::size_t n = std::size_t(sp.count);
  const int type = sp.indices.componentType;
  const std::size_t isize = type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT     ? 4
                            : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                            : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE  ? 1
                                                                             : 0;
  if (isize == 0) throw parse_error("gltf.accessor", name, "", where + "sparse indices must be unsigned byte, short or int");
  const std::size_t elem = 4 * std::size_t(components);
  const unsigned char* ip = span(sp.indices.bufferView, sp.indices.byteOffset, n * isize);
  const unsigned char* vp = span(sp.values.bufferView, sp.values.byteOffset, n * elem);
  std::uint64_t previous = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t ix = 0;
    if (isize == 4) {
      std::uint32_t x;
      std::memcpy(&x, ip + 4 * i, 4);
      ix = x;
    } else if (isize == 2) {
      std::uint16_t x;
      std::memcpy(&x, ip + 2 * i, 2);
      ix = x;
    } else {
      ix = ip[i];
    }
    if (ix >= std::uint64_t(out.rows()) || (i > 0 && ix <= previous))
      throw parse_error("gltf.accessor", name, "", where + "sparse index " + std::to_string(ix) +
                                                       " out of order or past its " + std::to_string(out.rows()) +
                                                       " elements");
    previous = ix;
    for (int c = 0; c < components; ++c) {
      float f;
      std::memcpy(&f, vp + i * elem + std::size_t(c) * 4, 4);
      if (!std::isfinite(f))
        throw parse_error("gltf.not_finite", name, "", where + "sparse element " + std::to_string(i) + ": a non-finite float");
      out(Index(ix), c) = f;
    }
  }
}

/// An accessor's elements from its buffer view (`components` floats each, every one finite);
/// `base_of_sparse`: the accessor may be sparse (these are then its base values).
inline Eigen::MatrixXd gltf_float_elements(const tinygltf::Model& m, int accessor, int components,
                                           const std::string& name, bool base_of_sparse) {
  std::size_t stride = 0, count = 0;
  const unsigned char* p =
      gltf_data(m, accessor, components, TINYGLTF_COMPONENT_TYPE_FLOAT, stride, count, name, base_of_sparse);
  Eigen::MatrixXd out(Index(count), components);
  for (std::size_t i = 0; i < count; ++i)
    for (int c = 0; c < components; ++c) {
      float f;
      std::memcpy(&f, p + i * stride + std::size_t(c) * 4, 4);
      if (!std::isfinite(f))
        throw parse_error("gltf.not_finite", name, "", "accessor " + std::to_string(accessor) + ", element " +
                                                           std::to_string(i) + ": a non-finite float");
      out(Index(i), c) = f;
    }
  return out;
}

inline Eigen::MatrixXd gltf_floats(const tinygltf::Model& m, int accessor, int components, const std::string& name) {
  // Without a buffer view an accessor is zeros (glTF 2.0, "Accessors"), sparse data or not.
  const bool no_view = accessor >= 0 && accessor < int(m.accessors.size()) && m.accessors[std::size_t(accessor)].bufferView < 0;
  if (accessor >= 0 && accessor < int(m.accessors.size()) && (m.accessors[std::size_t(accessor)].sparse.isSparse || no_view)) {
    const tinygltf::Accessor& a = m.accessors[std::size_t(accessor)];
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
        tinygltf::GetNumComponentsInType(std::uint32_t(a.type)) != components)
      throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + " is not " +
                                                       std::to_string(components) + " floats an element");
    Eigen::MatrixXd out;
    if (a.bufferView < 0) {  // zeros, then the substitutions
      // Its count comes from the file alone: bounded by the bytes the file holds (every real
      // mesh has its POSITION data there), so that a hostile count cannot allocate gigabytes.
      std::size_t held = std::size_t(1) << 16;
      for (const auto& b : m.buffers) held += b.data.size();
      if (a.count > held)
        throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + ": " +
                                                         std::to_string(a.count) +
                                                         " elements without a buffer view, more than the file holds");
      out = Eigen::MatrixXd::Zero(Index(a.count), components);
    } else {
      out = gltf_float_elements(m, accessor, components, name, true);
    }
    if (a.sparse.isSparse) gltf_sparse_substitute(m, accessor, components, out, name);
    return out;
  }
  return gltf_float_elements(m, accessor, components, name, false);
}

inline std::vector<Index> gltf_indices(const tinygltf::Model& m, int accessor, const std::string& name) {
  std::size_t stride = 0, count = 0;
  const unsigned char* p = gltf_data(m, accessor, 1, -1, stride, count, name);
  const int type = m.accessors[std::size_t(accessor)].componentType;
  std::vector<Index> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* q = p + i * stride;
    if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) out[i] = *q;
    else if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t v;
      std::memcpy(&v, q, 2);
      out[i] = v;
    } else if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      std::uint32_t v;
      std::memcpy(&v, q, 4);
      out[i] = v;
    } else {
      throw parse_error("gltf.indices", name, "", "indices must be unsigned byte, short or int");
    }
  }
  return out;
}

inline bool gltf_skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
                            int, void*) {
  return true;
}

/// A node's local transform: its matrix (column-major, 16 numbers) or T * R * S.
inline Eigen::Matrix4d gltf_local_transform(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int k = 0; k < 16; ++k) m(k % 4, k / 4) = n.matrix[std::size_t(k)];
    return m;
  }
  if (n.scale.size() == 3) m.topLeftCorner<3, 3>() = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]).asDiagonal();
  if (n.rotation.size() == 4) {  // glTF quaternions are (x, y, z, w)
    const Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    m.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix() * m.topLeftCorner<3, 3>();
  }
  if (n.translation.size() == 3) m.topRightCorner<3, 1>() = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  return m;
}

/// World transform of the first node instancing `mesh` (depth first from the default scene's
/// roots, or every scene's), or false. Each node is visited once (a malformed file's cycles
/// end there).
inline bool gltf_mesh_transform(const tinygltf::Model& model, int mesh, Eigen::Matrix4d& world) {
  std::vector<char> seen(model.nodes.size(), 0);
  std::vector<std::pair<int, Eigen::Matrix4d>> stack;
  std::vector<int> roots;
  const int scene = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size()) ? model.defaultScene : -1;
  if (scene >= 0) roots = model.scenes[std::size_t(scene)].nodes;
  else
    for (const auto& sc : model.scenes) roots.insert(roots.end(), sc.nodes.begin(), sc.nodes.end());
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.emplace_back(*it, Eigen::Matrix4d::Identity());
  while (!stack.empty()) {
    const auto [i, parent] = stack.back();
    stack.pop_back();
    if (i < 0 || i >= int(model.nodes.size()) || seen[std::size_t(i)]) continue;
    seen[std::size_t(i)] = 1;
    const tinygltf::Node& n = model.nodes[std::size_t(i)];
    const Eigen::Matrix4d w = parent * gltf_local_transform(n);
    if (n.mesh == mesh) {
      world = w;
      return true;
    }
    for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.emplace_back(*c, w);
  }
  return false;
}

inline bool gltf_no_file_exists(const std::string&, void*) { return false; }
inline bool gltf_no_file_read(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err += "external file '" + path + "' not read: glTF parsed from memory must embed its buffers\n";
  return false;
}

/// The mesh of glTF bytes (.gltf text, or .glb when they start with "glTF"). `base_dir`: the
/// folder external buffers are read from; nullptr = none is read (parse_gltf_mesh). The
/// callers have checked mm_per_unit.
inline GltfMesh gltf_mesh_from_bytes(const std::string& bytes, const std::string& path, const std::string* base_dir,
                                     double mm_per_unit) {
  if (bytes.size() > std::numeric_limits<unsigned>::max())
    throw parse_error("gltf.too_large", path, "", "tinygltf reads at most 4 GiB");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&gltf_skip_image, nullptr);
  if (!base_dir)
    loader.SetFsCallbacks({&gltf_no_file_exists, &tinygltf::ExpandFilePath, &gltf_no_file_read,
                           &tinygltf::WriteWholeFile, nullptr});
  tinygltf::Model model;
  std::string err, warn;
  const std::string base = base_dir ? *base_dir : std::string();
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  bool ok = false;
  try {  // tinygltf reports through `err`; a throw from inside it is refused the same way
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                              unsigned(bytes.size()), base)
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base);
  } catch (const std::exception& e) {
    err = e.what();
  }
  if (!ok) throw parse_error("gltf.read", path, "", err.empty() ? "tinygltf could not read the file" : err);
  if (model.meshes.empty()) throw parse_error("gltf.no_mesh", path, "", "the file holds no mesh");
  const tinygltf::Mesh& gm = model.meshes.front();
  GltfMesh out;
  std::vector<Eigen::MatrixXd> pos, nrm, uv;
  std::vector<std::vector<Eigen::MatrixXd>> targets;
  bool normals = true, texcoords = true;
  Index offset = 0;
  for (const tinygltf::Primitive& p : gm.primitives) {
    if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_POINTS)
      throw parse_error("gltf.mode", path, "", "primitive mode " + std::to_string(p.mode) +
                                                   " (only TRIANGLES and POINTS are read)");
    const auto at = p.attributes.find("POSITION");
    if (at == p.attributes.end()) throw parse_error("gltf.position", path, "", "a primitive has no POSITION");
    pos.push_back(gltf_floats(model, at->second, 3, path));
    const Index n = pos.back().rows();
    const auto na = p.attributes.find("NORMAL"), ta = p.attributes.find("TEXCOORD_0");
    normals = normals && na != p.attributes.end();
    texcoords = texcoords && ta != p.attributes.end();
    // Every attribute of a primitive has one element per vertex (glTF 2.0, "Meshes").
    const auto per_vertex = [&](Eigen::MatrixXd m, const char* what) {
      if (m.rows() != n)
        throw parse_error("gltf.accessor", path, "", std::string(what) + " has " + std::to_string(m.rows()) +
                                                         " elements for the " + std::to_string(n) +
                                                         " positions of its primitive");
      return m;
    };
    if (normals) nrm.push_back(per_vertex(gltf_floats(model, na->second, 3, path), "NORMAL"));
    if (texcoords) uv.push_back(per_vertex(gltf_floats(model, ta->second, 2, path), "TEXCOORD_0"));
    if (p.mode != TINYGLTF_MODE_POINTS) {
      std::vector<Index> ix;
      if (p.indices >= 0) ix = gltf_indices(model, p.indices, path);
      else
        for (Index i = 0; i < n; ++i) ix.push_back(i);
      if (ix.size() % 3 != 0)
        throw parse_error("gltf.indices", path, "", std::to_string(ix.size()) + " triangle indices (not a multiple of 3)");
      for (std::size_t i = 0; i < ix.size(); i += 3) {
        MeshFace f;
        for (std::size_t c = 0; c < 3; ++c) {
          if (ix[i + c] >= n)
            throw parse_error("gltf.indices", path, "", "index " + std::to_string(ix[i + c]) + " past the " +
                                                            std::to_string(n) + " vertices of its primitive");
          f.vertex.push_back(offset + ix[i + c]);
        }
        out.mesh.faces.push_back(std::move(f));
      }
    }
    for (std::size_t t = 0; t < p.targets.size(); ++t) {
      if (targets.size() <= t) targets.resize(t + 1);
      const auto tp = p.targets[t].find("POSITION");
      targets[t].push_back(tp == p.targets[t].end()
                               ? Eigen::MatrixXd::Zero(n, 3)
                               : per_vertex(gltf_floats(model, tp->second, 3, path), "a morph target's POSITION"));
    }
    offset += n;
  }
  const auto stack = [](const std::vector<Eigen::MatrixXd>& parts, Index cols) {
    Index rows = 0;
    for (const auto& p : parts) rows += p.rows();
    Eigen::MatrixXd m(rows, cols);
    Index r = 0;
    for (const auto& p : parts) {
      m.middleRows(r, p.rows()) = p;
      r += p.rows();
    }
    return m;
  };
  out.mesh.vertices = stack(pos, 3);
  if (normals && !nrm.empty()) out.mesh.normals = stack(nrm, 3);
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
  if (gltf_mesh_transform(model, 0, out.node_transform) && !out.node_transform.isIdentity(0)) {
    const Eigen::Matrix4d& w = out.node_transform;
    linear = w.topLeftCorner<3, 3>();
    const double det = linear.determinant();
    if (!w.allFinite() || !std::isfinite(det) || std::abs(det) < 1e-300)
      throw parse_error("gltf.transform", path, "", "the mesh's node transform is singular or not finite");
    out.mesh.vertices = ((out.mesh.vertices * linear.transpose()).rowwise() + w.topRightCorner<3, 1>().transpose()).eval();
    if (out.mesh.normals.rows()) {
      const Eigen::Matrix3d nt = linear.inverse().transpose();
      out.mesh.normals = (out.mesh.normals * nt.transpose()).eval();
      for (Index i = 0; i < out.mesh.normals.rows(); ++i) {
        const double len = out.mesh.normals.row(i).norm();
        if (len > 0) out.mesh.normals.row(i) /= len;
      }
    }
  }
  out.mesh.vertices *= mm_per_unit;
  if (texcoords && !uv.empty()) out.mesh.texcoords = stack(uv, 2);
  for (MeshFace& f : out.mesh.faces) {
    if (out.mesh.normals.rows()) f.normal = f.vertex;
    if (out.mesh.texcoords.rows()) f.texcoord = f.vertex;
  }
  for (const auto& t : targets) {
    if (t.size() != gm.primitives.size())
      throw parse_error("gltf.targets", path, "", "primitives have different numbers of morph targets");
    out.morph_targets.push_back(stack(t, 3) * linear.transpose() * mm_per_unit);
  }
  if (!model.animations.empty() && !model.animations[0].samplers.empty()) {
    const Eigen::MatrixXd t = gltf_floats(model, model.animations[0].samplers[0].input, 1, path);
    for (Index i = 0; i < t.rows(); ++i) out.key_times.push_back(t(i, 0));
  }
  if (out.mesh.vertices.rows() == 0) throw parse_error("gltf.no_mesh", path, "", "the mesh has no vertex");
  // Finite floats can still overflow through the node transform or the unit.
  const auto finite = [&](const Eigen::MatrixXd& m, const std::string& what) {
    if (!m.allFinite())
      throw parse_error("gltf.not_finite", path, "", what + " overflows a double once placed and converted to mm");
  };
  finite(out.mesh.vertices, "a vertex position");
  finite(out.mesh.normals, "a normal");
  for (const auto& t : out.morph_targets) finite(t, "a morph target delta");
  return out;
}

}  // namespace detail

/// Reads a .gltf or .glb file (see the top of this header); external buffers are read from
/// the file's folder. mm_per_unit: millimetres per file unit. default = gltf_mm_per_unit
/// (metres). Throws io_error, parse_error.
inline GltfMesh read_gltf_mesh(const std::string& path, double mm_per_unit = gltf_mm_per_unit) {
  detail::check_mm_per_unit(mm_per_unit, "reading '" + path + "'");
  const std::string base = std::filesystem::path(path).parent_path().string();
  return detail::gltf_mesh_from_bytes(read_file(path), path, &base, mm_per_unit);
}

/// Parses glTF bytes held in memory (.gltf text, or .glb when they start with "glTF"); `name`
/// names the source in messages. No file is read: a buffer that is not embedded (a data: URI,
/// or the .glb BIN chunk) is refused (gltf.read). Throws parse_error.
inline GltfMesh parse_gltf_mesh(const std::string& bytes, const std::string& name,
                                double mm_per_unit = gltf_mm_per_unit) {
  detail::check_mm_per_unit(mm_per_unit, "reading '" + name + "'");
  return detail::gltf_mesh_from_bytes(bytes, name, nullptr, mm_per_unit);
}

/// The glTF text (or .glb bytes when `binary`) of `sequence` driven on `mesh` (see the top);
/// mesh and sequence in mm, written in units of mm_per_unit mm. default = metres.
inline std::string format_gltf_animation(const Mesh& mesh, const DrivenSequence& sequence, bool binary = false,
                                         const std::string& node_name = "optimark_face",
                                         double mm_per_unit = gltf_mm_per_unit) {
  detail::check_mm_per_unit(mm_per_unit, "writing glTF");
  validate_mesh(mesh);
  const Index v = mesh.vertex_count(), frames = Index(sequence.positions.size());
  if (frames == 0) throw invalid_input("gltf.empty", "no frame to write");
  for (const auto& p : sequence.positions)
    if (p.rows() != v || p.cols() != 3)
      throw invalid_input("gltf.size", "a frame has [" + std::to_string(p.rows()) + ", " + std::to_string(p.cols()) +
                                           "] positions, the mesh " + std::to_string(v) + " vertices");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "optimark";
  tinygltf::Buffer buffer;
  const auto append = [&](const void* data, std::size_t bytes) {
    while (buffer.data.size() % 4) buffer.data.push_back(0);
    const std::size_t at = buffer.data.size();
    buffer.data.resize(at + bytes);
    std::memcpy(buffer.data.data() + at, data, bytes);
    return at;
  };
  const auto view = [&](std::size_t offset, std::size_t bytes, int target) {
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = offset;
    bv.byteLength = bytes;
    bv.target = target;
    m.bufferViews.push_back(bv);
    return int(m.bufferViews.size() - 1);
  };
  const auto vec3_accessor = [&](const Eigen::MatrixXd& p) {
    std::vector<float> f(std::size_t(3 * p.rows()));
    std::vector<double> lo(3, 0), hi(3, 0);
    for (Index i = 0; i < p.rows(); ++i)
      for (int a = 0; a < 3; ++a) {
        f[std::size_t(3 * i + a)] = float(p(i, a));
        const double x = double(f[std::size_t(3 * i + a)]);
        if (!std::isfinite(p(i, a)))
          throw invalid_input("gltf.not_finite", "writing glTF: a position or delta is NaN or infinite");
        if (!std::isfinite(x))  // glTF stores float: beyond 3.4e38 file units is not representable
          throw invalid_input("gltf.range", "writing glTF: " + std::to_string(p(i, a)) +
                                                " file units does not fit a float");
        if (i == 0 || x < lo[std::size_t(a)]) lo[std::size_t(a)] = x;
        if (i == 0 || x > hi[std::size_t(a)]) hi[std::size_t(a)] = x;
      }
    const std::size_t at = append(f.data(), f.size() * 4);
    tinygltf::Accessor acc;
    acc.bufferView = view(at, f.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.count = std::size_t(p.rows());
    acc.type = TINYGLTF_TYPE_VEC3;
    acc.minValues = lo;
    acc.maxValues = hi;
    m.accessors.push_back(acc);
    return int(m.accessors.size() - 1);
  };
  tinygltf::Primitive prim;
  const double unit = 1.0 / mm_per_unit;
  prim.attributes["POSITION"] = vec3_accessor(mesh.vertices * unit);
  if (mesh.faces.empty()) {
    prim.mode = TINYGLTF_MODE_POINTS;
  } else {
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const auto tri = triangulate(mesh);
    std::vector<std::uint32_t> ix;
    for (Index r = 0; r < tri.rows(); ++r)
      for (int c = 0; c < 3; ++c) ix.push_back(std::uint32_t(tri(r, c)));
    const std::size_t at = append(ix.data(), ix.size() * 4);
    tinygltf::Accessor acc;
    acc.bufferView = view(at, ix.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.count = ix.size();
    acc.type = TINYGLTF_TYPE_SCALAR;
    m.accessors.push_back(acc);
    prim.indices = int(m.accessors.size() - 1);
  }
  std::vector<tinygltf::Value> names;
  for (Index f = 0; f < frames; ++f) {
    prim.targets.push_back({{"POSITION", vec3_accessor((sequence.positions[std::size_t(f)] - mesh.vertices) * unit)}});
    names.emplace_back("frame_" + std::to_string(sequence.frames.size() == std::size_t(frames)
                                                      ? sequence.frames[std::size_t(f)]
                                                      : f));
  }
  tinygltf::Mesh gm;
  gm.name = node_name;
  gm.primitives.push_back(prim);
  gm.weights.assign(std::size_t(frames), 0.0);
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(names);
  gm.extras = tinygltf::Value(extras);
  m.meshes.push_back(gm);
  tinygltf::Node node;
  node.name = node_name;
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  // The animation: times and one-hot weights.
  std::vector<float> times(static_cast<std::size_t>(frames)), weights(static_cast<std::size_t>(frames * frames), 0.0f);
  const double t0 = sequence.frames.empty() ? 0.0 : double(sequence.frames.front());
  for (Index f = 0; f < frames; ++f) {
    const double frame = sequence.frames.size() == std::size_t(frames) ? double(sequence.frames[std::size_t(f)]) : double(f);
    times[std::size_t(f)] = float((frame - t0) / sequence.frame_rate);
    weights[std::size_t(f * frames + f)] = 1.0f;
  }
  // Float scalars in a buffer view of their own; the accessor's index.
  const auto scalar_accessor = [&](const std::vector<float>& values, bool min_max) {
    tinygltf::Accessor acc;
    acc.bufferView = view(append(values.data(), values.size() * 4), values.size() * 4, 0);
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.count = values.size();
    acc.type = TINYGLTF_TYPE_SCALAR;
    if (min_max) {  // required of an animation sampler's input (the times, increasing)
      acc.minValues = {double(values.front())};
      acc.maxValues = {double(values.back())};
    }
    m.accessors.push_back(acc);
    return int(m.accessors.size() - 1);
  };
  const int time_acc = scalar_accessor(times, true);
  const int weight_acc = scalar_accessor(weights, false);
  tinygltf::AnimationSampler sampler;
  sampler.input = time_acc;
  sampler.output = weight_acc;
  sampler.interpolation = "LINEAR";
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  tinygltf::Animation anim;
  anim.name = "drive";
  anim.samplers.push_back(sampler);
  anim.channels.push_back(channel);
  m.animations.push_back(anim);
  m.buffers.push_back(buffer);

  tinygltf::TinyGLTF writer;
  std::ostringstream s;
  if (!writer.WriteGltfSceneToStream(&m, s, !binary, binary))
    throw io_error("tinygltf could not serialise the glTF model");
  return s.str();
}

#else  // no tinygltf

inline GltfMesh read_gltf_mesh(const std::string& path, double = gltf_mm_per_unit) {
  throw invalid_input("gltf.unavailable", "cannot read '" + path + "': optimark was built without tinygltf (libtinygltf-dev)");
}
inline GltfMesh parse_gltf_mesh(const std::string&, const std::string& name, double = gltf_mm_per_unit) {
  throw invalid_input("gltf.unavailable", "cannot read '" + name + "': optimark was built without tinygltf (libtinygltf-dev)");
}
inline std::string format_gltf_animation(const Mesh&, const DrivenSequence&, bool = false,
                                         const std::string& = "", double = gltf_mm_per_unit) {
  throw invalid_input("gltf.unavailable", "cannot write glTF: optimark was built without tinygltf (libtinygltf-dev)");
}

#endif

/// The mesh of a .gltf or .glb file (read_gltf_mesh without the animation), in mm.
inline Mesh read_gltf(const std::string& path, double mm_per_unit = gltf_mm_per_unit) {
  return read_gltf_mesh(path, mm_per_unit).mesh;
}

/// The mesh of glTF bytes in memory (parse_gltf_mesh without the animation), in mm.
inline Mesh parse_gltf(const std::string& bytes, const std::string& name, double mm_per_unit = gltf_mm_per_unit) {
  return parse_gltf_mesh(bytes, name, mm_per_unit).mesh;
}

/// Writes the driven sequence as .gltf (text, buffers as base64) or, for a path ending in
/// .glb (any case), binary glTF; in metres unless mm_per_unit says otherwise.
inline void write_gltf_animation(const std::string& path, const Mesh& mesh, const DrivenSequence& sequence,
                                 double mm_per_unit = gltf_mm_per_unit) {
  write_file(path, format_gltf_animation(mesh, sequence, extension_of(path) == "glb", "optimark_face", mm_per_unit));
}

}  // namespace io
}  // namespace optimark
