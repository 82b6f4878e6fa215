// The force region's barrier (core/team_barrier.hpp): no thread leaves a round before every
// thread has finished it, and the threads that went to sleep waiting for a late one wake up.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "core/team_barrier.hpp"

using namespace celldry;

namespace {
/// `threads` threads run `rounds` rounds: each writes the round into its own slot, waits, checks
/// that every slot holds the round, and waits again before the next round writes. Thread 0 sleeps
/// `late` before arriving in every tenth round, so that the others spin out and sleep. Returns
/// the number of stale slots seen (0 for a correct barrier).
int stale_slots_seen(int threads, int rounds, std::chrono::microseconds late) {
  TeamBarrier barrier;
  std::vector<int> slot(static_cast<std::size_t>(threads), -1);
  std::vector<int> stale(static_cast<std::size_t>(threads), 0);
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t)
    team.emplace_back([&, t] {
      for (int r = 0; r < rounds; ++r) {
        if (t == 0 && late.count() > 0 && r % 10 == 0) std::this_thread::sleep_for(late);
        slot[t] = r;
        barrier.wait(threads);
        for (int u = 0; u < threads; ++u) stale[t] += slot[u] != r;
        barrier.wait(threads);
      }
    });
  for (auto& th : team) th.join();
  int total = 0;
  for (int x : stale) total += x;
  return total;
}
}  // namespace

TEST(TeamBarrier, NoThreadLeavesARoundBeforeAllHaveWritten) {
  EXPECT_EQ(stale_slots_seen(2, 20000, std::chrono::microseconds(0)), 0);
  EXPECT_EQ(stale_slots_seen(3, 5000, std::chrono::microseconds(0)), 0);  // more threads than this VM's cores
}

TEST(TeamBarrier, ThreadsThatFellAsleepWakeForALateThread) {
  // 2 ms is far longer than the spin phase: the early threads sleep, and the late one wakes them
  EXPECT_EQ(stale_slots_seen(3, 200, std::chrono::microseconds(2000)), 0);
}
