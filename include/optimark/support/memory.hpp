// Memory refused cleanly: before an allocation that grows faster than the capture (frames x
// markers), estimate it and refuse it with a stable id when it cannot fit, instead of letting
// std::bad_alloc (or the kernel's OOM killer) end the run half-way.
//
//   optimark::require_memory(bytes, "greedy's per-block Gram matrices [3M, 3M]",
//                            "use fewer markers or another method");
//
// "Available" is the smaller of the memory the system reports free for new allocations
// (/proc/meminfo MemAvailable) and, under an address-space limit (ulimit -v, RLIMIT_AS), what
// the limit leaves above the process's current size. Where neither is known (not Linux), every
// request is allowed. The estimate is checked against what a request would need on top of what
// the process holds now; it is a guard against the impossible (10 GB on a 16 GB limit), not an
// allocator: requests within a few percent of the limit may still fail later, and then the CLI
// reports the std::bad_alloc with the same id (apps/optimark.cpp).
#pragma once

#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "../errors.hpp"

#if defined(__linux__)
#include <sys/resource.h>
#include <unistd.h>
#endif

namespace optimark {

/// Bytes a new allocation may take now (see the top of this header);
/// std::numeric_limits<std::uint64_t>::max() when unknown.
inline std::uint64_t available_memory_bytes() {
  std::uint64_t avail = std::numeric_limits<std::uint64_t>::max();
#if defined(__linux__)
  if (std::FILE* f = std::fopen("/proc/meminfo", "r")) {
    char key[64];
    unsigned long long kb = 0;
    while (std::fscanf(f, "%63s %llu kB\n", key, &kb) == 2)
      if (std::string(key) == "MemAvailable:") {
        avail = std::uint64_t(kb) * 1024u;
        break;
      }
    std::fclose(f);
  }
  struct rlimit lim {};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    std::uint64_t used = 0;
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
      unsigned long long pages = 0;
      if (std::fscanf(f, "%llu", &pages) == 1) used = std::uint64_t(pages) * std::uint64_t(sysconf(_SC_PAGESIZE));
      std::fclose(f);
    }
    const std::uint64_t cap = std::uint64_t(lim.rlim_cur);
    const std::uint64_t left = cap > used ? cap - used : 0;
    if (left < avail) avail = left;
  }
#endif
  return avail;
}

/// "10.2 GB", "57.2 MB": a size for a message.
inline std::string format_bytes(double bytes) {
  char buf[32];
  if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", bytes / 1e9);
  else std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
  return buf;
}

/// Throws invalid_input "memory.too_large" naming `what` (the allocation), its size, the memory
/// available and `advice` (what to change) when `bytes` exceeds available_memory_bytes().
inline void require_memory(double bytes, const std::string& what, const std::string& advice) {
  const std::uint64_t avail = available_memory_bytes();
  if (bytes <= double(avail)) return;
  throw invalid_input("memory.too_large", what + " needs " + format_bytes(bytes) + ", but " + format_bytes(double(avail)) +
                                              " is available; " + advice);
}

}  // namespace optimark
