// A barrier for the threads of one OpenMP parallel region that spins before it sleeps.
//
// Why not `#pragma omp barrier`: libgomp ends every barrier, and every `omp for` without `nowait`,
// with a futex wake system call, even when no thread sleeps and even in a team of one, and a
// step has a dozen barriers (their measured cost is in docs/performance.md). This barrier makes no
// system call unless a thread has waited so long that it went to sleep.
#pragma once
#include <algorithm>
#include <atomic>
#include <utility>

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
    const int limit = spins_.load(std::memory_order_relaxed);
    for (int spin = 0; spin < limit; ++spin) {
      if (generation_.load(std::memory_order_acquire) != generation) {
        if (limit < kMaxSpins) spins_.store(std::min(kMaxSpins, 2 * limit), std::memory_order_relaxed);
        return;
      }
      pause();
    }
    // waited long (the other threads are descheduled, or the work is uneven): sleep; the last
    // thread to arrive wakes the sleepers. Spin half as long next time.
    spins_.store(std::max(kMinSpins, limit / 2), std::memory_order_relaxed);
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    while (generation_.load(std::memory_order_seq_cst) == generation) generation_.wait(generation, std::memory_order_acquire);
    sleepers_.fetch_sub(1, std::memory_order_relaxed);
  }

 private:
  // How long a waiting thread spins before it sleeps, adapted to how the waits end. On an idle
  // machine the waits end while spinning (kMaxSpins covers how much a step's phases differ between
  // threads, much shorter than a scheduler's time slice), and spinning keeps the system calls
  // away. When a team-mate is descheduled (more threads than CPUs, or another job on the
  // machine) the waits outlast any spin, and a long spin would burn the time slice that thread
  // needs: each wait that ends in sleep halves the spin, down to kMinSpins, and each that ends
  // while spinning lengthens it again (docs/performance.md, "Under load").
  static constexpr int kMaxSpins = 2000, kMinSpins = 100;
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
  std::atomic<int> sleepers_{0};
  alignas(64) std::atomic<int> spins_{kMaxSpins};  // read by every wait, written rarely
};

/// One thread's view of its parallel region's team: the barrier the threads share, the team
/// size and the thread's rank (omp_get_num_threads(), omp_get_thread_num()).
struct Team {
  TeamBarrier& barrier;
  int size, rank;
  void sync() const { barrier.wait(size); }
  /// This thread's block [first, second) of n items: `size` contiguous blocks in rank order, the
  /// first n % size of them one item longer.
  std::pair<int, int> block(int n) const {
    const int q = n / size, extra = n % size;
    const int lo = rank * q + std::min(rank, extra);
    return {lo, lo + q + (rank < extra ? 1 : 0)};
  }
  /// Runs body(lo, hi) on each thread's block(n), one thread after another in rank order, with a
  /// sync after each turn (so every thread has passed the last one on return). A sum carried
  /// from turn to turn through shared variables adds its items in index order, the bits of one
  /// serial loop for any team size, while each thread reads only its own block: no thread reads
  /// the lines another just wrote, as one thread summing everything would.
  template <class Body>
  void in_rank_order(int n, Body&& body) const {
    const auto [lo, hi] = block(n);
    for (int turn = 0; turn < size; ++turn) {
      if (turn == rank) body(lo, hi);
      sync();
    }
  }
  /// The calling thread's view, inside a parallel region whose threads share `barrier`.
  static Team current(TeamBarrier& barrier) { return {barrier, omp_get_num_threads(), omp_get_thread_num()}; }
};

}  // namespace celldry
