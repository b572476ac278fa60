// Internals of fast/simd_covariance.hpp: the cache-blocked sweep over frames that drives the
// micro-kernels of simd_kernels.hpp for one or three axes, its workspace, the optional thread
// team, and the final centring / normalisation. Users include <optimark/simd_covariance.hpp>.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

#include "simd_kernels.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace optimark {
namespace detail {
namespace simd {

/// A reusable barrier for a fixed team (C++17 has no std::barrier). The sweep meets it twice
/// per block of frames and axis (144 times a call at 6000 frames; once where the packing runs
/// inside the micro-kernels, Engine::overlaps_packing): a waiter spins on the
/// generation (up to 2^14 pause instructions, a fraction of a millisecond) before it sleeps on the condition variable, because a
/// sleep and wake-up per meeting cost more than the block's work at face sizes (measured,
/// BM_CorrelationOptimizedThreads at 141 x 6000: 2 threads took 6.5 ms against 5.4 ms for one
/// with a sleeping barrier).
class Barrier {
 public:
  explicit Barrier(int count) : count_(count) {}
  void wait() {
    if (count_ <= 1) return;
    const std::size_t generation = generation_.load(std::memory_order_acquire);
    if (waiting_.fetch_add(1, std::memory_order_acq_rel) + 1 == count_) {
      waiting_.store(0, std::memory_order_relaxed);  // before the release below: the next round starts at 0
      {
        std::lock_guard<std::mutex> lock(mutex_);  // a sleeper checks the generation under it: no lost wake-up
        generation_.fetch_add(1, std::memory_order_release);
      }
      cv_.notify_all();
      return;
    }
    for (int i = 0; i < spin_limit; ++i) {
      if (generation_.load(std::memory_order_acquire) != generation) return;
      pause();
    }
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != generation; });
  }

 private:
  static constexpr int spin_limit = 1 << 14;  // pause rounds before sleeping
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#else
    std::this_thread::yield();
#endif
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  const int count_;
  std::atomic<int> waiting_{0};
  std::atomic<std::size_t> generation_{0};
};

/// Asks Linux for transparent huge pages on the not yet touched storage of a result of 8 MiB
/// or more (a hint: where it is refused or unsupported nothing changes). Why: a correlation returns new
/// matrices, and their first touch in 4 KiB pages is one page fault per 512 doubles. At 2048
/// markers the three results are 96 MiB, 24,576 faults; on the 2-core VM of the README a fault
/// costs about 11 us (a fresh 400 MB memset ran at 0.36 GB/s against 22 GB/s for touched
/// memory), so the faults took longer than the products at 2048 x 600.
inline void advise_huge_pages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
  if (bytes < 4 * huge) return;
  const std::uintptr_t p = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t b = (p + huge - 1) & ~(huge - 1), e = (p + bytes) & ~(huge - 1);
  if (e > b) (void)madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

/// Prefetches, for writing, the `count` doubles of the tile store that the next micro-kernel
/// call adds its block into, while the current call runs. Why: from 512 markers an axis's tile
/// store (m^2 / 2 doubles, 16 MiB at 2048) and the three axes' together outgrow the caches, so
/// each block of frames found its tiles in memory and every micro-kernel call stalled on its
/// final load-add-store. Prefetched one call ahead, alternating in one process (one thread,
/// double, medians): 2048 x 6000 1112-1381 -> 972-1015 ms, 512 x 6000 64-70 -> 58-62 ms,
/// 2048 x 600 157-186 -> 121-157 ms, float 2048 x 6000 702 -> 633 ms; 141 x 6000 (80 KiB a
/// tile store, in L2) unchanged. Two calls ahead, or into L2 only, measured the same or slower.
inline void prefetch_tile(const double* tile, int count) {
  const char* p = reinterpret_cast<const char*>(tile);
  for (int b = 0; b < count * int(sizeof(double)); b += 64) __builtin_prefetch(p + b, 1, 3);
}

