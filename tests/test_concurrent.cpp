// Work items side by side (run/concurrent.hpp): each runs once, on a team of the asked size, and
// a failure stops the rest and is reported; the threads are shared with nothing left over. A
// TaskPool's items may add items and wait for them, and start by priority, then in order.
#include <gtest/gtest.h>

#include <omp.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "run/concurrent.hpp"

using namespace celldry;

TEST(Concurrent, TheThreadsAreSharedWithTheRemainderToTheFirstWorkers) {
  EXPECT_EQ(team_sizes(3, 7), (std::vector<int>{3, 2, 2}));
  EXPECT_EQ(team_sizes(2, 2), (std::vector<int>{1, 1}));
  EXPECT_EQ(team_sizes(4, 16), (std::vector<int>{4, 4, 4, 4}));
  EXPECT_EQ(team_sizes(3, 2), (std::vector<int>{1, 1, 1}));  // more workers than threads: 1 each
  EXPECT_TRUE(team_sizes(0, 4).empty());
}

TEST(Concurrent, EveryItemRunsOnceOnATeamOfItsWorkersShare) {
  constexpr int n = 12;
  std::vector<std::atomic<int>> runs(n);
  std::vector<int> team(n, 0);
  std::mutex m;
  std::map<std::thread::id, std::set<int>> workers;  // the team sizes each worker ran with
  for_each_concurrently(n, 3, 7, [&](int i) {
    ++runs[i];
    int size = 0;
#pragma omp parallel
    {
#pragma omp single
      size = omp_get_num_threads();
    }
    team[i] = size;
    std::lock_guard<std::mutex> lock(m);
    workers[std::this_thread::get_id()].insert(size);
  });
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(runs[i].load(), 1) << i;
    EXPECT_TRUE(team[i] == 3 || team[i] == 2) << i << ": " << team[i];
  }
  EXPECT_LE(workers.size(), 3u);
  EXPECT_EQ(workers.count(std::this_thread::get_id()), 0u);  // the workers, not the caller
  int threads = 0;
  for (const auto& [id, sizes] : workers) {
    EXPECT_EQ(sizes.size(), 1u);  // a worker keeps its team
    threads += *sizes.begin();
  }
  EXPECT_LE(threads, 7);  // together no more than the threads shared
}

TEST(Concurrent, OneJobRunsTheItemsInOrderOnTheCallingThread) {
  const int before = omp_get_max_threads();
  const auto caller = std::this_thread::get_id();
  std::vector<int> order;
  for_each_concurrently(5, 1, 8, [&](int i) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
    EXPECT_EQ(omp_get_max_threads(), before);  // the caller's settings, untouched
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(Concurrent, AFailureStopsNewItemsAndTheLowestFailedItemIsReported) {
  constexpr int n = 200;
  for (const int jobs : {1, 2}) {
    SCOPED_TRACE(std::to_string(jobs) + " jobs");
    std::atomic<int> started{0};
    try {
      for_each_concurrently(n, jobs, jobs, [&](int i) {
        ++started;
        if (i == 3 || i == 5) throw std::runtime_error("item " + std::to_string(i));
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 3");  // items start in increasing order: item 3 ran, and fails first
    }
    if (jobs == 1) {
      EXPECT_EQ(started.load(), 4);  // in order on the caller: nothing after the failure
    } else {
      // the other worker finishes the item it holds and stops (each item takes 1 ms, so reaching
      // the end would take it about 200 ms)
      EXPECT_GE(started.load(), 4);
      EXPECT_LT(started.load(), n);
    }
  }
}

TEST(Concurrent, NoItemsIsNothingToDo) {
  int calls = 0;
  for_each_concurrently(0, 4, 1, [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

namespace {
/// The order in which items start on a pool of one worker: two "cells" (priority 2), each adding
/// two "states" (priority 1) and waiting for them, and two "alternatives" (priority 0).
std::vector<std::string> start_order_on_one_worker() {
  TaskPool pool(1, 1);
  std::mutex m;
  std::vector<std::string> order;
  const auto started = [&](const std::string& name) {
    std::lock_guard<std::mutex> lock(m);
    order.push_back(name);
  };
  pool.for_each(
      4,
      [&](int i) {
        if (i >= 2) return started("a" + std::to_string(i - 2));
        const std::string cell = "c" + std::to_string(i);
        started(cell);
        pool.for_each(2, [&](int k) { started(cell + "." + std::to_string(k)); }, [](int) { return 1; });
        started(cell + " done");
      },
      [](int i) { return i < 2 ? 2 : 0; });
  return order;
}
}  // namespace

TEST(Concurrent, PoolItemsStartByPriorityThenInOrderAndAWaitingItemRunsOthers) {
  // c0 waits for its states and its worker runs the best waiting item meanwhile: c1, which adds
  // its own; the states then go in the order they were added, before the alternatives
  EXPECT_EQ(start_order_on_one_worker(),
            (std::vector<std::string>{"c0", "c1", "c0.0", "c0.1", "c1.0", "c1.1", "c1 done", "c0 done", "a0", "a1"}));
}

TEST(Concurrent, EveryNestedPoolItemRunsOnceAndItsCallerWaitsForIt) {
  for (const int workers : {1, 2, 3}) {
    SCOPED_TRACE(std::to_string(workers) + " workers");
    TaskPool pool(workers, workers);
    constexpr int n = 6, m = 5;
    std::vector<std::atomic<int>> runs(n * m);
    std::vector<int> finished_before_return(n, 0);
    pool.for_each(n, [&](int i) {
      pool.for_each(m, [&](int k) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        ++runs[i * m + k];
      });
      int done = 0;
      for (int k = 0; k < m; ++k) done += runs[i * m + k].load();
      finished_before_return[i] = done;
    });
    for (int j = 0; j < n * m; ++j) EXPECT_EQ(runs[j].load(), 1) << j;
    for (int i = 0; i < n; ++i) EXPECT_EQ(finished_before_return[i], m) << i;
  }
}

TEST(Concurrent, ANestedFailureStopsItsGroupAndReachesTheOuterCaller) {
  TaskPool pool(1, 1);
  std::vector<int> ran;
  try {
    pool.for_each(3, [&](int i) {
      pool.for_each(
          4,
          [&](int k) {
            ran.push_back(10 * i + k);
            if (i == 1 && k == 1) throw std::runtime_error("state 1." + std::to_string(k));
          },
          [](int) { return 1; });  // before the outer items that wait
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "state 1.1");
  }
  // one worker: item 0's states, then item 1's up to the failed one; item 1's later states do not
  // start, and item 1's failure stops item 2
  EXPECT_EQ(ran, (std::vector<int>{0, 1, 2, 3, 10, 11}));
}
