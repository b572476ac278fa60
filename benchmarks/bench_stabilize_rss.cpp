// Time and peak memory of the layout with and without automatic stabilisation on a dense
// synthetic capture with rigid head motion (synthesize_dense + add_rigid_head_motion),
// generated in memory: one region of all markers, LayoutParameters defaults (stride 5; the
// matrix-free path above 4096 markers), double.
//
//   /usr/bin/time -v ./bench_stabilize_rss 35000 67 none        # markers frames mode
//   /usr/bin/time -v ./bench_stabilize_rss 35000 67 auto        # + stabilize(), 64 neighbours
//   /usr/bin/time -v ./bench_stabilize_rss 2000 67 all-pairs    # + the all-pairs rule
//
// What --stabilize auto adds = the difference of two runs' "Maximum resident set size" and
// of the times printed here.
#include <optimark/clean/stabilize.hpp>
#include <optimark/layout.hpp>
#include <optimark/synth/dense.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  const optimark::Index markers = argc > 1 ? std::atol(argv[1]) : 35000;
  const optimark::Index frames = argc > 2 ? std::atol(argv[2]) : 67;
  const std::string mode = argc > 3 ? argv[3] : "auto";
  if (mode != "none" && mode != "auto" && mode != "all-pairs") {
    std::fprintf(stderr, "bench_stabilize_rss: mode must be none, auto or all-pairs, got '%s'\n", mode.c_str());
    return 2;
  }
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  optimark::Capture capture = optimark::synthesize_dense(markers, frames, 7);
  optimark::add_rigid_head_motion(capture);
  const auto t1 = clock::now();
  double rms = 0;
  if (mode != "none") {
    optimark::StabilizeOptions o;
    if (mode == "all-pairs") o.neighbours = 0;
    optimark::StabilizeResult r = optimark::stabilize(capture, o);
    rms = r.report.rms_residual_mm;
    capture = std::move(r.capture);
  }
  const auto t2 = clock::now();
  const optimark::LayoutResult result = optimark::compute_layout(capture, optimark::RegionMap::single(capture));
  const auto t3 = clock::now();
  const auto s = [](auto d) { return std::chrono::duration<double>(d).count(); };
  std::printf("markers %ld frames %ld mode %s: generate %.2f s, stabilise %.2f s (rigid-fit RMS %.4f mm), "
              "layout %.2f s, %zu layout markers\n",
              long(markers), long(frames), mode.c_str(), s(t1 - t0), s(t2 - t1), rms, s(t3 - t2), result.layout.size());
  return result.layout.empty() ? 1 : 0;
}
