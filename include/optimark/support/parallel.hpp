// Independent pieces of work on several cores, with results that do not depend on the team:
//
//   std::vector<Layouts> per_fold(folds);
//   optimark::parallel_for(folds, threads, [&](Index b) { per_fold[b] = choose(train[b]); });
//
// Each index runs whole on one thread and writes only its own slot, and every sum over the
// slots is taken afterwards in index order, so the numbers are the same, bit for bit, for any
// thread count (tests/compare/parallel.cpp). Inside a parallel_for (on any of its threads) a nested
// parallel_for runs serially, so that nested loops (the folds of `evaluate --nested`, and inside
// each the inner folds of `optimized`) never multiply the threads, nor the memory that each
// piece of work holds. std::thread, not a pool: the pieces are seconds long, a thread's start
// microseconds.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "../types.hpp"

namespace optimark {

namespace detail {
inline bool& in_parallel() {
  thread_local bool inside = false;
  return inside;
}
}  // namespace detail

/// body(i) for every i in [0, count), on min(threads, count) threads (the caller's among them;
/// serially for threads <= 1 or inside another parallel_for). The indices are handed out in
/// increasing order as threads come free. When bodies throw, the exception of the lowest index
/// is rethrown after every thread has finished (the serial loop's would have been the same).
template <typename Body>
void parallel_for(Index count, int threads, Body&& body) {
  if (count <= 0) return;
  const Index team = std::min<Index>(count, Index(std::max(1, threads)));
  if (team <= 1 || detail::in_parallel()) {
    for (Index i = 0; i < count; ++i) body(i);
    return;
  }
  Eigen::initParallel();  // Eigen's cache-size statics, set before the threads read them
  std::atomic<Index> next{0};
  std::vector<std::exception_ptr> failed(static_cast<std::size_t>(count));
  const auto work = [&] {
    detail::in_parallel() = true;
    for (Index i; (i = next.fetch_add(1)) < count;) {
      try {
        body(i);
      } catch (...) {
        failed[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
    detail::in_parallel() = false;
  };
  std::vector<std::thread> others;
  others.reserve(static_cast<std::size_t>(team - 1));
  for (Index t = 1; t < team; ++t) others.emplace_back(work);
  work();
  for (std::thread& t : others) t.join();
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace optimark
