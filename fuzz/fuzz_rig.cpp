// libFuzzer target: the rig reader (io/rig_gltf.hpp, parse_rig_gltf: .glb and .gltf through
// tinygltf, then extras.optimark, the targets' dense and sparse accessors), then the model's
// sizes and values, and a format_rig_gltf + parse_rig_gltf round trip (binary and text) that
// must give the same markers, vertices and driven positions. See fuzz_support.hpp.
#define OPTIMARK_TINYGLTF_IMPLEMENTATION
#include <optimark/io/gltf.hpp>
#include <optimark/io/rig_gltf.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  io::RigFile rig;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { rig = io::parse_rig_gltf(input, "fuzz.glb"); })) return 0;
  const DrivingModel& m = rig.model;
  try {
    m.check();
    validate_mesh(rig.mesh);
  } catch (const invalid_input& e) {
    fuzz_fail(std::string("parse_rig_gltf returned a rig that does not check: ") + e.what());
  }
  if (m.markers.empty() || m.vertices() != rig.mesh.vertex_count()) fuzz_fail("a rig without markers, or two vertex counts");
  if (!m.rest.allFinite()) fuzz_fail("a rest position is not finite");
  for (Index c = 0; c < m.weights.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(m.weights, c); it; ++it)
      if (!std::isfinite(it.value())) fuzz_fail("a weight is not finite");
  // Driven at one row of unit displacements, before and after the round trip.
  const Eigen::RowVectorXd d = Eigen::RowVectorXd::Ones(3 * m.marker_count());
  const Eigen::MatrixXd before = m.positions(d);
  for (bool binary : {true, false}) {
    std::string bytes;
    try {
      bytes = io::format_rig_gltf(m, rig.mesh.faces, binary, nullptr, &rig.info);
    } catch (const invalid_input& e) {
      // Documented writer limits: a value beyond a float once in metres or summed.
      if (optimark_fuzz::id_in(e.id(), {"gltf.range", "gltf.not_finite"})) return 0;
      fuzz_fail(std::string("format_rig_gltf refused a rig it read: ") + e.what());
    }
    io::RigFile back;
    try {
      back = io::parse_rig_gltf(bytes, binary ? "round-trip.glb" : "round-trip.gltf");
    } catch (const std::exception& e) {
      fuzz_fail(std::string("format_rig_gltf's output does not read back: ") + e.what());
    }
    if (back.model.markers != m.markers || back.model.vertices() != m.vertices())
      fuzz_fail("rig round trip changed the markers or the vertex count");
    const Eigen::MatrixXd after = back.model.positions(d);
    for (Index i = 0; i < before.rows(); ++i)
      for (Index a = 0; a < 3; ++a) {
        const double x = before(i, a), y = after(i, a);
        if (std::isfinite(x) && std::abs(x - y) > 1e-5 * (1 + std::abs(x)) * double(3 * m.marker_count() + 1))
          fuzz_fail("rig round trip changed a driven position beyond float rounding");
      }
  }
  return 0;
}
