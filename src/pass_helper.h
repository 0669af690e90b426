// A second thread for short parallel passes (internal to the engine; the refiner examines the
// new facets of each insertion with it).
//
// The refinement loop makes one pass every few tens of microseconds, over a few dozen facets
// of a fraction of a microsecond each. A TBB parallel_for in a task arena costs about what it
// saves at that size (measured: knot1 at 0.5%, two threads, passes from 32 facets up: user CPU
// +50%, wall time unchanged), so these passes use one helper thread that waits for them by
// spinning, and sleeps once none has come for a while (kSpinLimit).
//
// Protocol. One 64-bit atomic word holds the pass number, the item count and the next item
// to claim. Both threads claim chunks of items by compare-and-swap on that word, so a claim
// is valid for the pass it names and no other; the caller then waits until every item is
// done. A thread that has claimed an item of a pass keeps that pass open until it has run the
// item, so the pass's function is not replaced under it.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

namespace rdmesh {

// Whether the short passes go to the helper, from measurements. The helper pays off only
// when the two cores share a cache: each pass moves the triangulation's freshly written
// cells to the other core and the results back. On this project's 2-vCPU virtual machine
// the same binary measured -6% wall time with the helper one hour (knot1 at 0.5%, two
// threads) and +26% the next, as the host placed the virtual CPUs differently; a spinning
// process on the other core did not slow a one-thread run, so it is the transfers. So the
// refiner alternates: kProbe passes alone, kProbe with the helper, then kRun passes in the
// mode that took less time per item (counting everything between passes, not only the
// passes: the transfers also slow what the caller does next). The choice changes only who
// computes what, never the results.
class HelperChoice {
 public:
  static constexpr int kProbe = 64;
  static constexpr int kRun = 1024;

  /// Called before each pass of `items` items at time `now` (seconds, any origin): whether
  /// this pass uses the helper.
  bool next(std::size_t items, double now) {
    if (left_ == 0) {
      const double per_item = items_ > 0 ? (now - start_) / static_cast<double>(items_) : 0.0;
      switch (phase_) {
        case Phase::ProbeAlone:
          alone_cost_ = per_item;
          phase_ = Phase::ProbeHelper;
          left_ = kProbe;
          break;
        case Phase::ProbeHelper:
          use_helper_ = per_item < alone_cost_;
          phase_ = Phase::Run;
          left_ = kRun;
          break;
        case Phase::Run:
          phase_ = Phase::ProbeAlone;
          left_ = kProbe;
          break;
      }
      start_ = now;
      items_ = 0;
    }
    --left_;
    items_ += items;
    return phase_ == Phase::ProbeHelper || (phase_ == Phase::Run && use_helper_);
  }

 private:
  enum class Phase { ProbeAlone, ProbeHelper, Run };
  Phase phase_ = Phase::Run;  // over: the first call starts a probe
  int left_ = 0;
  std::size_t items_ = 0;
  double start_ = 0.0;
  double alone_cost_ = 0.0;
  bool use_helper_ = false;
};

class PassHelper {
 public:
  /// Largest number of items in one pass (larger passes belong to TBB).
  static constexpr std::size_t kMaxItems = (std::size_t{1} << 20) - 1;

  PassHelper() : thread_([this] { loop(); }) {}
  PassHelper(const PassHelper&) = delete;
  PassHelper& operator=(const PassHelper&) = delete;
  ~PassHelper() {
    stop_.store(true, std::memory_order_seq_cst);
    state_.store(pack(next_pass(), 0, 0), std::memory_order_seq_cst);
    state_.notify_one();
    thread_.join();
  }

