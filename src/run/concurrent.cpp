#include "run/concurrent.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace celldry {

std::vector<int> team_sizes(int workers, int total_threads) {
  std::vector<int> sizes(static_cast<std::size_t>(std::max(0, workers)));
  for (int k = 0; k < workers; ++k)
    sizes[static_cast<std::size_t>(k)] = std::max(1, total_threads / workers + (k < total_threads % workers ? 1 : 0));
  return sizes;
}

void for_each_concurrently(int n_items, int jobs, int total_threads, const std::function<void(int item)>& work) {
  if (n_items <= 0) return;
  if (jobs <= 1 || n_items == 1) {
    for (int i = 0; i < n_items; ++i) work(i);
    return;
  }
  const int n_workers = std::min(jobs, n_items);
  const std::vector<int> teams = team_sizes(n_workers, total_threads);
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n_items));
  auto worker = [&](int team) {
    omp_set_num_threads(team);  // this thread's own parallel regions
    while (!failed.load()) {
      const int i = next.fetch_add(1);
      if (i >= n_items) break;
      try {
        work(i);
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
        failed.store(true);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n_workers));
  try {
    for (int k = 0; k < n_workers; ++k) pool.emplace_back(worker, teams[static_cast<std::size_t>(k)]);
  } catch (...) {  // no thread could be started: stop the ones that were, then report it
    failed.store(true);
    for (auto& t : pool) t.join();
    throw;
  }
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace celldry
