// libFuzzer target: the wide-CSV reader (io/csv.hpp), then validate_capture and a
// format_csv + parse_csv round trip. See fuzz_support.hpp for the contract.
#include <optimark/io/csv.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  io::CaptureReadResult r;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { r = io::parse_csv(input, "fuzz.csv"); })) return 0;
  const Capture& c = r.capture;
  optimark_fuzz::expect_valid(c, "parse_csv");
  io::CaptureReadResult back;
  try {
    back = io::parse_csv(io::format_csv(c), "round-trip.csv");
  } catch (const std::exception& e) {
    fuzz_fail(std::string("format_csv's output does not read back: ") + e.what());
  }
  if (!back.warnings.empty()) fuzz_fail("format_csv's output reads back with warnings: " + back.warnings[0]);
  optimark_fuzz::expect_same_shape(c, back.capture, "CSV round trip");
  for (Index t = 0; t < c.frames(); ++t)
    for (Index k = 0; k < c.positions.cols(); ++k) {
      const double a = c.positions(t, k), b = back.capture.positions(t, k);
      if (!(a == b || (std::isnan(a) && std::isnan(b)))) fuzz_fail("CSV round trip changed a coordinate");
    }
  return 0;
}
