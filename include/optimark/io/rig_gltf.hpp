// A driving model (rig/driving_model.hpp) as one glTF 2.0 file, through tinygltf, and read back.
// Blender's glTF importer reads it as a mesh with one shape key per layout-marker axis.
//
// Units: glTF's metre for positions; morph target deltas are metres of vertex displacement per
// 1 mm of marker displacement; morph weights (the take's animation) are the markers'
// displacements in mm. So Blender's shape-key sum, base + sum_i weight_i target_i, is the
// model's rest + c + d(t) W, in metres. A model with weight_unit_mm = u != 1 (rig --weight-unit
// cm: u = 10) writes targets per u mm and weights in units of u mm, and says so in
// extras.optimark.weight_unit_mm: Blender clamps a shape key's value to -10..10, so in mm a
// marker may move at most 10 mm per axis, in cm 100 mm.
//
// The file:
//   - mesh 0 ("optimark_rig"), one primitive: POSITION = the model's vertices at d = 0,
//     rest + c (float, m); TRIANGLES by fan triangulation of the faces given, or POINTS;
//   - morph target 3k + a = row 3k + a of W: every vertex's displacement (m) per mm of marker
//     k's axis a (a = x, y, z). A target that moves fewer than 3/4 of the vertices is a sparse
//     accessor (no buffer view: zeros, then the moved vertices' indices, uint32 ascending, and
//     deltas); a target that moves none has neither (all zeros, as glTF 2.0 allows);
//   - the mesh's extras: "targetNames" = ["<marker>.x", "<marker>.y", "<marker>.z", ...]
//     (Blender's shape-key names) and "optimark" = rig_info(model): the format and version,
//     the model, the markers and their rest positions (mm), the ridge, what it was fitted on
//     and its held-out error (see rig_info below);
//   - node 0 ("optimark_rig") instancing mesh 0, in scene 0;
//   - a take (format_rig_gltf with an animation): animation 0 ("drive"), times in s from 0 at
//     the first exported frame, weights = the markers' displacements in mm, LINEAR, on node 0.
// The file's size does not depend on the frames fitted on; a take adds 4 (3K + 1) bytes a frame.
//
// Reading (read_rig_gltf / parse_rig_gltf) refuses, with the file's name: bytes that are
// neither glTF binary nor glTF JSON, and a glTF with no optimark rig in it ("rig.not_a_rig"); a
// file tinygltf cannot read, e.g. one cut anywhere ("rig.read"); a rig whose parts do not agree
// (the count of targets, their names, their sizes: "rig.malformed"; an accessor or a sparse
// index out of bounds or order: "gltf.accessor"; "gltf.not_finite"). The model read back has rest = the file's base mesh
// (rest + c) and c = 0: the same driven positions, to float precision.
//
// Needs tinygltf and nlohmann/json; the tinygltf implementation as io/gltf.hpp says.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../rig/driving_model.hpp"
#include "../rig/mesh.hpp"
#include "../version.hpp"
#include "detail/file_io.hpp"
#include "gltf.hpp"

