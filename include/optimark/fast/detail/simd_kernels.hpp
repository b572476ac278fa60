// Internals of fast/simd_covariance.hpp: instruction-set detection, the packing routines and the
// register-blocked micro-kernels, one set per instruction set (AVX-512, AVX2+FMA, portable).
// Users include <optimark/simd_covariance.hpp>, never this file.
//
// Data layout of one frame block (kc <= KC frames) of one axis, the "packed" buffer:
//   panel p = columns [p*W, p*W + W), stored frame-major: packed[p*KC*W + t*W + c]
//             = X(t0 + t, p*W + c) - shift(p*W + c)     (zero for padding columns)
// A micro-kernel computes one tile of the upper triangle of S = Xs^T Xs (Xs the shifted block)
// with MR rows (broadcast scalars) and NC = NV*W columns (NV vectors):
//   tile[r*NC + q] += sum_t packed(t, i0 + r) * packed(t, j0 + q)
// accumulated in registers over the block and added once to the double tile store.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
#define OPTIMARK_SIMD_X86 1
#include <immintrin.h>
/// Per-function instruction sets: the library needs no -march flag, callers are dispatched at
/// run time (simd::detect_isa).
#define OPTIMARK_TARGET_AVX512 __attribute__((target("avx512f,avx512dq,avx2,fma")))
/// The same for a lambda inside such a function (a lambda does not inherit its target).
#define OPTIMARK_TARGET_AVX512_INLINE __attribute__((target("avx512f,avx512dq,avx2,fma"), always_inline))
#define OPTIMARK_TARGET_AVX2 __attribute__((target("avx2,fma")))
#else
#define OPTIMARK_SIMD_X86 0
#endif

namespace optimark {
namespace simd {

/// Instruction sets the SIMD kernels are written for. `automatic` = the best the CPU runs.
enum class Isa { automatic, portable, avx2, avx512 };

inline const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::automatic: return "automatic";
    case Isa::portable: return "portable";
    case Isa::avx2: return "avx2";
    case Isa::avx512: return "avx512";
  }
  return "?";
}

/// The best instruction set this CPU runs (cpuid through __builtin_cpu_supports).
inline Isa detect_isa() {
#if OPTIMARK_SIMD_X86
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("fma"))
    return Isa::avx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Isa::avx2;
#endif
  return Isa::portable;
}

/// `requested`, or the detected one for Isa::automatic; an instruction set the CPU lacks is
/// lowered to the best it has (never executed where it would fault).
inline Isa resolve_isa(Isa requested) {
  const Isa best = detect_isa();
  if (requested == Isa::automatic) return best;
  const auto rank = [](Isa i) { return i == Isa::avx512 ? 2 : i == Isa::avx2 ? 1 : 0; };
  return rank(requested) <= rank(best) ? requested : best;
}

}  // namespace simd

