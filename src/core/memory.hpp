// How much memory this process may still use, for refusing runs that cannot fit.
#pragma once
#include <optional>

namespace celldry {

/// Bytes this process can allocate before the machine (or its control group) runs out: the
/// smaller of MemAvailable in /proc/meminfo and the cgroup's memory limit minus its usage. Empty
/// where neither can be read (not Linux).
std::optional<double> available_memory_bytes();

}  // namespace celldry
