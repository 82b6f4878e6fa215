// Independent runs side by side: several worker threads, each with its own OpenMP team.
//
// A state of about 5,000 particles gains only 1.4-1.8x from a second thread (the per-step
// synchronisation, docs/performance.md), while two independent states on one thread each gain
// the full 2x. `paper` therefore runs its four cells (and its alternative readings) as work items
// of for_each_concurrently. Results do not depend on it: every state is identical for any thread
// count, so an item gives the same bits on one thread as on all of them.
#pragma once
#include <functional>
#include <vector>

namespace celldry {

/// How `total_threads` OpenMP threads are shared by `workers` workers: total / workers each, the
/// first (total % workers) one more; at least 1 each. For example 7 threads, 3 workers: 3, 2, 2.
std::vector<int> team_sizes(int workers, int total_threads);

/// Calls work(0) ... work(n_items - 1), up to `jobs` at a time, each on a worker thread with its
/// own OpenMP team; the workers share `total_threads` threads (team_sizes). Items start in
/// increasing order as workers become free. With jobs <= 1 (or one item) the items run in order
/// on the calling thread, with its OpenMP settings unchanged.
///
/// If an item throws, no further item starts; the items already running finish, and the exception
/// of the lowest-numbered failed item is rethrown once all workers have stopped.
void for_each_concurrently(int n_items, int jobs, int total_threads, const std::function<void(int item)>& work);

}  // namespace celldry