namespace detail {
namespace simd {

using optimark::simd::Isa;
using Index = Eigen::Index;

/// Packs one panel of W columns for kc frames: dst[t*W + c] = T(col[c][t]) - T(shift[c])
/// (shift already in T), zero where col[c] is null (padding). Adds each shifted value to
/// sums[c] (double) and ORs "some shifted value is non-zero" into nonzero[c]. Portable.
template <int W, typename Src, typename T>
inline void pack_panel_generic(const Src* const* col, const T* shift, Index kc, T* dst,
                               double* sums, unsigned char* nonzero) {
  for (int c = 0; c < W; ++c) {
    if (col[c] == nullptr) {
      for (Index t = 0; t < kc; ++t) dst[t * W + c] = T(0);
      continue;
    }
    const Src* src = col[c];
    const T s = shift[c];
    double sum = 0;
    bool nz = false;
    for (Index t = 0; t < kc; ++t) {
      const T d = T(src[t]) - s;
      dst[t * W + c] = d;
      sum += double(d);
      nz = nz || d != T(0);
    }
    sums[c] += sum;
    nonzero[c] = static_cast<unsigned char>(nonzero[c] | (nz ? 1 : 0));
  }
}

/// Portable micro-kernel (plain loops; the compiler vectorises what its flags allow).
template <typename T, int MR, int NC, int W>
inline void micro_kernel_generic(const T* rp, const T* cp, std::size_t ps, Index kc, double* tile) {
  T acc[MR][NC] = {};
  for (Index t = 0; t < kc; ++t) {
    T b[NC];
    for (int v = 0; v < NC / W; ++v)
      for (int l = 0; l < W; ++l) b[v * W + l] = cp[std::size_t(v) * ps + std::size_t(t) * W + l];
    for (int r = 0; r < MR; ++r) {
      const T a = rp[t * W + r];
      for (int q = 0; q < NC; ++q) acc[r][q] += a * b[q];
    }
  }
  for (int r = 0; r < MR; ++r)
    for (int q = 0; q < NC; ++q) tile[r * NC + q] += double(acc[r][q]);
}

/// Prefetches frame t of each of N columns (one cache line each) for a packer: the packers
/// read 8 or 16 columns kc frames long, streams too short and too many for the hardware
/// prefetcher to ramp up on, and waited on the loads (perf annotate at 141 x 6000: most of
/// the packing's samples sat on its loads; the packing was 21 % of the call). Prefetching the
/// next panel's columns while packing this one hides that latency behind this panel's work;
/// prefetching the next phase's columns during the micro-kernels instead was slower (5.9 against
/// 5.4 ms: the lines landed in L1, beside the kernels' operands). Packing them there, up to 192
/// markers, is faster (PanelPackJob).
template <int N, typename T>
inline void prefetch_ahead(const T* const* ahead, Index t) {
#if defined(__GNUC__)
  for (int c = 0; c < N; ++c) __builtin_prefetch(ahead[c] + t, 0, 3);
#else
  (void)ahead;
  (void)t;
#endif
}

#if OPTIMARK_SIMD_X86
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
// GCC 12 flags its own AVX-512 headers (_mm512_undefined_* self-initialisation) when inlined.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// ---- AVX-512 ---------------------------------------------------------------------------

/// The register of `bits` bits holding elements of type T (a typedef, not a template
/// argument: the intrinsic vector types carry attributes a template argument would drop).
template <typename T, int bits>
struct VectorOf;
template <> struct VectorOf<double, 512> { using type = __m512d; };
template <> struct VectorOf<float, 512> { using type = __m512; };
template <> struct VectorOf<double, 256> { using type = __m256d; };
template <> struct VectorOf<float, 256> { using type = __m256; };

/// What a lane-trait struct below declares: the element type, its register and the lanes.
template <typename Element, int bits>
struct LaneTypes {
  using T = Element;
  using V = typename VectorOf<Element, bits>::type;
  static constexpr int lanes = bits / (8 * int(sizeof(Element)));
};

/// The lane arithmetic of the AVX-512 micro-kernels: double (8 lanes a zmm) and float (16
/// lanes; the block sum, <= KC products, in float, the running sum across blocks in double).
/// One kernel template serves both; each call inlines to the intrinsics it names.
struct Avx512Double : LaneTypes<double, 512> {
  OPTIMARK_TARGET_AVX512 static V zero() { return _mm512_setzero_pd(); }
  OPTIMARK_TARGET_AVX512 static V load(const double* p) { return _mm512_load_pd(p); }
  OPTIMARK_TARGET_AVX512 static V set1(double x) { return _mm512_set1_pd(x); }
  OPTIMARK_TARGET_AVX512 static V fmadd(V a, V b, V c) { return _mm512_fmadd_pd(a, b, c); }
  /// o[0..8) += v.
  OPTIMARK_TARGET_AVX512 static void add_to(double* o, V v) { _mm512_storeu_pd(o, _mm512_add_pd(_mm512_loadu_pd(o), v)); }
};
struct Avx512Float : LaneTypes<float, 512> {
  OPTIMARK_TARGET_AVX512 static V zero() { return _mm512_setzero_ps(); }
  OPTIMARK_TARGET_AVX512 static V load(const float* p) { return _mm512_load_ps(p); }
  OPTIMARK_TARGET_AVX512 static V set1(float x) { return _mm512_set1_ps(x); }
  OPTIMARK_TARGET_AVX512 static V fmadd(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
  /// o[0..16) += v, converted to double half by half.
  OPTIMARK_TARGET_AVX512 static void add_to(double* o, V v) {
    const __m512d lo = _mm512_cvtps_pd(_mm512_castps512_ps256(v));
    const __m512d hi = _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
    _mm512_storeu_pd(o, _mm512_add_pd(_mm512_loadu_pd(o), lo));
    _mm512_storeu_pd(o + 8, _mm512_add_pd(_mm512_loadu_pd(o + 8), hi));
  }
};

/// Nothing to do between a micro-kernel's frames (the plain kernels).
struct NoInterleave {
  static constexpr bool active = false;
  void tick(int) {}
};

/// 8 rows x 2 vectors of columns (double: 16 columns, float: 32, panels of W = lanes): 16
/// accumulators, per frame 2 loads + 8 broadcasts for 16 FMAs. With an active `Between` (a
/// PanelPackJob), between.tick(2) after every 8 frames: other work interleaved with the FMAs.
template <typename L, typename Between>
OPTIMARK_TARGET_AVX512 inline void micro_kernel_avx512_with(const typename L::T* rp, const typename L::T* cp,
                                                            std::size_t ps, Index kc, double* tile, Between& between) {
  using V = typename L::V;
  constexpr int w = L::lanes;
  V a0 = L::zero(), a1 = a0, a2 = a0, a3 = a0, a4 = a0, a5 = a0, a6 = a0, a7 = a0;
  V b0 = a0, b1 = a0, b2 = a0, b3 = a0, b4 = a0, b5 = a0, b6 = a0, b7 = a0;
  const typename L::T* c1 = cp + ps;
  const auto frame = [&](Index t) OPTIMARK_TARGET_AVX512_INLINE {
    const V x0 = L::load(cp + t * w), x1 = L::load(c1 + t * w);
    const typename L::T* r = rp + t * w;
    V s;
    s = L::set1(r[0]); a0 = L::fmadd(s, x0, a0); b0 = L::fmadd(s, x1, b0);
    s = L::set1(r[1]); a1 = L::fmadd(s, x0, a1); b1 = L::fmadd(s, x1, b1);
    s = L::set1(r[2]); a2 = L::fmadd(s, x0, a2); b2 = L::fmadd(s, x1, b2);
    s = L::set1(r[3]); a3 = L::fmadd(s, x0, a3); b3 = L::fmadd(s, x1, b3);
    s = L::set1(r[4]); a4 = L::fmadd(s, x0, a4); b4 = L::fmadd(s, x1, b4);
    s = L::set1(r[5]); a5 = L::fmadd(s, x0, a5); b5 = L::fmadd(s, x1, b5);
    s = L::set1(r[6]); a6 = L::fmadd(s, x0, a6); b6 = L::fmadd(s, x1, b6);
    s = L::set1(r[7]); a7 = L::fmadd(s, x0, a7); b7 = L::fmadd(s, x1, b7);
  };
  Index t = 0;
  if constexpr (Between::active)
    for (; t + 8 <= kc; t += 8) {
#pragma GCC unroll 4  // not 8: fully unrolled, clang hoisted the 64 broadcasts and spilled
      for (Index f = t; f < t + 8; ++f) frame(f);
      between.tick(2);
    }
#pragma GCC unroll 4  // a quarter of the loop overhead: 6.5 -> 6.1 ms at 141 x 6000 x 3 axes
  for (; t < kc; ++t) frame(t);
  const V A[8] = {a0, a1, a2, a3, a4, a5, a6, a7}, B[8] = {b0, b1, b2, b3, b4, b5, b6, b7};
  for (int r = 0; r < 8; ++r) {
    L::add_to(tile + r * 2 * w, A[r]);
    L::add_to(tile + r * 2 * w + w, B[r]);
  }
}

template <typename L>
OPTIMARK_TARGET_AVX512 inline void micro_kernel_avx512(const typename L::T* rp, const typename L::T* cp,
                                                       std::size_t ps, Index kc, double* tile) {
  NoInterleave none;
  micro_kernel_avx512_with<L>(rp, cp, ps, kc, tile, none);
}

/// The right half of that tile only (8 rows x the second vector of columns), for the tile of
/// a diagonal block whose left half lies below the diagonal: 8 FMAs per frame instead of 16
/// (so between.tick(1) after every 8 frames).
template <typename L, typename Between>
OPTIMARK_TARGET_AVX512 inline void micro_kernel_avx512_tail_with(const typename L::T* rp, const typename L::T* cp,
                                                                 std::size_t ps, Index kc, double* tile,
                                                                 Between& between) {
  constexpr int w = L::lanes;
  typename L::V acc[8];
  for (int r = 0; r < 8; ++r) acc[r] = L::zero();
  const typename L::T* c1 = cp + ps;
  const auto frame = [&](Index t) OPTIMARK_TARGET_AVX512_INLINE {
    const typename L::V x1 = L::load(c1 + t * w);
    for (int r = 0; r < 8; ++r) acc[r] = L::fmadd(L::set1(rp[t * w + r]), x1, acc[r]);
  };
  Index t = 0;
  if constexpr (Between::active)
    for (; t + 8 <= kc; t += 8) {
#pragma GCC unroll 4
      for (Index f = t; f < t + 8; ++f) frame(f);
      between.tick(1);
    }
  for (; t < kc; ++t) frame(t);
  for (int r = 0; r < 8; ++r) L::add_to(tile + r * 2 * w + w, acc[r]);
}

template <typename L>
OPTIMARK_TARGET_AVX512 inline void micro_kernel_avx512_tail(const typename L::T* rp, const typename L::T* cp,
                                                            std::size_t ps, Index kc, double* tile) {
  NoInterleave none;
  micro_kernel_avx512_tail_with<L>(rp, cp, ps, kc, tile, none);
}

/// Adds 8 shifted frames d[0..8) of a panel of 8 double columns to its running sums and
/// non-zero flags. Pairwise trees: one add and one compare on the loop-carried chains per 8
/// frames (a running add per frame made the packing latency-bound).
OPTIMARK_TARGET_AVX512 inline void add_eight_frames_d(const __m512d* d, __m512d& sum, __mmask8& nz) {
  const __m512d s01 = _mm512_add_pd(d[0], d[1]), s23 = _mm512_add_pd(d[2], d[3]);
  const __m512d s45 = _mm512_add_pd(d[4], d[5]), s67 = _mm512_add_pd(d[6], d[7]);
  sum = _mm512_add_pd(sum, _mm512_add_pd(_mm512_add_pd(s01, s23), _mm512_add_pd(s45, s67)));
  const __m512d n01 = _mm512_or_pd(d[0], d[1]), n23 = _mm512_or_pd(d[2], d[3]);
  const __m512d n45 = _mm512_or_pd(d[4], d[5]), n67 = _mm512_or_pd(d[6], d[7]);
  const __m512d any = _mm512_or_pd(_mm512_or_pd(n01, n23), _mm512_or_pd(n45, n67));
  // Some bit besides the sign set in some frame <=> some shifted value != 0 (or NaN).
  const __m512i mag = _mm512_andnot_si512(_mm512_set1_epi64(INT64_MIN), _mm512_castpd_si512(any));
  nz = static_cast<__mmask8>(nz | _mm512_test_epi64_mask(mag, mag));
}

/// Adds a panel's running sums and flags to its 8 columns' totals.
OPTIMARK_TARGET_AVX512 inline void add_panel_sums_d(__m512d sum, __mmask8 nz, double* sums, unsigned char* nonzero) {
  alignas(64) double s[8];
  _mm512_store_pd(s, sum);
  for (int c = 0; c < 8; ++c) {
    sums[c] += s[c];
    if (nz & (1u << c)) nonzero[c] = 1;
  }
}

/// Packs frames t .. t + 8 of a full panel of 8 double columns: the 8x8 block transposed in
/// registers (24 shuffles per 64 values), shifted, stored, and added to the panel's running
/// sum and non-zero flags (add_eight_frames_d).
OPTIMARK_TARGET_AVX512 inline __attribute__((always_inline)) void pack_eight_frames_d(const double* const* col, __m512d sh,
                                                                                   Index t, double* dst, __m512d& sum,
                                                                                   __mmask8& nz) {
  const __m512d r0 = _mm512_loadu_pd(col[0] + t), r1 = _mm512_loadu_pd(col[1] + t);
  const __m512d r2 = _mm512_loadu_pd(col[2] + t), r3 = _mm512_loadu_pd(col[3] + t);
  const __m512d r4 = _mm512_loadu_pd(col[4] + t), r5 = _mm512_loadu_pd(col[5] + t);
  const __m512d r6 = _mm512_loadu_pd(col[6] + t), r7 = _mm512_loadu_pd(col[7] + t);
  // lane q of tE = frame 2q, of tO = frame 2q+1, each as (row 2k, row 2k+1)
  const __m512d e01 = _mm512_unpacklo_pd(r0, r1), o01 = _mm512_unpackhi_pd(r0, r1);
  const __m512d e23 = _mm512_unpacklo_pd(r2, r3), o23 = _mm512_unpackhi_pd(r2, r3);
  const __m512d e45 = _mm512_unpacklo_pd(r4, r5), o45 = _mm512_unpackhi_pd(r4, r5);
  const __m512d e67 = _mm512_unpacklo_pd(r6, r7), o67 = _mm512_unpackhi_pd(r6, r7);
  const __m512d ae04 = _mm512_shuffle_f64x2(e01, e23, 0x88), ae26 = _mm512_shuffle_f64x2(e01, e23, 0xDD);
  const __m512d ao15 = _mm512_shuffle_f64x2(o01, o23, 0x88), ao37 = _mm512_shuffle_f64x2(o01, o23, 0xDD);
  const __m512d be04 = _mm512_shuffle_f64x2(e45, e67, 0x88), be26 = _mm512_shuffle_f64x2(e45, e67, 0xDD);
  const __m512d bo15 = _mm512_shuffle_f64x2(o45, o67, 0x88), bo37 = _mm512_shuffle_f64x2(o45, o67, 0xDD);
  __m512d f[8];
  f[0] = _mm512_shuffle_f64x2(ae04, be04, 0x88);
  f[4] = _mm512_shuffle_f64x2(ae04, be04, 0xDD);
  f[2] = _mm512_shuffle_f64x2(ae26, be26, 0x88);
  f[6] = _mm512_shuffle_f64x2(ae26, be26, 0xDD);
  f[1] = _mm512_shuffle_f64x2(ao15, bo15, 0x88);
  f[5] = _mm512_shuffle_f64x2(ao15, bo15, 0xDD);
  f[3] = _mm512_shuffle_f64x2(ao37, bo37, 0x88);
  f[7] = _mm512_shuffle_f64x2(ao37, bo37, 0xDD);
  __m512d d[8];
  for (int q = 0; q < 8; ++q) {
    d[q] = _mm512_sub_pd(f[q], sh);
    _mm512_store_pd(dst + (t + q) * 8, d[q]);
  }
  add_eight_frames_d(d, sum, nz);
}

/// Frames k8 .. kc (kc - k8 < 8) of a full panel of 8 double columns, by the portable loop:
/// the tail of pack_panel_avx512_d (and of PanelPackJob), after the panel's sums were added.
inline void pack_columns_tail_d(const double* const* col, const double* shift, Index k8, Index kc, double* dst,
                                double* sums, unsigned char* nonzero) {
  if (k8 == kc) return;
  const double* tail[8];
  for (int c = 0; c < 8; ++c) tail[c] = col[c] + k8;
  pack_panel_generic<8>(tail, shift, kc - k8, dst + k8 * 8, sums, nonzero);
}

/// Packs a full panel of 8 double columns, 8 frames at a time (pack_eight_frames_d). Frames
/// past the last multiple of 8 go through the portable loop. `ahead` (or null): the next
/// panel's 8 columns at the same frames, prefetched one line per column per 8 frames (see
/// prefetch_ahead).
OPTIMARK_TARGET_AVX512 inline void pack_panel_avx512_d(const double* const* col, const double* shift,
                                                       Index kc, double* dst, double* sums,
                                                       unsigned char* nonzero, const double* const* ahead) {
  const __m512d sh = _mm512_loadu_pd(shift);
  __m512d sum = _mm512_setzero_pd();
  __mmask8 nz = 0;
  const Index k8 = kc - kc % 8;
  for (Index t = 0; t < k8; t += 8) {
    if (ahead) prefetch_ahead<8>(ahead, t);
    pack_eight_frames_d(col, sh, t, dst, sum, nz);
  }
  add_panel_sums_d(sum, nz, sums, nonzero);
  pack_columns_tail_d(col, shift, k8, kc, dst, sums, nonzero);
}

/// Load masks of the three vectors that hold one axis of `width` (0..L) interleaved markers:
/// the axis's values lie at offsets 0, 3, .., 3 (width - 1) of 3 L consecutive values, and a
/// lane past the last one is not read (no fault past the end of the source, no padding read).
template <int L>
inline std::uint32_t interleaved3_mask(int width, int v) {
  const int last = 3 * (width - 1) - L * v;  // the last offset wanted, relative to vector v
  if (width <= 0 || last < 0) return 0;
  return last >= L - 1 ? std::uint32_t((std::uint64_t(1) << L) - 1) : std::uint32_t((std::uint64_t(1) << (last + 1)) - 1);
}

/// Prefetches the lines that frame t + 32 of pack_interleaved3 will read: the 192 bytes of its
/// row that hold a panel's three axes (24 doubles or 48 floats), four prefetches at fixed
/// offsets. Why: each frame of a C-order source is a new row (3.4 KB on at 141 markers) and
/// nearly every one a new 4 KiB page, where the hardware prefetchers stop. Prefetching 32 rows
/// ahead took the C-order call from 1.11-1.16x to 1.05-1.06x the in-place F-order one at 141 x
/// 6000 double, and from 1.19-1.20x to 1.01-1.02x in float (one thread, the two calls
/// alternating in one process, medians of 100; 16 and 48 rows measured the same as 32, 64 a
/// little worse). Near a block's end it prefetches rows past the block (and at the source's last
/// frames, addresses past the source: a prefetch never faults, and the address is formed as an
/// integer, not as a pointer past the array). Stopping at the block's end, or offsets fitted to
/// a narrow panel's span, measured slower (1.12-1.24x: the variable offsets spilled registers).
OPTIMARK_TARGET_AVX512 inline void prefetch_row_ahead(const void* row, Index t, Index step_bytes) {
  constexpr Index ahead = 32;
  const std::uintptr_t q = reinterpret_cast<std::uintptr_t>(row) + std::uintptr_t((t + ahead) * step_bytes);
  __builtin_prefetch(reinterpret_cast<const void*>(q), 0, 3);
  __builtin_prefetch(reinterpret_cast<const void*>(q + 64), 0, 3);
  __builtin_prefetch(reinterpret_cast<const void*>(q + 128), 0, 3);
  __builtin_prefetch(reinterpret_cast<const void*>(q + 191), 0, 3);
}

/// Frame t of pack_interleaved3_avx512_d: picked, shifted, stored, returned.
OPTIMARK_TARGET_AVX512 inline __m512d interleaved3_frame_d(Index t, const double* row, Index frame_step, __mmask8 m0,
                                                           __mmask8 m1, __mmask8 m2, __m512i pick01, __m512i pick2,
                                                           __m512d sh, double* dst) {
  const double* r = row + t * frame_step;
  const __m512d v0 = _mm512_maskz_loadu_pd(m0, r), v1 = _mm512_maskz_loadu_pd(m1, r + 8);
  const __m512d v2 = _mm512_maskz_loadu_pd(m2, r + 16);
  const __m512d f = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(v0, pick01, v1), 0xC0, pick2, v2);
  const __m512d d = _mm512_sub_pd(f, sh);
  _mm512_store_pd(dst + t * 8, d);
  return d;
}

/// The three loads' masks and the two permutes' indices that pick one axis of `width` (0..8)
/// double columns out of a frame's 24 consecutive values (pack_interleaved3_avx512_d).
struct Interleaved3D {
  __mmask8 m0, m1, m2;
  __m512i pick01, pick2;
};
OPTIMARK_TARGET_AVX512 inline Interleaved3D interleaved3_setup_d(int width) {
  Interleaved3D g;
  g.m0 = __mmask8(interleaved3_mask<8>(width, 0)), g.m1 = __mmask8(interleaved3_mask<8>(width, 1));
  g.m2 = __mmask8(interleaved3_mask<8>(width, 2));
  // lanes 0..5: offsets 0, 3, .., 15 of (v0, v1); lanes 6, 7: offsets 18, 21 = v2's lanes 2, 5.
  g.pick01 = _mm512_set_epi64(0, 0, 15, 12, 9, 6, 3, 0), g.pick2 = _mm512_set_epi64(5, 2, 0, 0, 0, 0, 0, 0);
  return g;
}

/// Frames t .. t + 8 of pack_interleaved3_avx512_d: picked, shifted, stored, and added to the
/// panel's running sum and flags (add_eight_frames_d), each frame's row prefetched 32 ahead.
OPTIMARK_TARGET_AVX512 inline __attribute__((always_inline)) void pack_eight_rows3_d(const double* row, Index frame_step,
                                                                                  const Interleaved3D& g, __m512d sh,
                                                                                  Index t, double* dst, __m512d& sum,
                                                                                  __mmask8& nz) {
  __m512d d[8];
  for (int q = 0; q < 8; ++q) {
    prefetch_row_ahead(row, t + q, frame_step * Index(sizeof(double)));
    d[q] = interleaved3_frame_d(t + q, row, frame_step, g.m0, g.m1, g.m2, g.pick01, g.pick2, sh, dst);
  }
  add_eight_frames_d(d, sum, nz);
}

/// Frames k8 .. kc (kc - k8 < 8) of pack_interleaved3_avx512_d, their sums and flags added as
/// pack_panel_generic adds them: column by column, frame by frame.
OPTIMARK_TARGET_AVX512 inline void pack_rows3_tail_d(const double* row, Index frame_step, const Interleaved3D& g,
                                                     __m512d sh, Index k8, Index kc, double* dst, double* sums,
                                                     unsigned char* nonzero) {
  for (Index t = k8; t < kc; ++t) (void)interleaved3_frame_d(t, row, frame_step, g.m0, g.m1, g.m2, g.pick01, g.pick2, sh, dst);
  for (int c = 0; c < 8 && k8 < kc; ++c) {
    double tail = 0;
    bool any = false;
    for (Index t = k8; t < kc; ++t) {
      tail += dst[t * 8 + c];
      any = any || dst[t * 8 + c] != 0.0;
    }
    sums[c] += tail;
    if (any) nonzero[c] = 1;
  }
}

/// Packs one axis of a panel of 8 double columns straight from a frame-major source whose
/// columns lie 3 apart (a C-order (T, M, 3) array: one axis of 8 markers spans 24 consecutive
/// values of a frame): frame t of column c at row[t * frame_step + 3 c], for c < width;
/// columns past `width` pack to zeros (their shift is 0). Per frame, three masked loads and
/// two permutes pick the axis out, so the source is read once, row by row, with no gathered
/// copy. Why: the gather-then-transpose it replaces wrote and re-read a W x kc block and made
/// the C-order call 2.1x the in-place F-order one (141 x 6000; 1.07-1.30x with this packer, and
/// 1.05-1.06x once it prefetched its rows: prefetch_row_ahead).
/// Packing all three axes in one pass over the rows measured slower (probably because three
/// packed blocks no longer fit in L2 beside the micro-kernels), and so did packing 8 frames of
/// every panel before the next 8. The values, the shifted sums (the same pairwise tree per 8
/// frames) and the flags are those of pack_panel_avx512_d on the gathered columns, bit for bit.
OPTIMARK_TARGET_AVX512 inline void pack_interleaved3_avx512_d(const double* row, Index frame_step, int width,
                                                              const double* shift, Index kc, double* dst,
                                                              double* sums, unsigned char* nonzero) {
  const Interleaved3D g = interleaved3_setup_d(width);
  const __m512d sh = _mm512_loadu_pd(shift);
  __m512d sum = _mm512_setzero_pd();
  __mmask8 nz = 0;
  const Index k8 = kc - kc % 8;
  for (Index t = 0; t < k8; t += 8) pack_eight_rows3_d(row, frame_step, g, sh, t, dst, sum, nz);
  add_panel_sums_d(sum, nz, sums, nonzero);
  pack_rows3_tail_d(row, frame_step, g, sh, k8, kc, dst, sums, nonzero);
}

/// The packing of one phase's panels (one block of frames of one axis of a double source;
/// panels [p0, p1), a thread's share), cut into steps of 8 frames that the micro-kernels of
/// the phase before run between their own frames (micro_kernel_avx512_with): tick(units)
/// counts the kernels' work, 2 units per 8 frames of a full tile, and every `every` units one
/// step packs the next 8 frames. finish() (once a begin) packs what is left, then adds the
/// panels' sums and packs their frames past the last multiple of 8, in the order
/// pack_panel_avx512_d and pack_interleaved3_avx512_d do: the same values, bit for bit.
/// The source: frame t of column j at src[j * ld + t * frame_step], either column-major
/// (frame_step 1, ld >= frames) or a C-order (T, M, 3) array's axis (ld 3).
///
/// Why: at 141 x 6000 packing read the 20 MB input between the products, 15 % of the call.
/// Run beside the multiply-adds it is mostly hidden, as long as the two packed phases stay in
/// L2 (Engine::overlaps_packing says where). Steps spread evenly over the phase measured faster
/// than packing as early as possible (3.80 against 3.94 ms for the sweep at 141 x 6000).
struct PanelPackJob {
  static constexpr bool active = true;  // a Between of the micro-kernels
  /// Starts the job: frames [t0, t0 + kc) of columns j = p * 8 + c of `src` (m columns;
  /// columns past m pack to zeros: column-major ones read `zeros`, kc of them), panel p into
  /// dst + (p * ps), shifts `shift`, sums and flags `sums` / `nonzero` (indexed by column).
  OPTIMARK_TARGET_AVX512 void begin(const double* src_, Index ld_, Index frame_step_, Index m_, Index t0_, Index kc_,
                                    const double* zeros_, const double* shift_, double* dst_, std::size_t ps_,
                                    double* sums_, unsigned char* nonzero_, Index p0_, Index p1_, int every_) {
    src = src_, ld = ld_, frame_step = frame_step_, m = m_, t0 = t0_, kc = kc_, k8 = kc_ - kc_ % 8, zeros = zeros_;
    shift = shift_, dst = dst_, ps = ps_, sums = sums_, nonzero = nonzero_, p0 = p0_, p1 = p1_;
    every = std::max(1, every_), countdown = every;
    panel_sum.resize(std::size_t(std::max<Index>(0, p1 - p0)) * 8);
    panel_nz.resize(std::size_t(std::max<Index>(0, p1 - p0)));
    p = p0, t = 0;
    open = true;
    pending = p < p1 && k8 > 0;
    if (pending) start_panel();
  }
  /// The kernels' work since the last call: a step when `every` units have passed.
  OPTIMARK_TARGET_AVX512 inline __attribute__((always_inline)) void tick(int units) {
    if ((countdown -= units) > 0 || !pending) return;
    countdown += every;
    step();
  }
  OPTIMARK_TARGET_AVX512 void finish() {
    if (!open) return;  // finished already
    open = false;
    while (pending) step();
    for (Index q = p0; q < p1; ++q) {
      const std::size_t i = std::size_t(q - p0);
      double* su = sums + q * 8;
      unsigned char* nz_ = nonzero + q * 8;
      add_panel_sums_d(k8 > 0 ? _mm512_loadu_pd(panel_sum.data() + i * 8) : _mm512_setzero_pd(), k8 > 0 ? panel_nz[i] : 0,
                       su, nz_);
      if (k8 == kc) continue;
      double* out = dst + std::size_t(q) * ps;
      if (frame_step == 1) {
        const double* cols[8];
        columns(q, cols);
        pack_columns_tail_d(cols, shift + q * 8, k8, kc, out, su, nz_);
      } else {
        pack_rows3_tail_d(src + q * 8 * 3 + t0 * frame_step, frame_step, interleaved3_setup_d(width(q)),
                          _mm512_loadu_pd(shift + q * 8), k8, kc, out, su, nz_);
      }
    }
  }

