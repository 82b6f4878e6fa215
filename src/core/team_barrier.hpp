// A barrier for the threads of one OpenMP parallel region that spins before it sleeps.
//
// Why not `#pragma omp barrier`: libgomp ends every barrier, and every `omp for` without `nowait`,
// with a futex wake system call, even when no thread sleeps and even in a team of one. On the
// project's 2-core VM a system call costs about 1 us, so a step with a dozen barriers lost
// 10-20 us (docs/performance.md). This barrier makes no system call unless a thread has waited
// so long that it went to sleep.
#pragma once
#include <atomic>

#include <omp.h>

namespace celldry {

class TeamBarrier {
 public:
  /// Blocks until `team_size` threads (every thread of the team, each passing the same size)
  /// have called wait. Everything a thread wrote before its call is visible to every thread after
  /// theirs (release/acquire). A team of one returns at once.
  void wait(int team_size) {
    if (team_size <= 1) return;
    const unsigned generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == team_size) {
      arrived_.store(0, std::memory_order_relaxed);  // ordered before the release below
      generation_.fetch_add(1, std::memory_order_seq_cst);
      if (sleepers_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();
      return;
    }
    for (int spin = 0; spin < kSpins; ++spin) {
      if (generation_.load(std::memory_order_acquire) != generation) return;
      pause();
    }
    // waited long (the other threads are descheduled, or the work is uneven): sleep; the last
    // thread to arrive wakes the sleepers
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    while (generation_.load(std::memory_order_seq_cst) == generation) generation_.wait(generation, std::memory_order_acquire);
    sleepers_.fetch_sub(1, std::memory_order_relaxed);
  }

 private:
  // about 20-50 us of spinning (a pause is some 10-100 cycles), longer than a step's phases differ
  // between threads, much shorter than a scheduler's time slice
  static constexpr int kSpins = 2000;
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
  std::atomic<int> sleepers_{0};
};

/// One thread's view of its parallel region's team: the barrier the threads share, the team
/// size and the thread's rank (omp_get_num_threads(), omp_get_thread_num()).
struct Team {
  TeamBarrier& barrier;
  int size, rank;
  void sync() const { barrier.wait(size); }
  /// The calling thread's view, inside a parallel region whose threads share `barrier`.
  static Team current(TeamBarrier& barrier) { return {barrier, omp_get_num_threads(), omp_get_thread_num()}; }
};

}  // namespace celldry