namespace optimark {
namespace io {

/// The format's name and version in extras.optimark.
inline constexpr const char* rig_format = "optimark-rig";
inline constexpr int rig_format_version = 1;

/// An animation of a rig's morph weights: a take.
struct RigAnimation {
  std::vector<double> times;  // size = [F], s, increasing
  Eigen::MatrixXd weights;    // size = [F, 3K], mm: the markers' displacements (written / weight_unit_mm)
};

/// A rig file read back.
struct RigFile {
  DrivingModel model;          // rest = the file's base mesh (rest + c), offset = 0
  Mesh mesh;                   // the base mesh (mm) and its triangles
  nlohmann::ordered_json info; // extras.optimark as written
  Index animation_frames = 0;  // keys of a take's animation (0: a rig)
};

/// extras.optimark of `model`: {"format", "version", "generator", "model", "markers",
/// "marker_rest_mm", "ridge", "max_markers" (sparse), "vertices", "units", "offset_max_mm",
/// "fitted_on": {"source", "capture_frames", "frames", "first_frame", "stride",
/// "dense_markers", "vertices"}, "held_out": {"protocol", "folds", "rmse_mm", "edge_rmse_mm",
/// "edges", "edges_from"}, "ridge_search": {"candidates", "rmse_mm"}}. An undefined value (an
/// error not measured, no search) is left out rather than written null: tinygltf reads nulls
/// and empty lists back as nothing, and a rig read and written again keeps its bytes.
namespace detail {
inline std::string number_text(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}
}  // namespace detail

inline nlohmann::ordered_json rig_info(const DrivingModel& m) {
  using J = nlohmann::ordered_json;
  J j;
  j["format"] = rig_format;
  j["version"] = rig_format_version;
  j["generator"] = std::string("optimark ") + version_string;
  j["model"] = m.model;
  j["markers"] = m.markers;
  J rest = J::array();
  for (Index k = 0; k < m.marker_rest.rows(); ++k)
    rest.push_back({m.marker_rest(k, 0), m.marker_rest(k, 1), m.marker_rest(k, 2)});
  j["marker_rest_mm"] = rest;
  j["ridge"] = m.ridge;
  if (m.model == "sparse") j["max_markers"] = m.max_markers;
  j["vertices"] = m.vertices();
  if (m.weight_unit_mm == 1) {  // the default: the file as it always was
    j["units"] = {{"positions", "m"},
                  {"targets", "m of vertex displacement per mm of marker displacement"},
                  {"weights", "mm of marker displacement from its rest frame"}};
  } else {
    const std::string u = m.weight_unit_mm == 10 ? std::string("cm") : detail::number_text(m.weight_unit_mm) + " mm";
    j["units"] = {{"positions", "m"},
                  {"targets", "m of vertex displacement per " + u + " of marker displacement"},
                  {"weights", u + " of marker displacement from its rest frame"}};
    j["weight_unit_mm"] = m.weight_unit_mm;
  }
  j["offset_max_mm"] = m.offset.size() ? m.offset.cwiseAbs().maxCoeff() : 0.0;
  J fit;
  fit["source"] = m.fit.source;
  fit["capture_frames"] = m.fit.capture_frames;
  fit["frames"] = Index(m.fit.frames.size());
  fit["first_frame"] = m.fit.frames.empty() ? Index(-1) : m.fit.frames.front();
  fit["stride"] = m.fit.stride;
  fit["dense_markers"] = m.fit.dense_markers;
  fit["vertices"] = m.fit.vertices;
  j["fitted_on"] = fit;
  J held;
  held["protocol"] = m.fit.folds > 0
                         ? "each of " + std::to_string(m.fit.folds) +
                               " contiguous blocks of the frames reconstructed by the model fitted on the others, at the "
                               "chosen ridge (chosen by the same blocks)"
                         : std::string("nothing fitted: every frame");
  held["folds"] = m.fit.folds;
  if (std::isfinite(m.fit.rmse_mm)) held["rmse_mm"] = m.fit.rmse_mm;
  if (std::isfinite(m.fit.edge_rmse_mm)) held["edge_rmse_mm"] = m.fit.edge_rmse_mm;
  held["edges"] = m.fit.edges;
  if (!m.fit.edges_from.empty()) held["edges_from"] = m.fit.edges_from;
  j["held_out"] = held;
  // The search, when there was one (each candidate scored).
  bool scored = m.fit.ridge_candidates.size() > 1 && m.fit.ridge_rmse_mm.size() == m.fit.ridge_candidates.size();
  for (double e : m.fit.ridge_rmse_mm) scored = scored && std::isfinite(e);
  if (scored) j["ridge_search"] = {{"candidates", m.fit.ridge_candidates}, {"rmse_mm", m.fit.ridge_rmse_mm}};
  return j;
}

#ifdef OPTIMARK_HAS_TINYGLTF
namespace detail {
inline tinygltf::Value to_gltf_value(const nlohmann::ordered_json& j) {
  if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
  if (j.is_number_integer() && j.get<long long>() >= std::numeric_limits<int>::min() &&
      j.get<long long>() <= std::numeric_limits<int>::max())
    return tinygltf::Value(int(j.get<long long>()));
  if (j.is_number()) return tinygltf::Value(j.get<double>());
  if (j.is_string()) return tinygltf::Value(j.get<std::string>());
  if (j.is_array()) {
    tinygltf::Value::Array a;
    for (const auto& e : j) a.push_back(to_gltf_value(e));
    return tinygltf::Value(std::move(a));
  }
  if (j.is_object()) {
    tinygltf::Value::Object o;
    for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = to_gltf_value(it.value());
    return tinygltf::Value(std::move(o));
  }
  return tinygltf::Value();
}

inline nlohmann::ordered_json from_gltf_value(const tinygltf::Value& v) {
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.Get<int>();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsArray()) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(from_gltf_value(v.Get(int(i))));
    return a;
  }
  if (v.IsObject()) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const std::string& k : v.Keys()) o[k] = from_gltf_value(v.Get(k));
    return o;
  }
  return nullptr;
}
}  // namespace detail