 private:
  int width(Index q) const { return int(std::clamp<Index>(m - q * 8, 0, 8)); }
  void columns(Index q, const double** col) const {
    for (int c = 0; c < 8; ++c) {
      const Index j = q * 8 + c;
      col[c] = j < m ? src + j * ld + t0 : zeros;
    }
  }
  OPTIMARK_TARGET_AVX512 void start_panel() {
    if (frame_step == 1) columns(p, col);
    else row = src + p * 8 * 3 + t0 * frame_step, rows3 = interleaved3_setup_d(width(p));
    sh = _mm512_loadu_pd(shift + p * 8);
    sum = _mm512_setzero_pd();
    nz = 0;
  }
  OPTIMARK_TARGET_AVX512 inline __attribute__((always_inline)) void step() {
    double* out = dst + std::size_t(p) * ps;
    if (frame_step == 1) pack_eight_frames_d(col, sh, t, out, sum, nz);
    else pack_eight_rows3_d(row, frame_step, rows3, sh, t, out, sum, nz);
    if ((t += 8) < k8) return;
    const std::size_t i = std::size_t(p - p0);
    _mm512_storeu_pd(panel_sum.data() + i * 8, sum);
    panel_nz[i] = nz;
    t = 0;
    if (++p < p1) start_panel();
    else pending = false;
  }

