#include "run/concurrent.hpp"

#include <omp.h>

#include <algorithm>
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

namespace {
thread_local const TaskPool* t_worker_of = nullptr;  // the pool whose worker this thread is
}  // namespace

TaskPool::TaskPool(int workers, int total_threads) {
  const std::vector<int> teams = team_sizes(std::max(1, workers), total_threads);
  try {
    for (int team : teams)
      threads_.emplace_back([this, team] {
        omp_set_num_threads(team);  // this thread's own parallel regions
        t_worker_of = this;
        std::unique_lock<std::mutex> lock(mutex_);
        for (;;) {
          changed_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
          if (waiting_.empty()) return;  // stopping, nothing left
          run_one(lock);
        }
      });
  } catch (...) {  // a thread could not be started: stop the ones that were, then report it
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    for (auto& t : threads_) t.join();
    throw;
  }
}

TaskPool::~TaskPool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  for (auto& t : threads_) t.join();
}

namespace {
/// Heap order: the item that starts first is the greatest.
template <class Item>
bool starts_later(const Item& a, const Item& b) {
  return a.priority != b.priority ? a.priority < b.priority : a.order > b.order;
}
}  // namespace

void TaskPool::run_one(std::unique_lock<std::mutex>& lock) {
  std::pop_heap(waiting_.begin(), waiting_.end(), starts_later<Item>);
  const Item item = waiting_.back();
  waiting_.pop_back();
  Group& g = *item.group;
  std::exception_ptr error;
  if (!g.failed) {
    lock.unlock();
    try {
      (*g.work)(item.index);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
  }
  if (error) {
    g.errors[static_cast<std::size_t>(item.index)] = error;
    g.failed = true;
  }
  --g.unfinished;
  changed_.notify_all();
}

void TaskPool::for_each(int n, const std::function<void(int)>& work, const std::function<int(int)>& priority) {
  if (n <= 0) return;
  Group g{&work, n, false, std::vector<std::exception_ptr>(static_cast<std::size_t>(n))};
  std::unique_lock<std::mutex> lock(mutex_);
  for (int i = 0; i < n; ++i) {
    waiting_.push_back({priority ? priority(i) : 0, added_++, &g, i});
    std::push_heap(waiting_.begin(), waiting_.end(), starts_later<Item>);
  }
  changed_.notify_all();
  const bool worker = t_worker_of == this;
  while (g.unfinished > 0) {
    if (worker && !waiting_.empty()) {
      run_one(lock);  // any group's item, while this group's run elsewhere
    } else {
      changed_.wait(lock);
    }
  }
  lock.unlock();
  for (const auto& e : g.errors)
    if (e) std::rethrow_exception(e);
}

void for_each_concurrently(int n_items, int jobs, int total_threads, const std::function<void(int item)>& work) {
  if (n_items <= 0) return;
  if (jobs <= 1 || n_items == 1) {
    for (int i = 0; i < n_items; ++i) work(i);
    return;
  }
  TaskPool pool(std::min(jobs, n_items), total_threads);
  pool.for_each(n_items, work);
}

}  // namespace celldry
