#include "core/memory.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace celldry {
namespace {

/// The first number in a file (cgroup files hold one value, or "max").
std::optional<double> number_in(const char* path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return std::nullopt;
  try {
    return std::stod(word);
  } catch (...) {
    return std::nullopt;
  }
}

std::optional<double> meminfo_available() {
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream fields(line.substr(13));
    double kib = 0;
    if (fields >> kib) return kib * 1024.0;
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> available_memory_bytes() {
  std::optional<double> best = meminfo_available();
  // cgroup v2, then v1: what the group may still allocate
  const auto limit = number_in("/sys/fs/cgroup/memory.max") ? number_in("/sys/fs/cgroup/memory.max")
                                                             : number_in("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  const auto used = number_in("/sys/fs/cgroup/memory.current") ? number_in("/sys/fs/cgroup/memory.current")
                                                                : number_in("/sys/fs/cgroup/memory/memory.usage_in_bytes");
  // a v1 group without a limit reports a huge number (2^63 rounded to pages)
  if (limit && *limit < 1e18) {
    const double group = std::max(0.0, *limit - used.value_or(0.0));
    best = best ? std::min(*best, group) : group;
  }
  return best;
}

}  // namespace celldry