/// Runs body(thread_index) on `threads` threads (the caller is thread 0) and joins them.
template <typename Body>
void run_team(int threads, Body&& body) {
  if (threads <= 1) {
    body(0);
    return;
  }
  std::vector<std::thread> team;
  team.reserve(std::size_t(threads - 1));
  for (int i = 1; i < threads; ++i) team.emplace_back([&body, i] { body(i); });
  body(0);
  for (std::thread& t : team) t.join();
}

/// 64-byte aligned, reusable storage (grows, never shrinks).
template <typename T>
class AlignedBuffer {
 public:
  T* get(std::size_t count) {
    const std::size_t pad = 64 / sizeof(T);
    if (raw_.size() < count + pad) raw_.assign(count + pad, T(0));
    const auto addr = reinterpret_cast<std::uintptr_t>(raw_.data());
    return reinterpret_cast<T*>((addr + 63) & ~std::uintptr_t(63));
  }

 private:
  std::vector<T> raw_;
};

/// The tile store of up to three axes, one allocation: zeroed(axes, per_axis) sets it to
/// axes x per_axis zeros, axis(a) being a's from a * per_axis (grows, never shrinks; a copy
/// copies what is in use).
///
/// Why not a std::vector per axis: a vector writes its zeros as it allocates, so a fresh one
/// is first touched in 4 KiB pages, and at 2048 markers the three axes' stores are 50 MB,
/// 12,288 page faults (see advise_huge_pages for what one costs on the README's VM), paid by a
/// kernel's first call. Here the storage is allocated untouched, advised into huge pages (one
/// allocation, so that 1024 markers' 12.6 MB qualify too), and then zeroed. Measured
/// 2026-12-25 (a new SimdCovariance a round, one thread, 2048 x 6000 double, the process's
/// first round left out): its first call took 806-850 ms before and 752-774 ms after, its
/// second 742-750 and 742-773 ms.
class TileStore {
 public:
  TileStore() = default;
  TileStore(const TileStore& o) { *this = o; }
  TileStore& operator=(const TileStore& o) {
    if (this != &o) {
      grow(o.used_);
      std::copy(o.data_.get(), o.data_.get() + o.used_, data_.get());
      used_ = o.used_, per_axis_ = o.per_axis_;
    }
    return *this;
  }
  TileStore(TileStore&&) = default;
  TileStore& operator=(TileStore&&) = default;

  void zeroed(int axes, std::size_t per_axis) {
    used_ = std::size_t(axes) * per_axis, per_axis_ = per_axis;
    grow(used_);
    std::fill(data_.get(), data_.get() + used_, 0.0);
  }
  double* axis(int a) { return data_.get() + std::size_t(a) * per_axis_; }
  const double* axis(int a) const { return data_.get() + std::size_t(a) * per_axis_; }

 private:
  void grow(std::size_t count) {
    if (count <= capacity_) return;
    data_.reset(new double[count]);  // default-initialised: no page touched yet
    capacity_ = count;
    advise_huge_pages(data_.get(), count * sizeof(double));
  }
  std::unique_ptr<double[]> data_;
  std::size_t capacity_ = 0, used_ = 0, per_axis_ = 0;
};

/// Shifted co-moments of up to three axes in one sweep over the frames.
///
/// For every axis a and columns i <= j it forms, with the shift s_j = X(0, j) (the first
/// frame, so that a constant column shifts to exact zeros and offsets of 1e6 mm cancel
/// exactly):
///   S_ij = sum_t (X_ti - s_i)(X_tj - s_j)   (double tile store; block sums in T)
///   u_j  = sum_t (X_tj - s_j)               (double)
///   nonzero_j = some X_tj != s_j            (the exact zero-variance test)
/// and then cov_ij = (S_ij - u_i u_j / n) / n. T is the arithmetic of the products (float or
/// double); Src the stored data (float data may run in double: double accumulation).
template <typename T>
class Engine {
 public:
  /// Frames per block (the cache blocking of the frame dimension); 0 = block_frames_for(m).
  Index block_frames = 0;

