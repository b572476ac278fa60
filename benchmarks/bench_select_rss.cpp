// Time and peak memory of one layout method at dense-mesh scale, on a synthetic capture made in
// memory (no CSV): one region of all markers, stride 1, the evaluation protocol's data in its
// automatic form (frame space above 2048 markers with fewer frames than coordinates).
//
//   /usr/bin/time -v ./bench_select_rss 35709 67 40 optimized    # markers frames K method [seed [passes [threads [generator]]]]
//
// `generator`: dense (synthesize_dense, default) or face4d (synthesize_4d_face, a real 4D face's
// statistics: few broad modes, strongly correlated markers).
// `passes`: the conditional-variance optimiser's exchange passes (variance, optimized; default
// 20): 0 times its greedy alone, so the difference is the exchange's (-1: the default).
// `threads`: MethodSettings::threads (optimized's inner blocks; default 1, as the library's).
// The allocator is tuned as the CLI tunes it (optimark/support/allocator.hpp); as there, any MALLOC_*_
// variable keeps glibc's defaults (MALLOC_TOP_PAD_=131072 is its default), to measure what the
// tuning saves.
//
// Prints the input size, the form, the preparation and selection times; compare "Maximum
// resident set size" from time -v with the input bytes printed here (the dense form's [3M, 3M]
// covariance alone would be 9 (3M)^2 bytes: 91.8 GB at 35,709 markers).
#include <optimark/support/svd_instance.hpp>  // first: the SVD is compiled in instances/
#include <optimark/support/allocator.hpp>
#include <optimark/eval/protocol.hpp>
#include <optimark/select/registry.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face_4d.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  optimark::tune_allocator();
  const optimark::Index markers = argc > 1 ? std::atol(argv[1]) : 35709;
  const optimark::Index frames = argc > 2 ? std::atol(argv[2]) : 67;
  const optimark::Index k = argc > 3 ? std::atol(argv[3]) : 40;
  const std::string method = argc > 4 ? argv[4] : "optimized";
  const std::uint64_t seed = argc > 5 ? std::strtoull(argv[5], nullptr, 10) : 3;
  const long passes = argc > 6 ? std::atol(argv[6]) : -1;
  const int threads = argc > 7 ? std::atoi(argv[7]) : 1;
  const std::string generator = argc > 8 ? argv[8] : "dense";
  if (generator != "dense" && generator != "face4d") {
    std::fprintf(stderr, "bench_select_rss: generator must be dense or face4d, got %s\n", generator.c_str());
    return 2;
  }
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const optimark::Capture capture = generator == "dense" ? optimark::synthesize_dense(markers, frames, seed)
                                                         : optimark::synthesize_4d_face(markers, frames, seed);
  const optimark::RegionMap regions = optimark::RegionMap::single(capture);
  optimark::EvaluationProtocol protocol;
  protocol.stride = 1;
  const optimark::EvaluationData d = optimark::prepare_evaluation(capture, regions, protocol);
  const auto t1 = clock::now();
  optimark::MethodSettings settings;
  settings.capture = &capture;
  settings.regions = regions;
  if (passes >= 0) settings.variance.max_exchange_passes = passes;
  settings.threads = threads;
  const optimark::ClusteredLayout l = optimark::make_method(method, settings)->choose(d, k, {});
  const auto t2 = clock::now();
  std::printf("%s markers %ld frames %ld: input %.3f GB, %s form, prepare %.2f s, %s K = %ld (%d thread%s): %.2f s, %zu markers\n",
              generator.c_str(), long(markers), long(frames), double(capture.positions.size()) * sizeof(double) / 1e9,
              d.frame_space ? "frame-space" : "dense", std::chrono::duration<double>(t1 - t0).count(), method.c_str(),
              long(k), threads, threads == 1 ? "" : "s", std::chrono::duration<double>(t2 - t1).count(), l.selected.size());
  return l.selected.size() == std::size_t(k) ? 0 : 1;
}
