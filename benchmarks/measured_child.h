#pragma once
// Runs one measurement in a forked child process so that its peak memory is its own.
//
// The parent of the side-by-side benchmark never loads a mesh, an oracle or a triangulation:
// every run happens in a child forked from it, which reports its results as one JSON text
// through a pipe. A child's peak resident memory is then that run's alone (plus the few
// MiB of shared libraries the parent had mapped at the fork), read two ways:
//  - VmHWM from /proc/self/status, read by the child the moment meshing ends (before it
//    measures quality, which allocates oracles of its own) — the figure the tables use;
//  - ru_maxrss from wait4() — the child's whole life, measurements included.

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace rdmesh::bench {

/// Peak resident set size of this process so far (VmHWM), bytes; 0 when unknown.
double peak_rss_bytes();
/// CPU time (user + system) of this process so far, all its threads, seconds. On a shared
/// machine a single-threaded run's CPU time is steadier than its wall-clock time.
double process_cpu_seconds();
/// Current resident set size (VmRSS), bytes; 0 when unknown.
double current_rss_bytes();

struct ChildOutcome {
  nlohmann::json result;      ///< what the child reported (empty object on failure)
  bool ok = false;            ///< the child exited 0 and reported valid JSON
  std::string failure;        ///< why not, in words
  bool timed_out = false;     ///< the child was ended at ChildLimits::timeout_s
  double child_maxrss_bytes = 0.0;  ///< ru_maxrss of the child (its whole life)
  double child_cpu_s = 0.0;         ///< user + system CPU time of the child
};

/// Limits of one child run.
struct ChildLimits {
  unsigned timeout_s = 300;  ///< wall-clock seconds, then SIGALRM ends the child
  /// RLIMIT_DATA of the child (heap and private mappings), bytes; 0 = none. An allocation
  /// past it fails (std::bad_alloc), reported as the run's failure.
  double memory_bytes = 0.0;
};

/// Forks; the child runs `work` (which fills the JSON it is given), writes it to a pipe and
/// exits with _exit (no destructors of the parent's objects run twice). An exception in
/// `work` is reported as a failure with its message.
ChildOutcome run_in_child(const std::function<void(nlohmann::json&)>& work,
                          const ChildLimits& limits);

}  // namespace rdmesh::bench
