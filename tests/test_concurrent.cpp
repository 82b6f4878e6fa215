// Work items side by side (run/concurrent.hpp): each runs once, on a team of the asked size, and
// a failure stops the rest and is reported; the threads are shared with nothing left over.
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