  /// The default block: 256 frames, 512 for float products from 1024 markers. Why: each block
  /// adds into the whole double tile store (m^2 / 2 doubles an axis, 16 MiB at 2048 markers),
  /// read and written once per block; float products finish a block in half the time of
  /// double ones, so there that traffic weighs twice as much, and halving the blocks measured
  /// 7-11 % off the call at 1024 and 2048 markers (600 and 6000 frames; 3 % at 512, not taken).
  /// Float block sums then hold up to 512 products.
  static Index block_frames_for(Index m) { return std::is_same<T, float>::value && m >= 1024 ? 512 : 256; }

  /// Pack the next phase inside this phase's micro-kernels where overlaps_packing allows
  /// (tuning: the results are the same, bit for bit, either way). default: true.
  bool overlap_packing = true;

  /// Whether a sweep packs each phase (a block of frames of one axis) inside the previous
  /// phase's micro-kernels (PanelPackJob) rather than before its own: with the AVX-512 double
  /// kernels, a source they read in place (column-major, or C-order (T, M, 3): `in_place`)
  /// of the products' type, and one phase's panels of at most
  /// 384 KiB (192 markers at 256 frames), so that both phases' panels stay in L2 beside the
  /// kernels' operands. Why that bound, measured 2026-12-25 (one thread, x 6000 frames, this
  /// sweep against the one before it in one process, both compiled in under different
  /// namespaces, medians of 21, the same results bit for bit): the call took 0.83x the time at
  /// 48 markers, 0.91 at 96, 0.92-0.97 at 141, 0.95-0.97 at 160, 0.96-0.99 at 192, but
  /// 0.98-1.02 at 224, 1.05 at 256 and 1.02 at 384.
  bool overlaps_packing(bool in_place, std::size_t phase_elements) const {
#if OPTIMARK_SIMD_X86
    return overlap_packing && in_place && ks_.kernel_packing != nullptr &&
           phase_elements * sizeof(T) <= 384 * 1024;
#else
    (void)in_place, (void)phase_elements;
    return false;
#endif
  }

