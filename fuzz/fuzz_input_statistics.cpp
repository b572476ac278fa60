// libFuzzer target: InputStatistics::deserialize (eval/by_input.hpp), the bytes a worker of the
// archive sends; then the form's invariants, an exact serialize round trip (the format is
// canonical: the same values give the same bytes) and pooling three copies. See
// fuzz_support.hpp for the contract.
#include <optimark/eval/by_input.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  InputStatistics s;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { s = InputStatistics::deserialize(input); })) return 0;
  if (s.region.size() != s.markers.size()) fuzz_fail("a marker without its region");
  if (s.rest.rows() != s.marker_count() || s.displacement.rows() != s.frame_count())
    fuzz_fail("sizes that disagree with the markers or frames");
  const Index cols = s.basis.size() ? s.basis.cols() : s.displacement.cols();
  if (cols != 3 * s.marker_count() && !(s.marker_count() == 0 && s.basis.rows() > 0))
    fuzz_fail("displacement columns that are not 3 per marker");
  if (s.serialize() != input) fuzz_fail("deserialize then serialize changed the bytes");
  // Pooling is the next thing the archive does with it: a refusal, never a crash.
  optimark_fuzz::refused([&] { (void)pool_inputs({s, s, s}); });
  return 0;
}
