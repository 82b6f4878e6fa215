// The force region's barrier (core/team_barrier.hpp): no thread leaves a round before every
// thread has finished it, and the threads that went to sleep waiting for a late one wake up.
// Team's blocks cover the items once, in rank order, and a sum carried through in_rank_order has
// the bits of one serial loop for any team size.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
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

TEST(Team, BlocksCoverTheItemsOnceInRankOrder) {
  TeamBarrier barrier;
  for (int size : {1, 2, 3, 7})
    for (int n : {0, 1, 2, 6, 7, 100, 2067}) {
      int next = 0;
      for (int rank = 0; rank < size; ++rank) {
        const auto [lo, hi] = Team{barrier, size, rank}.block(n);
        EXPECT_EQ(lo, next) << "n " << n << ", team of " << size << ", rank " << rank;
        EXPECT_GE(hi - lo, n / size);
        EXPECT_LE(hi - lo, n / size + 1);
        next = hi;
      }
      EXPECT_EQ(next, n) << "n " << n << ", team of " << size;
    }
}

TEST(Team, ASumCarriedInRankOrderHasTheBitsOfOneSerialLoop) {
  // terms of very different sizes, so that any other order of the additions rounds differently
  std::vector<double> x(1000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::ldexp(1.0 + 0.37 * static_cast<double>(i % 13), static_cast<int>((i * 7) % 61) - 30);
  double serial = 0;
  for (double v : x) serial += v;
  for (int size : {1, 2, 3, 4}) {
    TeamBarrier barrier;
    double carried = 0;
    std::vector<int> turns;
    std::vector<std::thread> team;
    for (int rank = 0; rank < size; ++rank)
      team.emplace_back([&, rank] {
        const Team me{barrier, size, rank};
        me.in_rank_order(static_cast<int>(x.size()), [&](int lo, int hi) {
          double a = me.rank == 0 ? 0.0 : carried;
          for (int i = lo; i < hi; ++i) a += x[static_cast<std::size_t>(i)];
          carried = a;
          turns.push_back(me.rank);
        });
      });
    for (auto& th : team) th.join();
    EXPECT_EQ(carried, serial) << "team of " << size;
    std::vector<int> in_order(static_cast<std::size_t>(size));
    for (int r = 0; r < size; ++r) in_order[static_cast<std::size_t>(r)] = r;
    EXPECT_EQ(turns, in_order) << "team of " << size;
  }
}