  /// Sweeps n frames of `axes` (1..3) axis matrices: frame t of column j of axis a at
  /// data[a][j * ld[a] + t * frame_step]. frame_step 1 is a column-major [n, m] matrix; a
  /// C-order numpy (T, M, 3) array has frame_step 3M, ld 3. Results stay in the workspace until
  /// the next call.
  ///
  /// The strided case reads in place too. A C-order (T, M, 3) source (ld 3) on AVX-512 is packed
  /// straight from each frame's row: the 8 (16) values of one axis of a panel lie within 24 (48)
  /// consecutive values, picked out by two permutes (pack_interleaved3; 1.05-1.06x the in-place
  /// F-order call at 141 x 6000 double with its rows prefetched, against 2.1x when it was gathered).
  /// Any other stride gathers each panel's W columns, frame by frame, into a per-thread block of
  /// W x kc and packs from there. Both give the same values in the same order as a contiguous
  /// copy, so the same results, bit for bit, without copying the whole input first.
  template <typename Src>
  void sweep(const Src* const* data, const Index* ld, int axes, Index n, Index m, Isa isa, int threads,
             Index frame_step = 1) {
    ks_ = kernel_set<T>(isa);
    n_ = n, m_ = m, axes_ = axes, threads_ = std::max(1, threads);
    const int W = ks_.W, MR = ks_.MR, NC = ks_.NC;
    const Index mp = (m + NC - 1) / NC * NC, panels = mp / W, nct = mp / NC;
    const Index kc_max = block_frames > 0 ? std::max<Index>(8, block_frames) : block_frames_for(m);
    const std::size_t ps = std::size_t(kc_max) * std::size_t(W);
    const T* zeros = zeros_.get(std::size_t(kc_max));  // AlignedBuffer zero-fills

    offsets_.assign(std::size_t(nct) + 1, 0);
    rows_.assign(std::size_t(nct), 0);
    for (Index c = 0; c < nct; ++c) {
      const Index rows = (std::min<Index>((c + 1) * NC, m) + MR - 1) / MR * MR;  // row tiles
      rows_[std::size_t(c)] = rows;
      offsets_[std::size_t(c) + 1] = offsets_[std::size_t(c)] + std::size_t(rows) * std::size_t(NC);
    }
    tiles_.zeroed(axes, offsets_.back());
    for (int a = 0; a < axes; ++a) {
      sums_[a].assign(std::size_t(mp), 0.0);
      nonzero_[a].assign(std::size_t(mp), 0);
      shift_[a].assign(std::size_t(mp), T(0));
      if (n > 0)
        for (Index j = 0; j < m; ++j) shift_[a][std::size_t(j)] = T(data[a][j * ld[a]]);
    }
    if (n == 0 || m == 0) return;

    // Static partitions (the results do not depend on them: each tile and each panel is
    // owned by one thread and summed in frame order).
    const int team = int(std::max<Index>(1, std::min<Index>(threads, nct)));
    const std::vector<Index> col_begin = column_tile_split(team);
    std::vector<Index> panel_begin(std::size_t(team) + 1, panels);
    for (int th = 0; th < team; ++th) panel_begin[std::size_t(th)] = panels * th / team;
    // Row chunks of about 512 KiB of packed data stay in L2 while column tiles stream.
    const Index chunk = std::max<Index>(NC, Index(512 * 1024 / (sizeof(T) * std::size_t(kc_max))) / NC * NC);

    // The next phase's packing runs inside this phase's micro-kernels (PanelPackJob) where
    // both phases' panels fit in L2 beside the tile store; else each phase is packed first.
    // (A C-order (T, M, 3) source too, where the AVX-512 packer reads it in place.)
    bool in_place = std::is_same<Src, T>::value && (frame_step == 1 || ks_.pack_interleaved3);
    for (int a = 0; a < axes && frame_step != 1; ++a) in_place = in_place && ld[a] == 3;
    const std::size_t phase_size = std::size_t(panels) * ps;  // one phase's panels; the second buffer's offset
    const bool overlap = overlaps_packing(in_place, phase_size);
    T* packed = packed_.get((overlap ? 2 : 1) * phase_size);

    Barrier barrier(team);
    run_team(team, [&](int th) {
      const Index p0 = panel_begin[std::size_t(th)], p1 = panel_begin[std::size_t(th) + 1];
      const Index c0 = col_begin[std::size_t(th)], c1 = col_begin[std::size_t(th) + 1];
      // The products of one phase (a block of one axis) from the packed panels `pk`, this
      // thread's column tiles; call(tail, rp, cp, tile) runs one micro-kernel.
      // Rows at or past j0 + NC - W of column tile c see only the tile's last W columns on or
      // above the diagonal (a tenth of the work at m = 141 lies in such half tiles).
      const auto tail_from = [&](Index c) { return ks_.kernel_tail ? c * NC + NC - W : rows_[std::size_t(c)]; };
      const auto products = [&](const T* pk, int a, auto&& call) {
        double* tiles = tiles_.axis(a);
        for (Index r0 = 0; r0 < mp; r0 += chunk)
          for (Index c = c0; c < c1; ++c) {
            const Index rows = rows_[std::size_t(c)];
            if (r0 >= rows) continue;
            const Index r1 = std::min(rows, r0 + chunk);
            const T* cp = pk + std::size_t(c * NC / W) * ps;
            double* tile = tiles + offsets_[std::size_t(c)];
            const Index tail = tail_from(c);
            for (Index i0 = r0; i0 < r1; i0 += MR) {
              if (i0 + MR < r1) prefetch_tile(tile + std::size_t(i0 + MR) * std::size_t(NC), MR * NC);
              call(i0 >= tail, pk + std::size_t(i0 / W) * ps + std::size_t(i0 % W), cp,
                   tile + std::size_t(i0) * std::size_t(NC));
            }
          }
      };
#if OPTIMARK_SIMD_X86
      if constexpr (std::is_same<Src, double>::value && std::is_same<T, double>::value) {
        if (overlap) {
          // Phase q = block q / axes, axis q % axes, packed into buffer q % 2 while the
          // kernels of phase q - 1 read the other; one barrier a phase (all of q + 1 packed,
          // all of q's products done before q + 2 overwrites q's buffer).
          Index units = 0;  // this thread's kernel work per 8 frames of a phase: 2 a tile, 1 a half tile
          for (Index c = c0; c < c1; ++c)
            for (Index i0 = 0; i0 < rows_[std::size_t(c)]; i0 += MR) units += i0 >= tail_from(c) ? 1 : 2;
          // A step every `every` units, so that the packing ends at about 90 % of the phase.
          const int every = p1 > p0 ? int(std::max<Index>(1, units * 9 / 10 / (p1 - p0))) : 1;
          const Index blocks = (n + kc_max - 1) / kc_max, phases = blocks * axes;
          PanelPackJob job;
          const auto begin = [&](Index q) {
            const Index t0 = q / axes * kc_max;
            const int a = int(q % axes);
            job.begin(data[a], ld[a], frame_step, m, t0, std::min(kc_max, n - t0), zeros, shift_[a].data(),
                      packed + std::size_t(q % 2) * phase_size, ps, sums_[a].data(), nonzero_[a].data(), p0, p1, every);
          };
          begin(0);
          job.finish();
          barrier.wait();
          for (Index q = 0; q < phases; ++q) {
            if (q + 1 < phases) begin(q + 1);
            const Index kc = std::min(kc_max, n - q / axes * kc_max);
            products(packed + std::size_t(q % 2) * phase_size, int(q % axes), [&](bool tail, const T* rp, const T* cp, double* tile) {
              (tail ? ks_.kernel_tail_packing : ks_.kernel_packing)(rp, cp, ps, kc, tile, job);
            });
            job.finish();
            barrier.wait();
          }
          return;
        }
      }
#endif
      std::vector<Src> gathered(frame_step == 1 ? 0 : std::size_t(W) * std::size_t(kc_max));
      for (Index t0 = 0; t0 < n; t0 += kc_max) {
        const Index kc = std::min(kc_max, n - t0);
        for (int a = 0; a < axes; ++a) {
          for (Index p = p0; p < p1; ++p) {
            const Src* col[16];
            for (int c = 0; c < W; ++c) {
              const Index j = p * W + c;
              col[c] = j < m ? data[a] + j * ld[a] + t0 * frame_step : nullptr;
            }
            T* dst = packed + std::size_t(p) * ps;
            const T* sh = shift_[a].data() + p * W;
            double* su = sums_[a].data() + p * W;
            unsigned char* nz = nonzero_[a].data() + p * W;
            if constexpr (std::is_same<Src, T>::value) {
              if (frame_step != 1 && ld[a] == 3 && ks_.pack_interleaved3) {
                // A C-order (T, M, 3) array: the axis is picked out of each frame's row as it
                // is packed, no gathered copy (a panel of padding alone packs zeros).
                const int width = int(std::clamp<Index>(m - p * W, 0, W));
                ks_.pack_interleaved3(data[a] + p * W * 3 + t0 * frame_step, frame_step, width, sh, kc, dst, su, nz);
                continue;
              }
            }
            if (frame_step != 1 && p * W < m) {  // a panel of padding alone reads nothing
              const Index width = std::min<Index>(W, m - p * W);
              Src* g = gathered.data();
              for (Index t = 0; t < kc; ++t) {
                const Src* row = col[0] + t * frame_step;  // frame t0 + t of the panel's first column
                for (Index c = 0; c < width; ++c) g[c * kc_max + t] = row[c * ld[a]];
              }
              for (Index c = 0; c < width; ++c) col[c] = g + c * kc_max;
            }
            if constexpr (std::is_same<Src, T>::value) {
              if (ks_.pack_same) {
                // Padding columns of the last panel read a block of zeros (shift 0: they pack
                // to zeros, sum 0, never non-zero), so it too takes the vector packer.
                for (int c = 0; c < W; ++c)
                  if (col[c] == nullptr) col[c] = zeros;
                // The packer prefetches the next panel's columns as it goes (see prefetch_ahead).
                const Src* ahead[16];
                const bool prefetch = p + 1 < p1 && frame_step == 1;  // gathered blocks are in cache
                if (prefetch)
                  for (int c = 0; c < W; ++c) {
                    const Index j = (p + 1) * W + c;
                    ahead[c] = j < m ? data[a] + j * ld[a] + t0 : zeros;
                  }
                ks_.pack_same(col, sh, kc, dst, su, nz, prefetch ? ahead : nullptr);
                continue;
              }
            }
            pack_panel<Src, T>(W, col, sh, kc, dst, su, nz);
          }
          barrier.wait();
          products(packed, a, [&](bool tail, const T* rp, const T* cp, double* tile) {
            (tail ? ks_.kernel_tail : ks_.kernel)(rp, cp, ps, kc, tile);
          });
          barrier.wait();
        }
      }
    });
  }

