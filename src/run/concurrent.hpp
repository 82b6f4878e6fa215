// Independent runs side by side: several worker threads, each with its own OpenMP team.
//
// A state of a few thousand particles gains less from a second thread (the per-step
// synchronisation) than two independent states gain from a thread each (docs/performance.md).
// `paper` therefore runs every state of its four cells (and its alternative readings)
// as work items of one TaskPool, and `series --jobs` its dried states with for_each_concurrently.
// Results do not depend on it: every state is identical for any thread count, so an item gives the
// same bits on one thread as on all of them.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace celldry {

/// How `total_threads` OpenMP threads are shared by `workers` workers: total / workers each, the
/// first (total % workers) one more; at least 1 each. For example 7 threads, 3 workers: 3, 2, 2.
std::vector<int> team_sizes(int workers, int total_threads);

/// A fixed set of worker threads, each with its own OpenMP team (team_sizes), that runs groups of
/// work items. A work item may itself call for_each on the same pool and wait for its own items
/// (paper: a cell's fresh state, then its dried states); while it waits, its worker runs waiting
/// items of any group, so no worker idles while items wait. Waiting items start highest priority
/// first, and in the order they were added within one priority.
class TaskPool {
 public:
  /// `workers` threads (at least 1) sharing `total_threads` OpenMP threads.
  TaskPool(int workers, int total_threads);
  ~TaskPool();  // stops the workers; no for_each may still be running
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  /// Runs work(0) ... work(n - 1) on the workers, item i with priority(i) (0 without a
  /// function), and returns when all have finished. Called from a thread outside the pool, that
  /// thread only waits. If an item throws, no further item of this call starts; the items already
  /// running finish, and the exception of the lowest-numbered failed item is rethrown.
  void for_each(int n, const std::function<void(int item)>& work, const std::function<int(int item)>& priority = {});

 private:
  struct Group {
    const std::function<void(int)>* work;
    int unfinished;
    bool failed = false;
    std::vector<std::exception_ptr> errors;
  };
  struct Item {
    int priority;
    std::uint64_t order;  // when it was added
    Group* group;
    int index;
  };
  /// Takes the first waiting item and runs it with the lock released; `lock` holds mutex_.
  void run_one(std::unique_lock<std::mutex>& lock);
  std::mutex mutex_;
  std::condition_variable changed_;  // an item was added or finished, or the pool stops
  std::vector<Item> waiting_;        // a heap: the first item to start on top
  std::uint64_t added_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

/// Calls work(0) ... work(n_items - 1), up to `jobs` at a time, each on a worker thread with its
/// own OpenMP team; the workers share `total_threads` threads (team_sizes). Items start in
/// increasing order as workers become free. With jobs <= 1 (or one item) the items run in order
/// on the calling thread, with its OpenMP settings unchanged.
///
/// If an item throws, no further item starts; the items already running finish, and the exception
/// of the lowest-numbered failed item is rethrown once all workers have stopped.
void for_each_concurrently(int n_items, int jobs, int total_threads, const std::function<void(int item)>& work);

}  // namespace celldry