  const double* src = nullptr;
  Index ld = 0, frame_step = 1, m = 0, t0 = 0, kc = 0, k8 = 0;
  const double* zeros = nullptr;
  const double* shift = nullptr;
  double* dst = nullptr;
  std::size_t ps = 0;
  double* sums = nullptr;
  unsigned char* nonzero = nullptr;
  Index p0 = 0, p1 = 0, p = 0, t = 0;
  int every = 1, countdown = 1;
  bool open = false;     // begun, not yet finished
  bool pending = false;  // steps left
  const double* col[8] = {};  // column-major: the panel's columns at frame t0
  const double* row = nullptr;  // C-order: the panel's first value at frame t0
  Interleaved3D rows3{};
  __m512d sh, sum;
  __mmask8 nz = 0;
  // Each finished panel's running sums (8 a panel) and non-zero flags, added to `sums` by
  // finish(): step() runs inside the micro-kernels' loop, and keeps to stores there.
  std::vector<double> panel_sum;
  std::vector<__mmask8> panel_nz;
};

/// The AVX-512 double micro-kernels with a PanelPackJob between their frames.
OPTIMARK_TARGET_AVX512 inline void micro_kernel_avx512_d_packing(const double* rp, const double* cp, std::size_t ps,
                                                                 Index kc, double* tile, PanelPackJob& job) {
  micro_kernel_avx512_with<Avx512Double>(rp, cp, ps, kc, tile, job);
}
OPTIMARK_TARGET_AVX512 inline void micro_kernel_avx512_d_tail_packing(const double* rp, const double* cp, std::size_t ps,
                                                                      Index kc, double* tile, PanelPackJob& job) {
  micro_kernel_avx512_tail_with<Avx512Double>(rp, cp, ps, kc, tile, job);
}

/// The same for 16 float columns (48 consecutive values a frame): sums in double, frame by
/// frame, the last kc % 8 frames added to `sums` one by one, as pack8_avx_f adds them.
OPTIMARK_TARGET_AVX512 inline void pack_interleaved3_avx512_f(const float* row, Index frame_step, int width,
                                                              const float* shift, Index kc, float* dst,
                                                              double* sums, unsigned char* nonzero) {
  const __mmask16 m0 = __mmask16(interleaved3_mask<16>(width, 0)), m1 = __mmask16(interleaved3_mask<16>(width, 1)),
                  m2 = __mmask16(interleaved3_mask<16>(width, 2));
  // lanes 0..10: offsets 0, 3, .., 30 of (v0, v1); lanes 11..15: offsets 33, .., 45 = v2's 1, 4, .., 13.
  const __m512i pick01 = _mm512_set_epi32(0, 0, 0, 0, 0, 30, 27, 24, 21, 18, 15, 12, 9, 6, 3, 0);
  const __m512i pick2 = _mm512_set_epi32(13, 10, 7, 4, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512 sh = _mm512_loadu_ps(shift);
  __m512d sum_lo = _mm512_setzero_pd(), sum_hi = sum_lo;
  __mmask16 nz = 0;
  const Index k8 = kc - kc % 8;
  for (Index t = 0; t < kc; ++t) {
    prefetch_row_ahead(row, t, frame_step * Index(sizeof(float)));
    const float* r = row + t * frame_step;
    const __m512 v0 = _mm512_maskz_loadu_ps(m0, r), v1 = _mm512_maskz_loadu_ps(m1, r + 16);
    const __m512 v2 = _mm512_maskz_loadu_ps(m2, r + 32);
    const __m512 f = _mm512_mask_permutexvar_ps(_mm512_permutex2var_ps(v0, pick01, v1), 0xF800, pick2, v2);
    const __m512 d = _mm512_sub_ps(f, sh);
    _mm512_store_ps(dst + t * 16, d);
    if (t >= k8) continue;  // the tail is added below, as pack8_avx_f adds it
    sum_lo = _mm512_add_pd(sum_lo, _mm512_cvtps_pd(_mm512_castps512_ps256(d)));
    sum_hi = _mm512_add_pd(sum_hi, _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(d), 1))));
    nz = static_cast<__mmask16>(nz | _mm512_cmp_ps_mask(d, _mm512_setzero_ps(), _CMP_NEQ_UQ));
  }
  alignas(64) double s[16];
  _mm512_store_pd(s, sum_lo);
  _mm512_store_pd(s + 8, sum_hi);
  for (int c = 0; c < 16; ++c) {
    sums[c] += s[c];
    if (nz & (1u << c)) nonzero[c] = 1;
  }
  for (Index t = k8; t < kc; ++t)
    for (int c = 0; c < 16; ++c) {
      sums[c] += double(dst[t * 16 + c]);
      if (dst[t * 16 + c] != 0.0f) nonzero[c] = 1;
    }
}

