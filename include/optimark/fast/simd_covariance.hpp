// SimdCovariance: the fast covariance / correlation kernel (method.md step 3), a drop-in
// `Kernel` for pearson(), pearson_per_axis(), correlation() and LayoutOptimizer.
//
//   optimark::SimdCovariance kernel;                      // 1 thread, native accumulation
//   auto r = optimark::pearson_per_axis(sample, kernel);  // fused three-axis path
//   optimark::LayoutOptimizer<double, optimark::PearsonSum, optimark::SeedClustering,
//                             optimark::SimdCovariance> optimizer(params);
//
// What it computes. For each axis matrix X (size = [N, m], mm, column j = marker j) the
// shifted co-moments S_ij = sum_t (X_ti - s_i)(X_tj - s_j) with s_j = X(0, j) and the shifted
// sums u_j, in one pass over the frames; then cov_ij = (S_ij - u_i u_j / N) / N (population),
// r_ij = cov_ij / (sigma_i sigma_j), clamped to [-1, 1]. Shifting by the first sample is
// exactly as good as centring when the first frame lies within a few standard deviations of
// the mean (the rest pose does): offsets of 1e6 mm cancel exactly, and a constant column
// shifts to exact zeros, so the zero-variance rule (r = 0 off the diagonal, 1 on it) is
// decided exactly, as in pearson(). Relative rounding of S grows like eps * (1 + d^2/sigma^2),
// d = X(0, j) - mean_j.
//
// How. Frames are processed in blocks of 256 (block_frames; 512 for float products from 1024
// markers, Engine::block_frames_for): each block of each axis is packed, shifted, into
// panels of W columns stored frame-major (a transpose, done in
// registers for double AVX-512); the upper triangle of S is covered by MR x NC register tiles
// (AVX-512: 8 x 16 doubles / 8 x 32 floats; AVX2: 4 x 12 / 4 x 24), each a rank-kc update of
// accumulators held in registers, added once per block to a double tile store; on AVX-512 a
// tile whose left half lies below the diagonal computes its right half only. Packed rows
// are processed in L2-sized chunks. The three axes of a sample are handled block by block in
// one sweep, so the data is read from memory once; normalisation to correlation is one
// O(m^2) pass at the end, fused with the centring correction. Up to 192 markers (AVX-512
// double, a column-major source) each block-axis is packed 8 frames at a time inside the
// previous one's micro-kernels, so that reading the input overlaps the multiply-adds
// (Engine::overlaps_packing; set_overlap_packing(false) packs between them, the same bits).
//
// Precision. Scalar = double: double throughout. Scalar = float: products and block sums
// (<= 256 terms, <= 512 from 1024 markers) in float, the running sums in double
// (Accumulation::native), or everything in double (Accumulation::double_precision: float
// input, double accumulate).
// Tolerances against NaiveCovariance (tests/fast/simd_covariance.cpp): correlation within
// 1e-10 (double), 2e-4 (float native), 1e-6 (float, double accumulation) on mm data.
//
// Why intrinsics and not Eigen's packet math. Eigen picks its packet type at compile time
// from -march; a header-only library cannot assume the user compiles with -mavx512f, and
// Eigen has no per-function dispatch. Intrinsics inside functions carrying
// __attribute__((target("avx512f,avx512dq,avx2,fma"))) (or "avx2,fma") compile in any
// translation unit and are selected at run time with __builtin_cpu_supports, so the same
// binary runs the AVX-512 kernel on a Xeon and the AVX2 or portable loop elsewhere. The
// micro-kernel needs exact control of register allocation (16 accumulators + 2 loads), which
// packet math does not promise. Compilers other than GCC/Clang on x86 get the portable loops.
//
// Threads. `threads` (default 1: off) splits the column tiles and the packing over a team of
// std::threads per call; every tile and every sum is owned by one thread and summed in frame
// order, so results are bitwise identical for any thread count. It pays from m of about 512.
// Different instruction sets sum in different orders (results differ in the last bits).
#pragma once

#include <Eigen/Core>
#include <array>
#include <type_traits>

#include "../correlation.hpp"
#include "../covariance.hpp"
#include "detail/simd_engine.hpp"
#include "../errors.hpp"
#include "../sample.hpp"

namespace optimark {

/// Which arithmetic float data is accumulated in (double data is always double).
enum class Accumulation {
  native,           ///< float products, float block sums, double running sums (fastest)
  double_precision  ///< float input converted to double when packed; double kernels
};

class SimdCovariance {
 public:
  static constexpr const char* name = "simd";

  /// threads: team size for one product (>= 1). default = 1.
  /// accumulation: for float data. default = Accumulation::native.
  /// isa: instruction set; automatic = the best this CPU runs. default = automatic.
  explicit SimdCovariance(int threads = 1, Accumulation accumulation = Accumulation::native,
                          simd::Isa isa = simd::Isa::automatic)
      : accumulation_(accumulation), isa_(simd::resolve_isa(isa)) {
    set_threads(threads);
  }

  int threads() const { return threads_; }
  void set_threads(int threads) {
    if (threads < 1)
      throw invalid_input("simd_covariance.threads",
                          "SimdCovariance: threads must be at least 1, got " + std::to_string(threads));
    threads_ = threads;
  }
  Accumulation accumulation() const { return accumulation_; }
  /// The instruction set in use (never automatic).
  simd::Isa isa() const { return isa_; }