/// The glTF of `model` (see the top): binary (.glb) bytes, or JSON text when !binary. `faces`:
/// the mesh's polygons over the model's vertices (empty: POINTS). `info`: extras.optimark
/// (default: rig_info(model)). `animation`: a take's morph weights, or nullptr.
inline std::string format_rig_gltf(const DrivingModel& model, const std::vector<MeshFace>& faces, bool binary = true,
                                   const RigAnimation* animation = nullptr, const nlohmann::ordered_json* info = nullptr) {
  model.check();
  const Index v = model.vertices(), k = model.marker_count(), targets = 3 * k;
  Mesh base;
  base.vertices = model.rest;
  for (Index i = 0; i < v; ++i)
    for (Index b = 0; b < 3; ++b) base.vertices(i, b) += model.offset(3 * i + b);
  base.faces = faces;
  validate_mesh(base);
  if (animation) {
    if (animation->weights.cols() != targets || Index(animation->times.size()) != animation->weights.rows() ||
        animation->times.empty())
      throw invalid_input("rig.animation", "a take needs one time and " + std::to_string(targets) +
                                               " weights per frame, got " + std::to_string(animation->times.size()) +
                                               " times and weights [" + std::to_string(animation->weights.rows()) + ", " +
                                               std::to_string(animation->weights.cols()) + "]");
    for (std::size_t i = 1; i < animation->times.size(); ++i)
      if (!(animation->times[i] > animation->times[i - 1]))
        throw invalid_input("rig.animation", "a take's times must increase");
    if (!animation->weights.allFinite()) throw invalid_input("gltf.not_finite", "a take's weight is NaN or infinite");
  }
  const double unit = 1.0 / gltf_mm_per_unit;
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = std::string("optimark ") + version_string;
  tinygltf::Buffer buffer;
  const auto append = [&](const void* data, std::size_t bytes) {
    while (buffer.data.size() % 4) buffer.data.push_back(0);
    const std::size_t at = buffer.data.size();
    buffer.data.resize(at + bytes);
    if (bytes) std::memcpy(buffer.data.data() + at, data, bytes);
    return at;
  };
  const auto view = [&](const void* data, std::size_t bytes, int target) {
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = append(data, bytes);
    bv.byteLength = bytes;
    bv.target = target;
    m.bufferViews.push_back(bv);
    return int(m.bufferViews.size() - 1);
  };
  const auto to_float = [](double x) {
    const float f = float(x);
    if (!std::isfinite(x)) throw invalid_input("gltf.not_finite", "writing a rig: a position or delta is NaN or infinite");
    if (!std::isfinite(f)) throw invalid_input("gltf.range", "writing a rig: " + std::to_string(x) + " does not fit a float");
    return f;
  };
  // A VEC3 float accessor over all v vertices from rows (index, delta); min/max over every
  // vertex (zeros included), as glTF requires of POSITION accessors.
  const auto vec3 = [&](const std::vector<std::uint32_t>& index, const std::vector<float>& values, bool sparse) {
    tinygltf::Accessor acc;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.type = TINYGLTF_TYPE_VEC3;
    acc.count = std::size_t(v);
    std::vector<double> lo(3, 0.0), hi(3, 0.0);
    const std::size_t n = index.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t a = 0; a < 3; ++a) {
        const double x = values[3 * i + a];
        if ((i == 0 && !sparse) || x < lo[a]) lo[a] = x;
        if ((i == 0 && !sparse) || x > hi[a]) hi[a] = x;
      }
    if (sparse && n < std::size_t(v))  // the vertices not listed are zero
      for (std::size_t a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], 0.0);
        hi[a] = std::max(hi[a], 0.0);
      }
    acc.minValues = lo;
    acc.maxValues = hi;
    if (!sparse) {
      acc.bufferView = view(values.data(), values.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    } else if (n > 0) {
      acc.bufferView = -1;
      acc.sparse.isSparse = true;
      acc.sparse.count = int(n);
      acc.sparse.indices.bufferView = view(index.data(), n * 4, 0);
      acc.sparse.indices.byteOffset = 0;
      acc.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      acc.sparse.values.bufferView = view(values.data(), values.size() * 4, 0);
      acc.sparse.values.byteOffset = 0;
    } else {
      acc.bufferView = -1;  // no buffer view and no sparse: all zeros
    }
    m.accessors.push_back(acc);
    return int(m.accessors.size() - 1);
  };
  tinygltf::Primitive prim;
  {
    std::vector<std::uint32_t> all;
    std::vector<float> f;
    for (Index i = 0; i < v; ++i) {
      all.push_back(std::uint32_t(i));
      for (Index b = 0; b < 3; ++b) f.push_back(to_float(base.vertices(i, b) * unit));
    }
    prim.attributes["POSITION"] = vec3(all, f, false);
  }
  if (faces.empty()) {
    prim.mode = TINYGLTF_MODE_POINTS;
  } else {
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const auto tri = triangulate(base);
    std::vector<std::uint32_t> ix;
    for (Index r = 0; r < tri.rows(); ++r)
      for (int c = 0; c < 3; ++c) ix.push_back(std::uint32_t(tri(r, c)));
    tinygltf::Accessor acc;
    acc.bufferView = view(ix.data(), ix.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.count = ix.size();
    acc.type = TINYGLTF_TYPE_SCALAR;
    m.accessors.push_back(acc);
    prim.indices = int(m.accessors.size() - 1);
  }
  // Targets are rows of W: the row-major copy visits each row's vertices in order.
  const Eigen::SparseMatrix<double, Eigen::RowMajor> rows = model.weights;
  const double per_weight = unit * model.weight_unit_mm;  // m of vertex per weight unit of marker
  std::vector<tinygltf::Value> names;
  static const char* axis[3] = {"x", "y", "z"};
  for (Index r = 0; r < targets; ++r) {
    std::vector<std::uint32_t> index;
    std::vector<float> values;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(rows, r); it; ++it) {
      const std::uint32_t vertex = std::uint32_t(it.col() / 3);
      if (index.empty() || index.back() != vertex) {
        index.push_back(vertex);
        values.insert(values.end(), 3, 0.0f);
      }
      values[values.size() - 3 + std::size_t(it.col() % 3)] = to_float(it.value() * per_weight);
    }
    // Sparse when its index and delta (16 bytes a vertex) take less than the dense deltas (12).
    const bool sparse = 4 * index.size() < 3 * std::size_t(v);
    if (!sparse) {  // dense: every vertex, in order
      std::vector<float> dense(std::size_t(3 * v), 0.0f);
      for (std::size_t i = 0; i < index.size(); ++i)
        for (std::size_t a = 0; a < 3; ++a) dense[3 * index[i] + a] = values[3 * i + a];
      std::vector<std::uint32_t> all(static_cast<std::size_t>(v));
      for (std::size_t i = 0; i < all.size(); ++i) all[i] = std::uint32_t(i);
      prim.targets.push_back({{"POSITION", vec3(all, dense, false)}});
    } else {
      prim.targets.push_back({{"POSITION", vec3(index, values, true)}});
    }
    names.emplace_back(model.markers[std::size_t(r / 3)] + "." + axis[r % 3]);
  }
  tinygltf::Mesh gm;
  gm.name = "optimark_rig";
  gm.primitives.push_back(prim);
  gm.weights.assign(std::size_t(targets), 0.0);
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(names);
  extras["optimark"] = detail::to_gltf_value(info ? *info : rig_info(model));
  gm.extras = tinygltf::Value(extras);
  m.meshes.push_back(gm);
  tinygltf::Node node;
  node.name = "optimark_rig";
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  if (animation) {
    const Index f = animation->weights.rows();
    std::vector<float> times, weights;
    for (Index i = 0; i < f; ++i) {
      times.push_back(float(animation->times[std::size_t(i)] - animation->times.front()));
      for (Index c = 0; c < targets; ++c) weights.push_back(to_float(animation->weights(i, c) / model.weight_unit_mm));
    }
    for (std::size_t i = 1; i < times.size(); ++i)
      if (!(times[i] > times[i - 1]))
        throw invalid_input("rig.animation", "two frames of the take fall on one float time; export fewer frames");
    const auto scalars = [&](const std::vector<float>& x, bool min_max) {
      tinygltf::Accessor acc;
      acc.bufferView = view(x.data(), x.size() * 4, 0);
      acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
      acc.count = x.size();
      acc.type = TINYGLTF_TYPE_SCALAR;
      if (min_max) {  // required of an animation sampler's input
        acc.minValues = {double(x.front())};
        acc.maxValues = {double(x.back())};
      }
      m.accessors.push_back(acc);
      return int(m.accessors.size() - 1);
    };
    tinygltf::AnimationSampler sampler;
    sampler.input = scalars(times, true);
    sampler.output = scalars(weights, false);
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
  }
  m.buffers.push_back(buffer);
  tinygltf::TinyGLTF writer;
  std::ostringstream s;
  if (!writer.WriteGltfSceneToStream(&m, s, !binary, binary)) throw io_error("tinygltf could not serialise the rig");
  return s.str();
}

