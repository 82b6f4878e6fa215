// Independent runs side by side: several worker threads, each with its own OpenMP team.
//
// A state of about 5,000 particles gains only 1.4-1.8x from a second thread (the per-step
// synchronisation, docs/performance.md), while two independent states on one thread each gain
// the full 2x. `paper` therefore runs its four cells (and its alternative readings) as work items
// of for_each_concurrently. Results do not depend on it: every state is identical for any thread
// count, so an item gives the same bits on one thread as on all of them.
#pragma once
#include <functional>

namespace celldry {

/// Calls work(0) ... work(n_items - 1), up to `jobs` at a time, each on a worker thread whose
/// OpenMP parallel regions use `threads_per_job` threads. Items start in increasing order as
/// workers become free. With jobs <= 1 (or one item) the items run in order on the calling thread,
/// with its OpenMP settings unchanged.
///
/// If an item throws, no further item starts; the items already running finish, and the exception
/// of the lowest-numbered failed item is rethrown once all workers have stopped.
void for_each_concurrently(int n_items, int jobs, int threads_per_job, const std::function<void(int item)>& work);

}  // namespace celldry
