// libFuzzer target: the glTF reader (io/gltf.hpp, parse_gltf_mesh: .gltf text and .glb, through
// tinygltf, then our accessor, node transform and unit handling), then validate_mesh, the shape
// of the morph targets, and a format_gltf_animation + parse_gltf_mesh round trip (text and
// binary) of the mesh driven by one frame. See fuzz_support.hpp for the contract.
#define OPTIMARK_TINYGLTF_IMPLEMENTATION
#include <optimark/io/gltf.hpp>
#include <optimark/rig/mesh.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  io::GltfMesh g;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { g = io::parse_gltf_mesh(input, "fuzz.gltf"); })) return 0;
  try {
    validate_mesh(g.mesh);
  } catch (const invalid_input& e) {
    fuzz_fail(std::string("parse_gltf_mesh returned a mesh that validate_mesh refuses: ") + e.what());
  }
  const Index V = g.mesh.vertex_count();
  for (const auto& t : g.morph_targets)
    if (t.rows() != V || t.cols() != 3 || !t.allFinite()) fuzz_fail("a morph target is not a finite [V, 3]");
  for (double t : g.key_times)
    if (!std::isfinite(t)) fuzz_fail("a key time is not finite");

  // The writer takes the mesh driven by one frame (its rest pose); a float-range refusal is
  // documented (a vertex placed beyond 3.4e38 m by the node transform).
  DrivenSequence seq;
  seq.frames = {0};
  seq.positions = {g.mesh.vertices};
  const Index triangles = triangulate(g.mesh).rows();
  for (bool binary : {false, true}) {
    std::string text;
    try {
      text = io::format_gltf_animation(g.mesh, seq, binary);
    } catch (const invalid_input& e) {
      if (optimark_fuzz::id_in(e.id(), {"gltf.range"})) return 0;
      fuzz_fail(std::string("format_gltf_animation refused a valid mesh: ") + e.what());
    }
    io::GltfMesh back;
    try {
      back = io::parse_gltf_mesh(text, binary ? "round-trip.glb" : "round-trip.gltf");
    } catch (const std::exception& e) {
      fuzz_fail(std::string("format_gltf_animation's output does not read back: ") + e.what());
    }
    if (back.mesh.vertex_count() != V) fuzz_fail("glTF round trip changed the vertex count");
    if (Index(back.mesh.faces.size()) != triangles) fuzz_fail("glTF round trip changed the triangle count");
    if (back.morph_targets.size() != 1 || back.key_times.size() != 1)
      fuzz_fail("glTF round trip did not give one morph target and one key time");
    if (!back.node_transform.isIdentity(0)) fuzz_fail("the written glTF places its mesh by a transform");
  }
  return 0;
}
