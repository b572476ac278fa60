// Measures how large a capture compute_layout handles: builds an in-memory capture of M markers
// x T frames (smooth motions in G groups plus noise, mm), runs one layout at stride 1 and
// prints the sizes, the path taken and the wall time. Run it under /usr/bin/time -v for the
// peak RSS (docs/limits.md has the commands and the numbers).
//   usage: measure_limits <markers> <frames> <matrix|matrix-free> [float]
#include <optimark/optimark.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace optimark;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s <markers> <frames> <matrix|matrix-free> [float]\n", argv[0]);
    return 2;
  }
  const Index M = std::atoll(argv[1]), T = std::atoll(argv[2]);
  const bool matrix_free = std::string(argv[3]) == "matrix-free";
  const bool use_float = argc > 4 && std::string(argv[4]) == "float";
  Capture c;
  c.source = "limits";
  for (Index m = 0; m < M; ++m) c.marker_names.push_back("m" + std::to_string(m));
  c.positions.resize(T, 3 * M);
  std::srand(1);
  for (Index m = 0; m < M; ++m)
    for (int a = 0; a < 3; ++a) {
      const double f = 0.01 * double(1 + m % 17), ph = double(a) + 0.1 * double(m % 5);
      for (Index t = 0; t < T; ++t)
        c.positions(t, 3 * m + a) = 10.0 * double(m % 101) + 3.0 * std::sin(f * double(t) + ph) +
                                    0.1 * (double(std::rand()) / RAND_MAX - 0.5);
    }
  LayoutParameters p;
  p.stride = 1;
  p.refinement = 1.0;
  p.matrix_free_threshold = matrix_free ? 1 : 0;  // 1: every region of > 1 marker; 0: never
  const auto start = std::chrono::steady_clock::now();
  const LayoutResult r = use_float ? LayoutOptimizer<float>(p).run(c, RegionMap::single(c))
                                   : LayoutOptimizer<double>(p).run(c, RegionMap::single(c));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("markers %lld frames %lld path %s scalar %s: %zu layout markers, mu %.4f, %.2f s\n",
              static_cast<long long>(M), static_cast<long long>(T), matrix_free ? "matrix-free" : "matrix",
              use_float ? "float" : "double", r.layout.size(), r.regions[0].mean_correlation, s);
  return 0;
}