  /// f(0), ..., f(n − 1), on this thread and the helper, `chunk` items per claim; returns
  /// when all have run. f must not depend on the order. \pre n ≤ kMaxItems, chunk ≥ 1.
  template <class F>
  void run(std::size_t n, std::size_t chunk, F& f) {
    call_ = [](void* context, std::size_t begin, std::size_t end) {
      F& g = *static_cast<F*>(context);
      for (std::size_t k = begin; k < end; ++k) g(k);
    };
    context_ = &f;
    chunk_.store(std::max<std::size_t>(chunk, 1), std::memory_order_relaxed);
    done_.store(0, std::memory_order_relaxed);
    const std::uint64_t s = pack(next_pass(), n, 0);
    state_.store(s, std::memory_order_seq_cst);
    if (sleeping_.load(std::memory_order_seq_cst)) state_.notify_one();
    work(s);
    while (done_.load(std::memory_order_acquire) < n) pause();
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  static constexpr int kCountBits = 20;
  static constexpr std::uint64_t kCountMask = (std::uint64_t{1} << kCountBits) - 1;
  static constexpr std::uint64_t kPassMask = (std::uint64_t{1} << (64 - 2 * kCountBits)) - 1;
  // Spins (each a pause instruction, some tens of nanoseconds) before the helper sleeps:
  // about a tenth of a millisecond.
  static constexpr int kSpinLimit = 4096;

  static std::uint64_t pack(std::uint64_t pass, std::uint64_t n, std::uint64_t next) {
    return pass << (2 * kCountBits) | n << kCountBits | next;
  }
  static std::uint64_t pass_of(std::uint64_t s) { return s >> (2 * kCountBits); }

  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#else
    std::this_thread::yield();
#endif
  }

  // Pass numbers run 1, 2, ..., wrap around and skip 0 (the helper's "none seen yet").
  std::uint64_t next_pass() {
    pass_ = (pass_ + 1) & kPassMask;
    if (pass_ == 0) pass_ = 1;
    return pass_;
  }

  // Claims the next chunk of the pass whose word was last seen as `s`: true with
  // [begin, end) when there was one, false when that pass has no item left (or is over).
  bool claim(std::uint64_t& s, std::size_t& begin, std::size_t& end) {
    for (;;) {
      const std::uint64_t n = (s >> kCountBits) & kCountMask;
      const std::uint64_t next = s & kCountMask;
      if (next >= n) return false;
      const std::uint64_t to = std::min<std::uint64_t>(n, next + chunk_.load(std::memory_order_relaxed));
      if (state_.compare_exchange_weak(s, (s & ~kCountMask) | to, std::memory_order_acq_rel,
                                       std::memory_order_acquire)) {
        begin = next;
        end = to;
        return true;
      }
      // s now holds the word's current value: the same pass with fewer items left, or a
      // later pass (whose items this thread may then claim, with the function it names).
    }
  }

  // An exception thrown by an item (on either thread) skips the rest of its chunk, which
  // still counts as done: the pass completes, so the caller's function outlives every use,
  // and run() then rethrows the first exception.
  void work(std::uint64_t s) {
    std::size_t begin = 0, end = 0;
    while (claim(s, begin, end)) {
      try {
        call_(context_, begin, end);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
      }
      done_.fetch_add(end - begin, std::memory_order_release);
    }
  }

  void loop() {
    std::uint64_t seen = 0;
    int spins = 0;
    for (;;) {
      const std::uint64_t s = state_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_relaxed)) return;
      if (pass_of(s) == seen) {
        if (++spins < kSpinLimit) {
          pause();
          continue;
        }
        sleeping_.store(true, std::memory_order_seq_cst);
        if (!stop_.load(std::memory_order_seq_cst)) state_.wait(s, std::memory_order_seq_cst);
        sleeping_.store(false, std::memory_order_relaxed);
        spins = 0;
        continue;
      }
      seen = pass_of(s);
      spins = 0;
      work(s);
    }
  }

  std::atomic<std::uint64_t> state_{0};  // pass << 40 | items << 20 | next item
  std::atomic<std::size_t> chunk_{1};
  std::atomic<std::size_t> done_{0};
  std::atomic<bool> sleeping_{false};
  std::atomic<bool> stop_{false};
  void (*call_)(void*, std::size_t, std::size_t) = nullptr;  // set before the pass's word
  void* context_ = nullptr;
  std::mutex error_mutex_;
  std::exception_ptr error_;  // the pass's first exception; read by the caller once done
  std::uint64_t pass_ = 0;  // the caller's
  std::thread thread_;      // last: starts once the rest is initialised
};

}  // namespace rdmesh
