// The product's path, measured: `optimark layout` end to end (read a CSV or C3D file,
// stabilise automatically, correlate, cluster, write the JSON report) beside its parts (read;
// kernel = sample every region and correlate it with the default kernel; stabilise), in one
// binary so that one run gives the ratio end to end / (read + kernel). Plus the automatic
// stabilisation on dense captures with rigid head motion, the nearest-neighbour rule beside
// the all-pairs rule it replaced.
//
//   ./bench_pipeline --benchmark_filter='builtin'
//   ./bench_pipeline --benchmark_filter='dense2048x6000'      # writes ~0.5 GB of inputs first
//   ./bench_pipeline --benchmark_filter=BM_StabilizeAuto
//
// Inputs (written once per run into a temporary folder, removed at exit; not timed):
//   builtin-{csv,c3d}:        the built-in capture (synthesize_face: 141 markers, ~19 000
//                             frames, six regions), the regions of the built-in path.
//   dense2048x6000-{csv,c3d}: synthesize_dense(2048, 6000, 7) + add_rigid_head_motion, one
//                             region (what `optimark layout --input FILE` uses).
// The layout: LayoutParameters defaults (stride 5, refinement 1), double, PearsonSum,
// SeedClustering, SimdCovariance with 1 thread; stabilisation: StabilizeOptions defaults.
// BM_StabilizeAuto/markers:M/frames:N: synthesize_dense(M, N, 7) + add_rigid_head_motion,
// stabilize() with the default (64 nearest neighbours); BM_StabilizeAutoAllPairs the same
// with neighbours = 0 (the all-pairs rule, O(M^2) memory: small sizes only).
#include <benchmark/benchmark.h>

#include <optimark/clean/stabilize.hpp>
#include <optimark/io/c3d.hpp>
#include <optimark/io/capture_file.hpp>
#include <optimark/io/csv.hpp>
#include <optimark/io/files.hpp>
#include <optimark/io/json.hpp>
#include <optimark/layout.hpp>
#include <optimark/synth/dense.hpp>
#include <optimark/synth/face.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;

struct Input {
  std::string path;
  optimark::RegionMap regions;
};

fs::path folder() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("optimark_bench_pipeline_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

/// The input named `name`, written on first use.
const Input& input(const std::string& name) {
  static std::map<std::string, Input> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  const bool csv = name.size() > 4 && name.compare(name.size() - 4, 4, "-csv") == 0;
  const std::string stem = name.substr(0, name.size() - 4);
  optimark::Capture capture;
  optimark::RegionMap regions;
  if (stem == "builtin") {
    optimark::SynthCapture s = optimark::synthesize_face();
    capture = std::move(s.capture);
    regions = std::move(s.regions);
  } else {
    capture = optimark::synthesize_dense(2048, 6000, 7);
    optimark::add_rigid_head_motion(capture);
    regions = optimark::RegionMap::single(capture);
  }
  Input in;
  in.path = (folder() / (stem + (csv ? ".csv" : ".c3d"))).string();
  if (csv) optimark::io::write_csv(in.path, capture);
  else optimark::io::write_c3d(in.path, capture);
  in.regions = std::move(regions);
  return cache.emplace(name, std::move(in)).first->second;
}

optimark::LayoutOptimizer<> optimizer() { return optimark::LayoutOptimizer<>({}, {}, {}, optimark::SimdCovariance(1)); }

void set_bytes(benchmark::State& state, const Input& in) {
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(fs::file_size(in.path)));
}

/// The whole `optimark layout --input FILE --stabilize auto --json OUT` path.
void BM_LayoutEndToEnd(benchmark::State& state, const std::string& name) {
  const Input& in = input(name);
  const std::string out = (folder() / (name + ".json")).string();
  std::size_t markers = 0;
  for (auto _ : state) {
    const optimark::io::CaptureReadResult read = optimark::io::read_capture(in.path);
    const optimark::StabilizeResult stable = optimark::stabilize(read.capture);
    const optimark::LayoutResult result = optimizer().run(stable.capture, in.regions);
    const std::string text = optimark::io::layout_to_json(result, stable.capture).dump(2) + "\n";
    optimark::io::write_file(out, text);
    markers = result.layout.size();
  }
  state.counters["layout_markers"] = double(markers);
  set_bytes(state, in);
}

/// Reading alone.
void BM_Read(benchmark::State& state, const std::string& name) {
  const Input& in = input(name);
  for (auto _ : state) {
    const optimark::io::CaptureReadResult read = optimark::io::read_capture(in.path);
    benchmark::DoNotOptimize(read.capture.positions.data());
  }
  set_bytes(state, in);
}

/// The kernel alone: every region sampled (stride 5) and correlated, on the capture as read.
void BM_Kernel(benchmark::State& state, const std::string& name) {
  const Input& in = input(name);
  const optimark::Capture capture = optimark::io::read_capture(in.path).capture;
  const optimark::ResolvedRegions regions = optimark::resolve_regions(capture, in.regions);
  optimark::SimdCovariance kernel(1);
  for (auto _ : state)
    for (const auto& region : regions.regions) {
      const auto sample = optimark::sample_region<double>(capture, region, 5);
      const optimark::Matrix<double> R = optimark::correlation(sample, optimark::PearsonSum{}, kernel);
      benchmark::DoNotOptimize(R.data());
    }
}

/// Automatic stabilisation alone, on the capture as read.
void BM_Stabilize(benchmark::State& state, const std::string& name) {
  const Input& in = input(name);
  const optimark::Capture capture = optimark::io::read_capture(in.path).capture;
  for (auto _ : state) {
    const optimark::StabilizeResult r = optimark::stabilize(capture);
    benchmark::DoNotOptimize(r.capture.positions.data());
  }
}

template <bool AllPairs>
void stabilize_dense(benchmark::State& state) {
  optimark::Capture c = optimark::synthesize_dense(state.range(0), state.range(1), 7);
  optimark::add_rigid_head_motion(c);
  optimark::StabilizeOptions o;
  if (AllPairs) o.neighbours = 0;
  double rms = 0;
  for (auto _ : state) {
    const optimark::StabilizeResult r = optimark::stabilize(c, o);
    rms = r.report.rms_residual_mm;
    benchmark::DoNotOptimize(r.capture.positions.data());
  }
  state.counters["rms_residual_mm"] = rms;
}
void BM_StabilizeAuto(benchmark::State& state) { stabilize_dense<false>(state); }
void BM_StabilizeAutoAllPairs(benchmark::State& state) { stabilize_dense<true>(state); }

}  // namespace

BENCHMARK(BM_StabilizeAuto)
    ->ArgNames({"markers", "frames"})
    ->Args({141, 67})
    ->Args({2000, 67})
    ->Args({35000, 67})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StabilizeAutoAllPairs)
    ->ArgNames({"markers", "frames"})
    ->Args({141, 67})
    ->Args({2000, 67})
    ->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  for (const std::string name : {"builtin-csv", "builtin-c3d", "dense2048x6000-csv", "dense2048x6000-c3d"}) {
    benchmark::RegisterBenchmark(("BM_LayoutEndToEnd/" + name).c_str(), BM_LayoutEndToEnd, name)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_Read/" + name).c_str(), BM_Read, name)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_Kernel/" + name).c_str(), BM_Kernel, name)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_Stabilize/" + name).c_str(), BM_Stabilize, name)->Unit(benchmark::kMillisecond);
  }
  benchmark::AddCustomContext("simd_isa", optimark::simd::isa_name(optimark::SimdCovariance().isa()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(folder(), ec);
  return 0;
}
