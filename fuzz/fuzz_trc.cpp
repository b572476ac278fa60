// libFuzzer target: the TRC reader (io/trc.hpp), then validate_capture and a format_trc
// + parse_trc round trip. See fuzz_support.hpp for the contract.
#include <optimark/io/trc.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Capture c;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { c = io::parse_trc(input, "fuzz.trc").capture; })) return 0;
  optimark_fuzz::expect_valid(c, "parse_trc");
  std::string text;
  try {
    text = io::format_trc(c, "round-trip.trc");
  } catch (const invalid_input& e) {
    // A name with a tab, a line break or surrounding blanks cannot be written.
    if (e.id() == "trc.write.name") return 0;
    fuzz_fail(std::string("format_trc refused a capture the reader produced: ") + e.what());
  }
  Capture back;
  try {
    back = io::parse_trc(text, "round-trip.trc").capture;
  } catch (const std::exception& e) {
    fuzz_fail(std::string("the TRC writer's output does not read back: ") + e.what());
  }
  optimark_fuzz::expect_same_shape(c, back, "TRC round trip");
  // mm text in the shortest exact form: the values come back bit for bit.
  for (Index t = 0; t < c.frames(); ++t)
    for (Index k = 0; k < c.positions.cols(); ++k)
      if (c.present(t, k / 3) && c.positions(t, k) != back.positions(t, k))
        fuzz_fail("TRC round trip changed a coordinate");
  return 0;
}
