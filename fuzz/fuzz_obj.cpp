// libFuzzer target: the OBJ reader (io/obj.hpp), then validate_mesh, triangulate and an
// format_obj + parse_obj round trip. See fuzz_support.hpp for the contract.
#include <optimark/io/obj.hpp>
#include <optimark/rig/mesh.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Mesh mesh;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { mesh = io::parse_obj(input, "fuzz.obj"); })) return 0;
  try {
    validate_mesh(mesh);
  } catch (const invalid_input& e) {
    fuzz_fail(std::string("parse_obj returned a mesh that validate_mesh refuses: ") + e.what());
  }
  const auto tri = triangulate(mesh);
  for (Index r = 0; r < tri.rows(); ++r)
    for (Index k = 0; k < 3; ++k)
      if (tri(r, k) < 0 || tri(r, k) >= mesh.vertex_count()) fuzz_fail("triangulate produced a bad index");
  Mesh back;
  try {
    back = io::parse_obj(io::format_obj(mesh), "round-trip.obj");
  } catch (const std::exception& e) {
    fuzz_fail(std::string("format_obj's output does not read back: ") + e.what());
  }
  if (back.vertices.rows() != mesh.vertices.rows() || back.texcoords.rows() != mesh.texcoords.rows() ||
      back.normals.rows() != mesh.normals.rows() || back.faces.size() != mesh.faces.size())
    fuzz_fail("OBJ round trip changed the element counts");
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    if (back.faces[f].vertex != mesh.faces[f].vertex || back.faces[f].texcoord != mesh.faces[f].texcoord ||
        back.faces[f].normal != mesh.faces[f].normal)
      fuzz_fail("OBJ round trip changed face " + std::to_string(f));
  return 0;
}
