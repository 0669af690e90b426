// How many threads a parallel phase runs on (internal to the library and the command line).
#pragma once

#include <algorithm>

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

}  // namespace rdmesh
