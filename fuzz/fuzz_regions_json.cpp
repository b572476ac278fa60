// libFuzzer target: the regions JSON reader (io/json.hpp), then resolve_regions against a
// small fixed capture and a regions_to_json + parse_regions_json round trip. See
// fuzz_support.hpp for the contract.
#include <nlohmann/json.hpp>

#include <optimark/io/json.hpp>
#include <optimark/regions.hpp>

#include "fuzz_support.hpp"

using namespace optimark;
using optimark_fuzz::fuzz_fail;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RegionMap map;
  const std::string input = optimark_fuzz::as_string(data, size);
  if (optimark_fuzz::refused([&] { map = io::parse_regions_json(input, "fuzz.json"); })) return 0;
  // Regions against a capture whose marker names the seeds use.
  static const Capture capture = [] {
    Capture c;
    c.marker_names = {"a", "b", "c", "d", "nose", "jaw_L", "jaw_R", "brow"};
    c.positions = Eigen::MatrixXd::Random(4, 3 * Index(c.marker_names.size()));
    c.source = "fuzz capture";
    return c;
  }();
  try {
    const ResolvedRegions resolved = resolve_regions(capture, map);
    (void)resolved;
  } catch (const invalid_input&) {
    // unknown markers, duplicates, empty regions: documented refusals
  }
  RegionMap back;
  try {
    back = io::parse_regions_json(io::regions_to_json(map).dump(), "round-trip.json");
  } catch (const std::exception& e) {
    fuzz_fail(std::string("regions_to_json's output does not read back: ") + e.what());
  }
  if (back.regions.size() != map.regions.size()) fuzz_fail("regions round trip changed the region count");
  for (std::size_t r = 0; r < map.regions.size(); ++r)
    if (back.regions[r].name != map.regions[r].name || back.regions[r].markers != map.regions[r].markers)
      fuzz_fail("regions round trip changed region '" + map.regions[r].name + "'");
  return 0;
}
