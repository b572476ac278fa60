// libFuzzer target: the Maya ASCII reader (io/maya_ascii.hpp), then validate_capture and,
// as there is no Maya writer, the round trip the CLI's `convert` does: format_csv +
// parse_csv. See fuzz_support.hpp for the contract.
#include <optimark/io/csv.hpp>
#include <optimark/io/maya_ascii.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Capture c;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { c = io::parse_maya_ascii(input, "fuzz.ma").capture; })) return 0;
  optimark_fuzz::expect_valid(c, "parse_maya_ascii");
  io::CaptureReadResult back;
  try {
    back = io::parse_csv(io::format_csv(c), "round-trip.csv");
  } catch (const std::exception& e) {
    fuzz_fail(std::string("a Maya capture written as CSV does not read back: ") + e.what());
  }
  optimark_fuzz::expect_same_shape(c, back.capture, "Maya -> CSV round trip");
  return 0;
}