/// Packs 8 float columns x kc frames into lanes [0, 8) of rows of width W (8 or 16), 8x8
/// blocks transposed in registers; sums in double, non-zero flags as masks.
template <int W>
OPTIMARK_TARGET_AVX2 inline void pack8_avx_f(const float* const* col, const float* shift, Index kc,
                                             float* dst, double* sums, unsigned char* nonzero,
                                             const float* const* ahead) {
  const __m256 sh = _mm256_loadu_ps(shift);
  __m256d sum_lo = _mm256_setzero_pd(), sum_hi = sum_lo;
  int nz = 0;
  const Index k8 = kc - kc % 8;
  for (Index t = 0; t < k8; t += 8) {
    if (ahead && t % 16 == 0) prefetch_ahead<8>(ahead, t);  // a line holds 16 floats
    __m256 r[8];
    for (int c = 0; c < 8; ++c) r[c] = _mm256_loadu_ps(col[c] + t);
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    __m256 f[8];
    f[0] = _mm256_permute2f128_ps(s0, s4, 0x20), f[4] = _mm256_permute2f128_ps(s0, s4, 0x31);
    f[1] = _mm256_permute2f128_ps(s1, s5, 0x20), f[5] = _mm256_permute2f128_ps(s1, s5, 0x31);
    f[2] = _mm256_permute2f128_ps(s2, s6, 0x20), f[6] = _mm256_permute2f128_ps(s2, s6, 0x31);
    f[3] = _mm256_permute2f128_ps(s3, s7, 0x20), f[7] = _mm256_permute2f128_ps(s3, s7, 0x31);
    for (int q = 0; q < 8; ++q) {
      const __m256 d = _mm256_sub_ps(f[q], sh);
      _mm256_storeu_ps(dst + (t + q) * W, d);
      sum_lo = _mm256_add_pd(sum_lo, _mm256_cvtps_pd(_mm256_castps256_ps128(d)));
      sum_hi = _mm256_add_pd(sum_hi, _mm256_cvtps_pd(_mm256_extractf128_ps(d, 1)));
      nz |= _mm256_movemask_ps(_mm256_cmp_ps(d, _mm256_setzero_ps(), _CMP_NEQ_UQ));
    }
  }
  alignas(32) double s[8];
  _mm256_store_pd(s, sum_lo);
  _mm256_store_pd(s + 4, sum_hi);
  for (int c = 0; c < 8; ++c) {
    sums[c] += s[c];
    if (nz & (1 << c)) nonzero[c] = 1;
  }
  for (Index t = k8; t < kc; ++t)
    for (int c = 0; c < 8; ++c) {
      const float d = col[c][t] - shift[c];
      dst[t * W + c] = d;
      sums[c] += double(d);
      if (d != 0.0f) nonzero[c] = 1;
    }
}