namespace detail {
/// A morph target's VEC3 float deltas, size = [count, 3], file units: a plain accessor, a
/// sparse one (io/gltf.hpp reads both, every offset checked), or one with neither a buffer
/// view nor sparse data (zeros, as glTF 2.0 allows).
inline Eigen::MatrixXd rig_target(const tinygltf::Model& m, int accessor, Index count, const std::string& name) {
  if (accessor < 0 || accessor >= int(m.accessors.size()))
    throw parse_error("gltf.accessor", name, "", "accessor " + std::to_string(accessor) + " does not exist");
  const tinygltf::Accessor& a = m.accessors[std::size_t(accessor)];
  if (Index(a.count) != count || a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    throw parse_error("gltf.accessor", name, "", "morph target accessor " + std::to_string(accessor) +
                                                     " is not " + std::to_string(count) + " float VEC3");
  if (!a.sparse.isSparse && a.bufferView < 0) return Eigen::MatrixXd::Zero(count, 3);
  return gltf_floats(m, accessor, 3, name);
}

inline RigFile rig_from_bytes(const std::string& bytes, const std::string& path, const std::string* base_dir) {
  std::size_t first = 0;
  while (first < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[first]))) ++first;
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  if (!binary && (first >= bytes.size() || bytes[first] != '{'))
    throw parse_error("rig.not_a_rig", path, "", "not an optimark rig: neither binary glTF (.glb) nor glTF JSON");
  // JSON that is whole but no glTF (a layout report given as the rig) is no rig; JSON cut
  // short is a damaged file (rig.read below).
  if (!binary && bytes.find("\"asset\"") == std::string::npos && nlohmann::json::accept(bytes))
    throw parse_error("rig.not_a_rig", path, "", "not an optimark rig: JSON, but not glTF (no \"asset\")");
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
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                              unsigned(bytes.size()), base)
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base);
  } catch (const std::exception& e) {
    err = e.what();
  }
  if (!ok)
    throw parse_error("rig.read", path, "", "not a readable glTF file (cut short or damaged?): " +
                                                (err.empty() ? std::string("tinygltf could not read it") : err));
  const auto not_rig = [&](const std::string& why) {
    return parse_error("rig.not_a_rig", path, "", "not an optimark rig (" + why + "); write one with `optimark rig`");
  };
  if (model.meshes.empty() || model.meshes[0].primitives.size() != 1) throw not_rig("its first mesh is not one primitive");
  const tinygltf::Mesh& gm = model.meshes[0];
  if (!gm.extras.IsObject() || !gm.extras.Has("optimark")) throw not_rig("no extras.optimark on its first mesh");
  RigFile out;
  out.info = from_gltf_value(gm.extras.Get("optimark"));
  const auto& info = out.info;
  if (!info.is_object() || !info.contains("format") || info["format"] != rig_format)
    throw not_rig("extras.optimark.format is not \"" + std::string(rig_format) + "\"");
  if (!info.contains("version") || !info["version"].is_number_integer() || info["version"].get<long long>() != rig_format_version)
    throw parse_error("rig.version", path, "", "rig format version " + (info.contains("version") ? info["version"].dump() : "none") +
                                                   "; this optimark reads version " + std::to_string(rig_format_version));
  const auto malformed = [&](const std::string& why) { return parse_error("rig.malformed", path, "", why); };
  if (!info.contains("markers") || !info["markers"].is_array() || info["markers"].empty())
    throw malformed("extras.optimark.markers is not a list of marker names");
  for (const auto& n : info["markers"]) {
    if (!n.is_string() || n.get<std::string>().empty()) throw malformed("a marker name is not a non-empty string");
    for (const std::string& seen : out.model.markers)
      if (seen == n.get<std::string>()) throw malformed("marker '" + seen + "' appears twice");
    out.model.markers.push_back(n.get<std::string>());
  }
  if (!info.contains("model") || !info["model"].is_string()) throw malformed("extras.optimark.model is not a string");
  out.model.model = info["model"].get<std::string>();
  if (info.contains("ridge") && info["ridge"].is_number()) out.model.ridge = info["ridge"].get<double>();
  if (info.contains("max_markers") && info["max_markers"].is_number_integer())
    out.model.max_markers = info["max_markers"].get<Index>();
  if (info.contains("weight_unit_mm")) {
    const auto& u = info["weight_unit_mm"];
    if (!u.is_number() || !(u.get<double>() > 0) || !std::isfinite(u.get<double>()))
      throw malformed("extras.optimark.weight_unit_mm is not a positive number of mm");
    out.model.weight_unit_mm = u.get<double>();
  }
  const Index k = out.model.marker_count();
  if (info.contains("marker_rest_mm") && info["marker_rest_mm"].is_array() && Index(info["marker_rest_mm"].size()) == k) {
    out.model.marker_rest.resize(k, 3);
    for (Index j = 0; j < k; ++j) {
      const auto& p = info["marker_rest_mm"][std::size_t(j)];
      if (!p.is_array() || p.size() != 3) throw malformed("a marker rest position is not [x, y, z]");
      for (Index a = 0; a < 3; ++a) {
        if (!p[std::size_t(a)].is_number()) throw malformed("a marker rest position is not [x, y, z]");
        out.model.marker_rest(j, a) = p[std::size_t(a)].get<double>();
      }
    }
  }
  const tinygltf::Primitive& prim = gm.primitives[0];
  const auto pos = prim.attributes.find("POSITION");
  if (pos == prim.attributes.end()) throw malformed("the mesh has no POSITION");
  const Eigen::MatrixXd base_m = gltf_floats(model, pos->second, 3, path);
  const Index v = base_m.rows();
  if (v == 0) throw malformed("the mesh has no vertex");
  out.mesh.vertices = base_m * gltf_mm_per_unit;
  if (prim.mode != TINYGLTF_MODE_POINTS && prim.indices >= 0) {
    const std::vector<Index> ix = gltf_indices(model, prim.indices, path);
    if (ix.size() % 3) throw parse_error("gltf.indices", path, "", "triangle indices not a multiple of 3");
    for (std::size_t i = 0; i < ix.size(); i += 3) {
      MeshFace f;
      for (std::size_t c = 0; c < 3; ++c) {
        if (ix[i + c] < 0 || ix[i + c] >= v)
          throw parse_error("gltf.indices", path, "", "index " + std::to_string(ix[i + c]) + " past the " +
                                                          std::to_string(v) + " vertices");
        f.vertex.push_back(ix[i + c]);
      }
      out.mesh.faces.push_back(std::move(f));
    }
  }
  if (Index(prim.targets.size()) != 3 * k)
    throw malformed(std::to_string(prim.targets.size()) + " morph targets for " + std::to_string(k) +
                    " markers (3 per marker expected)");
  static const char* axis[3] = {"x", "y", "z"};
  if (!gm.extras.Has("targetNames") || !gm.extras.Get("targetNames").IsArray() ||
      Index(gm.extras.Get("targetNames").ArrayLen()) != 3 * k)
    throw malformed("extras.targetNames does not name the " + std::to_string(3 * k) + " targets");
  std::vector<Eigen::Triplet<double>> t;
  for (Index r = 0; r < 3 * k; ++r) {
    const tinygltf::Value& nm = gm.extras.Get("targetNames").Get(int(r));
    const std::string expected = out.model.markers[std::size_t(r / 3)] + "." + axis[r % 3];
    if (!nm.IsString() || nm.Get<std::string>() != expected)
      throw malformed("target " + std::to_string(r) + " is not named '" + expected + "'");
    const auto tp = prim.targets[std::size_t(r)].find("POSITION");
    if (tp == prim.targets[std::size_t(r)].end()) throw malformed("target " + std::to_string(r) + " has no POSITION");
    const Eigen::MatrixXd d = rig_target(model, tp->second, v, path);
    for (Index i = 0; i < v; ++i)
      for (Index b = 0; b < 3; ++b)
        if (d(i, b) != 0) t.emplace_back(r, 3 * i + b, d(i, b) * gltf_mm_per_unit / out.model.weight_unit_mm);
  }
  out.model.rest = out.mesh.vertices;
  out.model.offset = Eigen::RowVectorXd::Zero(3 * v);
  out.model.weights.resize(3 * k, 3 * v);
  out.model.weights.setFromTriplets(t.begin(), t.end());
  if (!model.animations.empty() && !model.animations[0].samplers.empty()) {
    const int in = model.animations[0].samplers[0].input;
    if (in >= 0 && in < int(model.accessors.size())) out.animation_frames = Index(model.accessors[std::size_t(in)].count);
  }
  return out;
}
}  // namespace detail

