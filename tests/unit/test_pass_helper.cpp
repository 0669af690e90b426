// The helper thread for short parallel passes (src/pass_helper.h): every item of every pass
// runs exactly once, the pass is over when run() returns, and the helper wakes up after
// sleeping between passes.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "pass_helper.h"

namespace rdmesh {
namespace {

// Many passes of random sizes and chunks back to back (the helper never sleeps): each item
// is run once, by the time run() returns, with results the caller then reads.
TEST(PassHelper, EveryItemOnceBackToBack) {
  PassHelper helper;
  std::mt19937_64 rng(7);
  std::vector<std::atomic<int>> runs(300);
  std::vector<std::uint64_t> out(300);
  for (int pass = 0; pass < 20000; ++pass) {
    const std::size_t n = rng() % runs.size();
    const std::size_t chunk = 1 + rng() % 8;
    for (std::size_t k = 0; k < n; ++k) runs[k].store(0, std::memory_order_relaxed);
    auto f = [&](std::size_t k) {
      runs[k].fetch_add(1, std::memory_order_relaxed);
      out[k] = static_cast<std::uint64_t>(pass) * 1000 + k;
    };
    helper.run(n, chunk, f);
    for (std::size_t k = 0; k < n; ++k) {
      ASSERT_EQ(runs[k].load(), 1) << "pass " << pass << " item " << k;
      ASSERT_EQ(out[k], static_cast<std::uint64_t>(pass) * 1000 + k);
    }
  }
}

// The helper does take items (not only the caller), and still answers after sleeping: passes
// far apart in time (each gap longer than its spinning) complete, with items on both threads.
TEST(PassHelper, BothThreadsWorkAndTheHelperWakesUp) {
  PassHelper helper;
  std::set<std::thread::id> seen;
  bool helper_seen = false;
  for (int pass = 0; pass < 40; ++pass) {
    if (pass % 4 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::vector<std::thread::id> who(64);
    std::atomic<int> count{0};
    auto f = [&](std::size_t k) {
      // Slow enough items that the helper, once awake, gets some of them.
      const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(50);
      while (std::chrono::steady_clock::now() < until) {
      }
      who[k] = std::this_thread::get_id();
      count.fetch_add(1, std::memory_order_relaxed);
    };
    helper.run(who.size(), 1, f);
    ASSERT_EQ(count.load(), 64);
    for (const auto& id : who) {
      seen.insert(id);
      helper_seen = helper_seen || id != std::this_thread::get_id();
    }
  }
  EXPECT_TRUE(helper_seen);
  EXPECT_EQ(seen.size(), 2u);
}

// Empty passes, and a helper destroyed right after construction or while asleep.
TEST(PassHelper, EmptyPassesAndShutdown) {
  { PassHelper helper; }
  {
    PassHelper helper;
    int calls = 0;
    auto f = [&](std::size_t) { ++calls; };
    helper.run(0, 4, f);
    EXPECT_EQ(calls, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// An item that throws, on whichever thread runs it: run() waits for the whole pass, then
// rethrows; the helper goes on serving later passes.
TEST(PassHelper, ExceptionsReachTheCaller) {
  PassHelper helper;
  for (int pass = 0; pass < 200; ++pass) {
    std::atomic<int> count{0};
    auto f = [&](std::size_t k) {
      count.fetch_add(1, std::memory_order_relaxed);
      if (k % 7 == 3) throw std::runtime_error("item " + std::to_string(k));
    };
    EXPECT_THROW(helper.run(40, 1, f), std::runtime_error);
    EXPECT_EQ(count.load(), 40);
  }
  int calls = 0;
  auto g = [&](std::size_t) { ++calls; };
  helper.run(1, 1, g);
  EXPECT_EQ(calls, 1);
}

// The choice follows the measured cost per item: a simulated clock advances by each pass's
// items times the cost of the mode the pass was given; in the long run the cheaper mode
// gets all but the probes, whichever it is, and the choice follows when costs swap.
TEST(HelperChoice, PicksTheCheaperModeAndFollowsChanges) {
  for (const bool helper_cheaper : {false, true}) {
    HelperChoice choice;
    double now = 0.0;
    std::size_t helper_passes = 0;
    const int cycle = 2 * HelperChoice::kProbe + HelperChoice::kRun;
    const int passes = 20 * cycle;
    for (int pass = 0; pass < passes; ++pass) {
      // The costs swap halfway through.
      const bool cheaper = pass < passes / 2 ? helper_cheaper : !helper_cheaper;
      const std::size_t items = 20 + pass % 40;
      const bool helper = choice.next(items, now);
      if (pass >= passes / 2 - 10 * cycle && pass < passes / 2) helper_passes += helper;
      now += static_cast<double>(items) * ((helper == cheaper) ? 1e-6 : 1.5e-6);
    }
    // Over the ten cycles before the swap: the probes (a kProbe per cycle with the helper)
    // and, when the helper is cheaper, every run pass too.
    const std::size_t probes = 10 * HelperChoice::kProbe;
    if (helper_cheaper)
      EXPECT_GE(helper_passes, probes + 9 * HelperChoice::kRun);
    else
      EXPECT_LE(helper_passes, probes + HelperChoice::kRun);
    // After the swap the other mode wins.
    HelperChoice again = choice;
    std::size_t later = 0;
    for (int pass = 0; pass < 5 * cycle; ++pass) {
      const bool cheaper = !helper_cheaper;
      const bool helper = again.next(30, now);
      later += helper;
      now += 30 * ((helper == cheaper) ? 1e-6 : 1.5e-6);
    }
    if (helper_cheaper)
      EXPECT_LE(later, 5 * HelperChoice::kProbe + HelperChoice::kRun);
    else
      EXPECT_GE(later, 5 * HelperChoice::kProbe + 4 * HelperChoice::kRun);
  }
}

}  // namespace
}  // namespace rdmesh
