#include "core/cpus.hpp"

#include <sched.h>

#include <fmt/format.h>

#include <thread>

namespace celldry {

int usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

std::string oversubscription_warning(int threads) {
  const int cpus = usable_cpus();
  if (threads <= cpus) return "";
  return fmt::format(
      "{} threads on the {} CPU{} this process may use: every step waits for descheduled threads, so the run is "
      "several times slower than with {} (the results are the same for any thread count); set --threads or "
      "OMP_NUM_THREADS to at most {}",
      threads, cpus, cpus == 1 ? "" : "s", cpus, cpus);
}

}  // namespace celldry