/// Full panel of 16 float columns (AVX-512 float): two 8-column halves.
OPTIMARK_TARGET_AVX512 inline void pack_panel_avx512_f(const float* const* col, const float* shift,
                                                       Index kc, float* dst, double* sums,
                                                       unsigned char* nonzero, const float* const* ahead) {
  pack8_avx_f<16>(col, shift, kc, dst, sums, nonzero, ahead);
  pack8_avx_f<16>(col + 8, shift + 8, kc, dst + 8, sums + 8, nonzero + 8, ahead ? ahead + 8 : nullptr);
}

/// Full panel of 8 float columns (AVX2 float).
OPTIMARK_TARGET_AVX2 inline void pack_panel_avx2_f(const float* const* col, const float* shift,
                                                   Index kc, float* dst, double* sums,
                                                   unsigned char* nonzero, const float* const* ahead) {
  pack8_avx_f<8>(col, shift, kc, dst, sums, nonzero, ahead);
}

// ---- AVX2 + FMA --------------------------------------------------------------------------

/// The lane arithmetic of the AVX2 micro-kernel: double (4 lanes a ymm) and float (8 lanes,
/// the tile accumulated in double as in the AVX-512 kernel). One kernel template serves both,
/// so the two cannot drift apart; each call inlines to the intrinsics it names.
struct Avx2Double : LaneTypes<double, 256> {
  OPTIMARK_TARGET_AVX2 static V zero() { return _mm256_setzero_pd(); }
  OPTIMARK_TARGET_AVX2 static V load(const double* p) { return _mm256_load_pd(p); }
  OPTIMARK_TARGET_AVX2 static V broadcast(const double* p) { return _mm256_broadcast_sd(p); }
  OPTIMARK_TARGET_AVX2 static V fmadd(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }
  /// o[0..4) += v.
  OPTIMARK_TARGET_AVX2 static void add_to(double* o, V v) { _mm256_storeu_pd(o, _mm256_add_pd(_mm256_loadu_pd(o), v)); }
};
struct Avx2Float : LaneTypes<float, 256> {
  OPTIMARK_TARGET_AVX2 static V zero() { return _mm256_setzero_ps(); }
  OPTIMARK_TARGET_AVX2 static V load(const float* p) { return _mm256_load_ps(p); }
  OPTIMARK_TARGET_AVX2 static V broadcast(const float* p) { return _mm256_broadcast_ss(p); }
  OPTIMARK_TARGET_AVX2 static V fmadd(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  /// o[0..8) += v, converted to double half by half.
  OPTIMARK_TARGET_AVX2 static void add_to(double* o, V v) {
    const __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
    const __m256d hi = _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1));
    _mm256_storeu_pd(o, _mm256_add_pd(_mm256_loadu_pd(o), lo));
    _mm256_storeu_pd(o + 4, _mm256_add_pd(_mm256_loadu_pd(o + 4), hi));
  }
};

