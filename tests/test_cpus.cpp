// The CPUs this process may use (core/cpus.hpp) and the warning for more threads than that.
#include <gtest/gtest.h>

#include <sched.h>

#include <string>

#include "core/cpus.hpp"

using namespace celldry;

TEST(Cpus, UsableCpusAreTheAffinityMasks) {
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  EXPECT_EQ(usable_cpus(), CPU_COUNT(&set));
  EXPECT_GE(usable_cpus(), 1);
}

TEST(Cpus, MoreThreadsThanCpusAreExplainedFewerAreNot) {
  const int n = usable_cpus();
  EXPECT_EQ(oversubscription_warning(n), "");
  EXPECT_EQ(oversubscription_warning(1), "");
  const std::string w = oversubscription_warning(n + 3);
  EXPECT_NE(w.find(std::to_string(n + 3) + " threads on the " + std::to_string(n) + " CPU"), std::string::npos) << w;
  EXPECT_NE(w.find("at most " + std::to_string(n)), std::string::npos) << w;
}