  /// Population covariance of axis a: C(i, j) = (S_ij - u_i u_j / n) / n, both triangles.
  template <typename Scalar>
  void covariance(int a, Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& C) const {
    C.resize(m_, m_);
    advise_huge_pages(C.data(), std::size_t(C.size()) * sizeof(Scalar));
    finalise(a, C, [](Index, Index, double cov) { return Scalar(cov); });
  }

  /// Pearson correlation of axis a with the zero-variance rule (a column whose samples are all
  /// exactly equal correlates 0 with the others, 1 with itself) and clamping to [-1, 1].
  template <typename Scalar>
  void correlation(int a, Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& R) const {
    R.resize(m_, m_);
    advise_huge_pages(R.data(), std::size_t(R.size()) * sizeof(Scalar));
    const double n = double(n_);
    inv_.resize(std::size_t(m_));
    for (Index j = 0; j < m_; ++j) {
      const double v = cov(a, j, j, n);
      inv_[std::size_t(j)] = (!nonzero_[a][std::size_t(j)] || !(v > 0)) ? 0.0 : 1.0 / std::sqrt(v);
    }
    const double* inv = inv_.data();
    finalise(a, R, [inv](Index i, Index j, double cov) {
      // std::clamp's test order, on values (its reference result kept the loop scalar).
      const double r = cov * inv[i] * inv[j];
      return i == j ? Scalar(1) : Scalar(r < -1.0 ? -1.0 : 1.0 < r ? 1.0 : r);
    });
  }