  /// Kernel interface (covariance.hpp): X size = [N, m], one axis; C size = [m, m],
  /// population covariance, both triangles.
  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& X, Matrix<typename Derived::Scalar>& C) {
    using Scalar = typename Derived::Scalar;
    check_scalar<Scalar>();
    const Eigen::Ref<const Matrix<Scalar>> x(X.derived());
    const Scalar* data[1] = {x.data()};
    const Index ld[1] = {x.outerStride()};
    run(data, ld, 1, x.rows(), x.cols(), 1, [&](auto& engine) { engine.covariance(0, C); });
  }

  /// Fused fast path (detected by pearson_per_axis through has_fused_correlation): the three
  /// per-axis correlation matrices of a region sample in one sweep over its frames.
  template <typename Scalar>
  AxisCorrelations<Scalar> fused_correlation(const RegionSample<Scalar>& sample) {
    check_scalar<Scalar>();
    const Index n = sample.axis[0].rows(), m = sample.axis[0].cols();
    for (const auto& ax : sample.axis)
      if (ax.rows() != n || ax.cols() != m)
        throw invalid_input("simd_covariance.size",
                            "SimdCovariance::fused_correlation: axis matrices differ in size (" +
                                std::to_string(n) + "x" + std::to_string(m) + " vs " +
                                std::to_string(ax.rows()) + "x" + std::to_string(ax.cols()) + ")");
    const Scalar* data[3] = {sample.axis[0].data(), sample.axis[1].data(), sample.axis[2].data()};
    const Index ld[3] = {n, n, n};
    return fused_correlation(data, ld, n, m);
  }

  /// The same on three axis matrices read in place: frame t of marker j on axis a at
  /// data[a][j * ld[a] + t * frame_step]. frame_step 1: column-major [n, m] with leading
  /// dimension ld[a] >= n; a capture's positions ([T, 3M], types.hpp) are such matrices
  /// (data[a] = positions.data() + a * T, ld = 3 T). frame_step > 1 reads a frame-major layout
  /// in place, e.g. a C-order numpy (T, M, 3) array: data[a] = base + a, ld = 3,
  /// frame_step = 3 M (the same results, bit for bit, as from a column-major copy). No missing
  /// samples (a NaN gives NaN correlations; sample_region drops frames with gaps).
  template <typename Scalar>
  AxisCorrelations<Scalar> fused_correlation(const Scalar* const data[3], const Index ld[3], Index n, Index m,
                                             Index frame_step = 1) {
    check_scalar<Scalar>();
    if (frame_step < 1)
      throw invalid_input("simd_covariance.size", "SimdCovariance::fused_correlation: frame step " +
                                                      std::to_string(frame_step) + " below 1");
    for (int a = 0; a < 3; ++a)
      if (frame_step == 1 ? ld[a] < n : ld[a] < 1)
        throw invalid_input("simd_covariance.size", "SimdCovariance::fused_correlation: leading dimension " +
                                                        std::to_string(ld[a]) + " below the " +
                                                        std::to_string(frame_step == 1 ? n : 1) +
                                                        (frame_step == 1 ? " frames" : " needed"));
    AxisCorrelations<Scalar> r;
    run(data, ld, 3, n, m, frame_step, [&](auto& engine) {
      for (int a = 0; a < 3; ++a) engine.correlation(a, r[std::size_t(a)]);
    });
    return r;
  }

  /// Frames per cache block (tuning; results change in the last bits). default: 256, and 512
  /// for float products from 1024 markers.
  void set_block_frames(Index frames) {
    if (frames < 8)
      throw invalid_input("simd_covariance.block_frames",
                          "SimdCovariance: block_frames must be at least 8, got " + std::to_string(frames));
    f_.block_frames = d_.block_frames = frames;
  }

  /// Whether the next block's packing may run inside this block's micro-kernels (tuning, see
  /// Engine::overlaps_packing for where it applies; the results are the same, bit for bit).
  /// default: true.
  void set_overlap_packing(bool on) { f_.overlap_packing = d_.overlap_packing = on; }
  bool overlap_packing() const { return d_.overlap_packing; }

 private:
  template <typename Scalar>
  static void check_scalar() {
    static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                  "SimdCovariance supports float and double data");
  }

  template <typename Scalar, typename Finish>
  void run(const Scalar* const* data, const Index* ld, int axes, Index n, Index m, Index frame_step, Finish&& finish) {
    if constexpr (std::is_same<Scalar, double>::value) {
      d_.sweep(data, ld, axes, n, m, isa_, threads_, frame_step);
      finish(d_);
    } else if (accumulation_ == Accumulation::double_precision) {
      d_.sweep(data, ld, axes, n, m, isa_, threads_, frame_step);
      finish(d_);
    } else {
      f_.sweep(data, ld, axes, n, m, isa_, threads_, frame_step);
      finish(f_);
    }
  }

  int threads_ = 1;
  Accumulation accumulation_;
  simd::Isa isa_;
  detail::simd::Engine<float> f_;   // workspace for float arithmetic
  detail::simd::Engine<double> d_;  // workspace for double arithmetic
};

}  // namespace optimark
