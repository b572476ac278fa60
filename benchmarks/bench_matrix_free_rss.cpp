// Time and peak memory of the matrix-free layout on a dense synthetic capture, generated in
// memory (no CSV): one region of all markers, stride 1, double, refinement 1.0, or the seed
// method's target-count search (its bisection, layout.hpp).
//
//   /usr/bin/time -v ./bench_matrix_free_rss 100000 1000                 # markers frames [seed [generator [K [MiB]]]]
//   /usr/bin/time -v ./bench_matrix_free_rss 35709 67 3 face4d 40        # the seed method's --target-count 40
//
// generator: dense (synthesize_dense, default) or face4d (synthesize_4d_face: a real 4D face's
// statistics, where the target-count search used to keep thousands of rows); K: the target
// count (default 0: refinement 1.0); MiB: LayoutParameters::row_cache_bytes in MiB (default 256).
// Prints the input size, the generation and layout times, the layout size, and for a target
// count the factors tried, the correlation rows computed and the most bytes of rows kept;
// compare "Maximum resident set size" from time -v with the input bytes printed here.
#include <optimark/layout.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face_4d.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  const optimark::Index markers = argc > 1 ? std::atol(argv[1]) : 100000;
  const optimark::Index frames = argc > 2 ? std::atol(argv[2]) : 1000;
  const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 7;
  const std::string generator = argc > 4 ? argv[4] : "dense";
  const optimark::Index k = argc > 5 ? std::atol(argv[5]) : 0;
  const double mib = argc > 6 ? std::atof(argv[6]) : 256;
  if (generator != "dense" && generator != "face4d") {
    std::fprintf(stderr, "bench_matrix_free_rss: generator must be dense or face4d, got %s\n", generator.c_str());
    return 2;
  }
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const optimark::Capture capture = generator == "dense" ? optimark::synthesize_dense(markers, frames, seed)
                                                         : optimark::synthesize_4d_face(markers, frames, seed);
  const auto t1 = clock::now();
  optimark::LayoutParameters params;
  params.stride = 1;
  params.matrix_free_threshold = 1000;
  params.target_count = k;
  params.row_cache_bytes = std::size_t(mib * 1048576.0);
  const optimark::LayoutResult result =
      optimark::compute_layout(capture, optimark::RegionMap::single(capture), params);
  const auto t2 = clock::now();
  const double input_gb = double(capture.positions.size()) * sizeof(double) / 1e9;
  std::printf("%s markers %ld frames %ld: input %.3f GB, generate %.2f s, layout %.2f s, %zu layout "
              "markers, mean correlation %.6f\n",
              generator.c_str(), long(markers), long(frames), input_gb, std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count(), result.layout.size(),
              result.regions.front().mean_correlation);
  if (k > 0)
    std::printf("target count %ld: %ld factors tried, %ld correlation rows computed (%.1f MiB each), rows kept "
                "between clusterings <= %.1f MiB, peak %.1f MiB\n",
                long(k), long(result.target.candidates), long(result.target.rows_computed),
                double(markers) * sizeof(double) / 1048576.0, double(result.target.row_cache_limit_bytes) / 1048576.0,
                double(result.target.row_cache_peak_bytes) / 1048576.0);
  return result.layout.empty() ? 1 : 0;
}