  const unsigned char* nonzero(int a) const { return nonzero_[a].data(); }

 private:
  /// The column tiles of each of `team` threads: [begin[th], begin[th + 1]), contiguous, each
  /// thread's share of the tile store (the work of both the sweep and finalise) about equal.
  std::vector<Index> column_tile_split(int team) const {
    const Index nct = Index(offsets_.size()) - 1;
    std::vector<Index> begin(std::size_t(team) + 1, nct);
    const double total = double(offsets_.back());
    Index c = 0;
    for (int th = 0; th < team; ++th) {
      begin[std::size_t(th)] = c;
      while (c < nct && double(offsets_[std::size_t(c) + 1]) <= total * (th + 1) / team + 0.5) ++c;
    }
    return begin;
  }

  /// Writes both triangles of the m x m column-major `out`: out(i, j) = out(j, i) =
  /// value(i, j, cov_ij) for i <= j, cov_ij = (S_ij - u_i u_j / n) / n.
  ///
  /// Why blocked: the tile store holds S by rows of NC columns, `out` is column-major. Written
  /// entry by entry in either order, one side strides by m: at m = 2048 that is 16 KiB, so the
  /// 16 (or 32) lines in flight all fall into one set of the L1 cache, more than its ways, and
  /// every store missed (the old row-by-row pass plus a 32 x 32 mirror took 35 % of the call
  /// at 2048 x 600, three times the products' share; perf, BM_CorrelationOptimized). Here 8 rows
  /// x NC columns of a tile are evaluated into a small block, then written as NC column
  /// segments of 8 (the upper triangle) and 8 column segments of NC (the lower): whole lines.
  /// Column tiles are shared out over the sweep's team by their size (each entry is computed
  /// by the same expression on any thread, so the output does not depend on the team). Small
  /// matrices stay on the calling thread: starting a team costs more than they do.
  template <typename Mat, typename Value>
  void finalise(int a, Mat& out, Value&& value) const {
    using Scalar = typename Mat::Scalar;
    const Index NC = ks_.NC, m = m_, nct = (m + NC - 1) / NC;
    const double n = double(n_);
    const double* u = sums_[a].data();
    const double* tiles = tiles_.axis(a);
    Scalar* o = out.data();
    constexpr Index max_nc = 32;
    const int team = m >= 512 ? int(std::max<Index>(1, std::min<Index>(threads_, nct))) : 1;
    const std::vector<Index> begin = column_tile_split(team);
    run_team(team, [&](int th) {
      Scalar block[8][max_nc];
      for (Index c = begin[std::size_t(th)]; c < begin[std::size_t(th) + 1]; ++c) {
        const double* tile = tiles + offsets_[std::size_t(c)];
        const Index j0 = c * NC, j1 = std::min(m, j0 + NC);
        for (Index i0 = 0; i0 < j1; i0 += 8) {
          const Index i1 = std::min(i0 + 8, j1);
          for (Index i = i0; i < i1; ++i) {
            // One row of the block, in a loop the compiler vectorises (written with the
            // column tile's own pointers: indexed as block[i - i0][j - j0] against u[j], it
            // could not bound the arrays and stayed scalar, 24 % of the call at 512 x 600
            // float). The same expression per entry, so the same values.
            const double* row = tile + std::size_t(i) * std::size_t(NC);
            const double* uj = u + j0;
            const double ui = u[i];
            Scalar* b = block[i - i0];
            for (Index q = std::max(i, j0) - j0, qe = j1 - j0; q < qe; ++q)
              b[q] = value(i, j0 + q, (row[q] - ui * uj[q] / n) / n);
          }
          for (Index j = std::max(i0, j0); j < j1; ++j) {  // upper: out(i0 .. min(i1, j + 1), j)
            Scalar* col = o + std::size_t(j) * std::size_t(m);
            for (Index i = i0, ie = std::min(i1, j + 1); i < ie; ++i) col[i] = block[i - i0][j - j0];
          }
          for (Index i = i0; i < i1; ++i) {  // lower: out(max(i + 1, j0) .. j1, i)
            Scalar* col = o + std::size_t(i) * std::size_t(m);
            for (Index j = std::max(i + 1, j0); j < j1; ++j) col[j] = block[i - i0][j - j0];
          }
        }
      }
    });
  }