/// 4 rows x 3 vectors of columns (double: 12 columns, float: 24, panels of W = lanes): 12
/// accumulators of the 16 ymm registers.
template <typename L>
OPTIMARK_TARGET_AVX2 inline void micro_kernel_avx2(const typename L::T* rp, const typename L::T* cp,
                                                   std::size_t ps, Index kc, double* tile) {
  constexpr int w = L::lanes;
  typename L::V a[4][3];
  for (int r = 0; r < 4; ++r)
    for (int v = 0; v < 3; ++v) a[r][v] = L::zero();
  for (Index t = 0; t < kc; ++t) {
    const typename L::V x0 = L::load(cp + t * w), x1 = L::load(cp + ps + t * w), x2 = L::load(cp + 2 * ps + t * w);
    for (int r = 0; r < 4; ++r) {
      const typename L::V s = L::broadcast(rp + t * w + r);
      a[r][0] = L::fmadd(s, x0, a[r][0]);
      a[r][1] = L::fmadd(s, x1, a[r][1]);
      a[r][2] = L::fmadd(s, x2, a[r][2]);
    }
  }
  for (int r = 0; r < 4; ++r)
    for (int v = 0; v < 3; ++v) L::add_to(tile + r * 3 * w + v * w, a[r][v]);
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // OPTIMARK_SIMD_X86

/// One instruction set's geometry and routines for compute type T.
template <typename T>
struct KernelSet {
  int W = 4;   // panel width = vector lanes
  int MR = 4;  // rows per tile (broadcast)
  int NC = 8;  // columns per tile (NV vectors of W)
  void (*kernel)(const T*, const T*, std::size_t, Index, double*) = nullptr;
  /// The same tile's last W columns only (null = none): used where the first NC - W columns
  /// lie wholly below the diagonal, i.e. i0 >= j0 + NC - W.
  void (*kernel_tail)(const T*, const T*, std::size_t, Index, double*) = nullptr;
  /// Full-panel packer from a T source; null = the portable loop.
  void (*pack_same)(const T* const*, const T*, Index, T*, double*, unsigned char*, const T* const*) = nullptr;
  /// Full-panel packer of one axis of a frame-major source with columns 3 apart, i.e. a C-order
  /// (T, M, 3) array (row, frame_step, width, shift, kc, dst, sums, nonzero); null = gather first.
  void (*pack_interleaved3)(const T*, Index, int, const T*, Index, T*, double*, unsigned char*) = nullptr;
#if OPTIMARK_SIMD_X86
  /// kernel and kernel_tail with the next phase's packing between their frames (PanelPackJob);
  /// null = pack between the phases. AVX-512 double only.
  void (*kernel_packing)(const T*, const T*, std::size_t, Index, double*, PanelPackJob&) = nullptr;
  void (*kernel_tail_packing)(const T*, const T*, std::size_t, Index, double*, PanelPackJob&) = nullptr;
#endif
};

template <typename T>
inline KernelSet<T> kernel_set(Isa isa) {
  KernelSet<T> k;
#if OPTIMARK_SIMD_X86
  if (isa == Isa::avx512) {
    if constexpr (std::is_same<T, double>::value) {
      k.W = 8, k.MR = 8, k.NC = 16, k.kernel = &micro_kernel_avx512<Avx512Double>, k.pack_same = &pack_panel_avx512_d;
      k.pack_interleaved3 = &pack_interleaved3_avx512_d;
      k.kernel_tail = &micro_kernel_avx512_tail<Avx512Double>;
      k.kernel_packing = &micro_kernel_avx512_d_packing, k.kernel_tail_packing = &micro_kernel_avx512_d_tail_packing;
    } else {
      k.W = 16, k.MR = 8, k.NC = 32, k.kernel = &micro_kernel_avx512<Avx512Float>, k.pack_same = &pack_panel_avx512_f;
      k.pack_interleaved3 = &pack_interleaved3_avx512_f;
      k.kernel_tail = &micro_kernel_avx512_tail<Avx512Float>;
    }
    return k;
  }
  if (isa == Isa::avx2) {
    if constexpr (std::is_same<T, double>::value)
      k.W = 4, k.MR = 4, k.NC = 12, k.kernel = &micro_kernel_avx2<Avx2Double>;
    else
      k.W = 8, k.MR = 4, k.NC = 24, k.kernel = &micro_kernel_avx2<Avx2Float>, k.pack_same = &pack_panel_avx2_f;
    return k;
  }
#else
  (void)isa;
#endif
  k.W = 4, k.MR = 4, k.NC = 8, k.kernel = &micro_kernel_generic<T, 4, 8, 4>;
  return k;
}

/// Portable packer for any panel width the kernel sets use.
template <typename Src, typename T>
inline void pack_panel(int W, const Src* const* col, const T* shift, Index kc, T* dst, double* sums,
                       unsigned char* nonzero) {
  switch (W) {
    case 4: pack_panel_generic<4>(col, shift, kc, dst, sums, nonzero); break;
    case 8: pack_panel_generic<8>(col, shift, kc, dst, sums, nonzero); break;
    default: pack_panel_generic<16>(col, shift, kc, dst, sums, nonzero); break;
  }
}

}  // namespace simd
}  // namespace detail
}  // namespace optimark