/// Reads a rig (.glb or .gltf) written by format_rig_gltf (see the top). Throws io_error, parse_error.
inline RigFile read_rig_gltf(const std::string& path) {
  const std::string base = std::filesystem::path(path).parent_path().string();
  return detail::rig_from_bytes(read_file(path), path, &base);
}

/// As read_rig_gltf for bytes in memory; no external file is read. `name` names them in messages.
inline RigFile parse_rig_gltf(const std::string& bytes, const std::string& name) {
  return detail::rig_from_bytes(bytes, name, nullptr);
}

#else  // no tinygltf

inline std::string format_rig_gltf(const DrivingModel&, const std::vector<MeshFace>&, bool = true,
                                   const RigAnimation* = nullptr, const nlohmann::ordered_json* = nullptr) {
  throw invalid_input("gltf.unavailable", "cannot write a rig: optimark was built without tinygltf (libtinygltf-dev)");
}
inline RigFile read_rig_gltf(const std::string& path) {
  throw invalid_input("gltf.unavailable", "cannot read '" + path + "': optimark was built without tinygltf (libtinygltf-dev)");
}
inline RigFile parse_rig_gltf(const std::string&, const std::string& name) {
  throw invalid_input("gltf.unavailable", "cannot read '" + name + "': optimark was built without tinygltf (libtinygltf-dev)");
}

#endif

/// Writes `model` to `path`: binary for .glb (any case), JSON text otherwise (see format_rig_gltf).
inline void write_rig_gltf(const std::string& path, const DrivingModel& model, const std::vector<MeshFace>& faces,
                           const RigAnimation* animation = nullptr, const nlohmann::ordered_json* info = nullptr) {
  write_file(path, format_rig_gltf(model, faces, extension_of(path) == "glb", animation, info));
}

}  // namespace io
}  // namespace optimark