  double cov(int a, Index i, Index j, double n) const {  // i <= j
    const Index c = j / ks_.NC;
    const double s = tiles_.axis(a)[offsets_[std::size_t(c)] + std::size_t(i) * std::size_t(ks_.NC) + std::size_t(j % ks_.NC)];
    return (s - sums_[a][std::size_t(i)] * sums_[a][std::size_t(j)] / n) / n;
  }

  KernelSet<T> ks_;
  Index n_ = 0, m_ = 0;
  int axes_ = 0;
  int threads_ = 1;                       // the sweep's thread count, reused by finalise
  AlignedBuffer<T> packed_;               // panels x KC x W, one axis at a time
  AlignedBuffer<T> zeros_;                // KC zeros, the source of padding columns
  TileStore tiles_;                       // per axis, upper-triangle tiles of S
  std::vector<double> sums_[3];           // u, size = [mp]
  std::vector<unsigned char> nonzero_[3]; // size = [mp]
  std::vector<T> shift_[3];               // s, size = [mp]
  std::vector<std::size_t> offsets_;      // tile store offset of each column tile
  std::vector<Index> rows_;               // rows (multiple of MR) of each column tile
  mutable std::vector<double> inv_;
};

}  // namespace simd
}  // namespace detail
}  // namespace optimark
