// Time and peak memory of the matrix-free layout on a dense synthetic capture, generated in
// memory (no CSV): one region of all markers, stride 1, double, refinement 1.0.
//
//   /usr/bin/time -v ./bench_matrix_free_rss 100000 1000    # markers frames [seed]
//
// Prints the input size, the generation and layout times and the layout size; compare
// "Maximum resident set size" from time -v with the input bytes printed here.
#include <optimark/layout.hpp>
#include <optimark/synth/dense.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  const optimark::Index markers = argc > 1 ? std::atol(argv[1]) : 100000;
  const optimark::Index frames = argc > 2 ? std::atol(argv[2]) : 1000;
  const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 7;
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const optimark::Capture capture = optimark::synthesize_dense(markers, frames, seed);
  const auto t1 = clock::now();
  optimark::LayoutParameters params;
  params.stride = 1;
  params.matrix_free_threshold = 1000;
  const optimark::LayoutResult result =
      optimark::compute_layout(capture, optimark::RegionMap::single(capture), params);
  const auto t2 = clock::now();
  const double input_gb = double(capture.positions.size()) * sizeof(double) / 1e9;
  std::printf("markers %ld frames %ld: input %.3f GB, generate %.2f s, layout %.2f s, %zu layout "
              "markers, mean correlation %.6f\n",
              long(markers), long(frames), input_gb, std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count(), result.layout.size(),
              result.regions.front().mean_correlation);
  return result.layout.empty() ? 1 : 0;
}
