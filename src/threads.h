// How many threads a parallel phase runs on (internal to the library and the command line).
#pragma once

#include <algorithm>
#include <utility>

#include <tbb/info.h>
#include <tbb/task_arena.h>

namespace rdmesh {

/// `requested` threads (0: as many as the current task arena allows), but never more than
/// the machine has: more gain nothing (no output depends on the number) and TBB prints a
/// warning of its own when asked for more workers than it has.
inline int capped_threads(int requested) {
  const int wanted = requested > 0 ? requested : tbb::this_task_arena::max_concurrency();
  return std::min(wanted, tbb::info::default_concurrency());
}

/// Runs `f` inside an arena of `threads` threads (0: in the caller's arena, TBB's default)
/// and returns what it returns.
template <class F>
auto in_arena(int threads, F&& f) {
  if (threads <= 0) return f();
  tbb::task_arena arena(capped_threads(threads));
  return arena.execute(std::forward<F>(f));
}

}  // namespace rdmesh
