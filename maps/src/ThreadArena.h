#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstddef>

#include <utility>

namespace rangemap::detail {

/// Runs `work` (which may use TBB's parallel algorithms) on `threads` threads; 0 or fewer: as many
/// as the caller's arena has. A map called from inside a caller's arena of the same size (the
/// batch pipeline's) works in that arena: a nested arena of its own would have to wait for the
/// caller's workers to leave theirs, which they do only between tasks (map-build's threads
/// spent the difference spinning in sched_yield).
template <class Work>
decltype(auto) inThreadArena(int threads, Work&& work) {
  if (threads <= 0 || threads == tbb::this_task_arena::max_concurrency()) return std::forward<Work>(work)();
  tbb::task_arena arena(threads);
  return arena.execute(std::forward<Work>(work));
}

/// How many threads `threads` stands for (as inThreadArena takes it).
inline int workerCount(int threads) { return threads > 0 ? threads : tbb::this_task_arena::max_concurrency(); }

/// tbb::parallel_for over [0, n) in chunks of `grain`, on `threads` threads (as inThreadArena).
template <class Body>
void parallelFor(int threads, std::size_t n, std::size_t grain, Body&& body) {
  inThreadArena(threads, [&] { tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), body); });
}

}  // namespace rangemap::detail
