// libFuzzer target: the C3D reader (io/c3d.hpp), then validate_capture and two write + read
// round trips (the default float writer, and C3DWriteOptions::like(file): same storage,
// scale, units and first frame). See fuzz_support.hpp for the contract.
#include <optimark/io/c3d.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

namespace {

void round_trip(const Capture& c, const io::C3DWriteOptions& options, const char* what) {
  std::string bytes;
  try {
    bytes = io::format_c3d(c, options);
  } catch (const invalid_input& e) {
    // Documented writer limits: labels over 255 bytes, coordinates outside float / int16
    // storage, more frames than a C3D may declare, a first frame outside 0..65535 (the
    // reader accepts TRIAL start fields above 65535) or frame 0 with no frames.
    if (optimark_fuzz::id_in(e.id(), {"c3d.write.label", "c3d.write.range", "c3d.write.too_many",
                                      "c3d.write.first_frame"}))
      return;
    fuzz_fail(std::string(what) + ": format_c3d refused a capture the reader produced: " + e.what());
  }
  io::C3DFile back;
  try {
    back = io::parse_c3d_file(bytes, "round-trip.c3d", {io::C3DTruncatedData::refuse});
  } catch (const std::exception& e) {
    fuzz_fail(std::string(what) + ": the writer's output does not read back: " + e.what());
  }
  if (back.truncated || !back.warnings.empty())
    fuzz_fail(std::string(what) + ": the writer's output reads back with warnings");
  optimark_fuzz::expect_same_shape(c, back.to_capture(), what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = optimark_fuzz::as_string(data, size);
  io::C3DFile file;
  if (optimark_fuzz::refused([&] { file = io::parse_c3d_file(bytes, "fuzz.c3d"); })) return 0;
  // The file's own invariants.
  const Index T = file.frames(), M = file.point_count;
  if (file.positions.cols() != 3 * M || file.residuals.rows() != T || file.residuals.cols() != M ||
      file.camera_masks.rows() != T || file.camera_masks.cols() != M ||
      file.labels.size() != std::size_t(M))
    fuzz_fail("C3DFile matrices disagree with frames() and point_count");
  if (T > 0 && file.last_frame != file.first_frame + T - 1) fuzz_fail("last_frame != first_frame + T - 1");

  const Capture c = file.to_capture();
  optimark_fuzz::expect_valid(c, "parse_c3d");
  // parse_c3d is parse_c3d_file + to_capture.
  optimark_fuzz::expect_same_shape(c, io::parse_c3d(bytes, "fuzz.c3d").capture, "parse_c3d");

  round_trip(c, io::C3DWriteOptions{}, "C3D float round trip");
  round_trip(c, io::C3DWriteOptions::like(file), "C3D like(file) round trip");
  return 0;
}
