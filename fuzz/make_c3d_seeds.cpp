// Writes small C3D seeds (fuzz/seeds/c3d/) with optimark's own writer: complete files under
// -max_len, in float and int16 storage, cm, with gaps and repeated labels. The real files
// in ../shared/data/c3d-samples are the other seeds (read in place). With a second folder,
// also the InputStatistics seeds (fuzz/seeds/input_statistics/: exact and low-rank forms).
//   c++ -std=c++17 -I include -I /usr/include/eigen3 fuzz/make_c3d_seeds.cpp -o /tmp/s \
//       && /tmp/s fuzz/seeds/c3d fuzz/seeds/input_statistics
#include <optimark/eval/by_input.hpp>
#include <optimark/io/c3d.hpp>

#include <cmath>
#include <fstream>
#include <limits>

using namespace optimark;

static Capture make(Index markers, Index frames, bool gaps) {
  Capture c;
  for (Index m = 0; m < markers; ++m) c.marker_names.push_back("M" + std::to_string(m));
  c.positions.resize(frames, 3 * markers);
  for (Index t = 0; t < frames; ++t)
    for (Index k = 0; k < 3 * markers; ++k) c.positions(t, k) = 10.0 * double(k) + std::sin(0.1 * double(t + k));
  if (gaps && frames > 2)
    c.positions.block(1, 0, 1, 3).setConstant(std::numeric_limits<double>::quiet_NaN());
  c.frame_rate = 120;
  c.source = "seed";
  return c;
}

static void put(const std::string& dir, const std::string& name, const std::string& bytes) {
  std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
}

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  put(dir, "float_3x10.c3d", io::format_c3d(make(3, 10, true)));
  io::C3DWriteOptions ints;
  ints.scale = 0.1;
  put(dir, "int16_2x8.c3d", io::format_c3d(make(2, 8, true), ints));
  io::C3DWriteOptions cm;
  cm.units = "cm";
  cm.first_frame = 100;
  put(dir, "float_cm_1x4.c3d", io::format_c3d(make(1, 4, false), cm));
  put(dir, "empty_0x0.c3d", io::format_c3d(make(0, 0, false)));
  if (argc > 2) {
    const std::string stats = argv[2];
    Capture c = make(3, 10, true);
    const InputStatistics s = input_statistics(c, RegionMap::single(c), 2, R"({"stabilization":{}})");
    put(stats, "exact_3x4.bin", s.serialize());
    put(stats, "rank2_3x4.bin", low_rank(s, 2).serialize());
  }
  return 0;
}
