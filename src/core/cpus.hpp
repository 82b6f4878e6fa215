// The CPUs this process may run on, and a warning for more threads than that: an oversubscribed
// team waits at every barrier for threads the scheduler has descheduled.
#pragma once
#include <string>

namespace celldry {

/// The CPUs in this process's affinity mask (taskset, cgroups' cpusets, a batch system's
/// binding), or the machine's hardware threads where the mask cannot be read.
int usable_cpus();

/// An explanation for `threads` OpenMP threads on usable_cpus() CPUs, or "" if they fit.
std::string oversubscription_warning(int threads);

}  // namespace celldry
