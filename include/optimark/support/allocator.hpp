// The C allocator's settings for dense captures: large temporaries kept and reused instead of
// mapped and page-faulted anew.
//
//   int main() { optimark::tune_allocator(); ... }   // before any thread starts
//
// Why: the frame-space methods make temporaries of the capture's size, [N, 3M] (57 MB at
// 35,709 markers x 67 frames), thousands of times. glibc maps every allocation above its mmap
// threshold (at most 32 MiB by its dynamic rule) and unmaps it on free, so each one is
// page-faulted and zeroed by the kernel again: in `evaluate --nested` at 35,709 x 67, the
// kernel's page-fault path and memset took about a quarter of the samples (perf). Raising the
// mmap threshold keeps such blocks in the heap, raising the trim threshold keeps the heap from
// being given back after each one, and one arena (M_ARENA_MAX) lets the threads share that heap
// instead of each holding its own 64 MiB heaps, which cannot hold a 57 MB block and map it
// anyway. Measured (README, "Dense captures"): `evaluate --nested --methods farthest,qr,variance` at
// 35,709 x 67, 22.4 s -> 13.3 s and 0.98 -> 0.93 GB peak RSS. The arithmetic is unchanged: the
// layouts and numbers are the same, byte for byte (tests/cli: the evaluate JSON with and
// without it).
//
// What it costs: memory freed after a peak stays with the process until it ends, which a
// command-line run does not notice and a long-lived process may (a Dask worker:
// python/archive_module.cpp). A setting made by the user (MALLOC_MMAP_THRESHOLD_,
// MALLOC_TRIM_THRESHOLD_, MALLOC_ARENA_MAX, MALLOC_TOP_PAD_ or a glibc.malloc tunable in
// GLIBC_TUNABLES) is left as it is: MALLOC_TOP_PAD_=131072, glibc's own default, keeps glibc's
// defaults. Elsewhere than glibc nothing is changed.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace optimark {

struct AllocatorSettings {
  /// Allocations at least this large are mapped on their own (glibc M_MMAP_THRESHOLD).
  /// default = 256 MiB.
  std::size_t mmap_threshold = std::size_t(256) << 20;
  /// Free memory at the top of the heap above this is given back (M_TRIM_THRESHOLD).
  /// default = 512 MiB.
  std::size_t trim_threshold = std::size_t(512) << 20;
  /// At most this many arenas (M_ARENA_MAX); 0 leaves glibc's (8 per core). default = 1.
  int arenas = 1;
};

/// Whether the environment already sets the allocator (see the top).
inline bool allocator_set_by_user() {
  for (const char* v : {"MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_ARENA_MAX", "MALLOC_TOP_PAD_"})
    if (std::getenv(v) != nullptr) return true;
  const char* t = std::getenv("GLIBC_TUNABLES");
  return t != nullptr && std::strstr(t, "glibc.malloc.") != nullptr;
}

/// Applies `s` to glibc's allocator whatever the environment says; returns whether glibc took
/// every setting (false elsewhere than glibc). tune_allocator() is what a program calls.
inline bool apply_allocator_settings(const AllocatorSettings& s) {
#if defined(__GLIBC__)
  bool ok = mallopt(M_MMAP_THRESHOLD, int(s.mmap_threshold)) == 1;
  ok = mallopt(M_TRIM_THRESHOLD, int(s.trim_threshold)) == 1 && ok;
  if (s.arenas > 0) ok = mallopt(M_ARENA_MAX, s.arenas) == 1 && ok;
  return ok;
#else
  (void)s;
  return false;
#endif
}

/// Applies `s` unless the user set the allocator (see the top); call it before the process
/// starts a thread. Returns whether it changed anything.
inline bool tune_allocator(const AllocatorSettings& s = {}) {
  return !allocator_set_by_user() && apply_allocator_settings(s);
}

}  // namespace optimark
