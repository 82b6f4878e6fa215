// The wall-fluid forces (physics/wall_fluid.hpp): force = -dU/dr, repulsive inside the gap and
// attractive out to the cut-off, zero at r0 and beyond, and the closed-form value.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/wall_fluid.hpp"
#include "test_util.hpp"

using namespace celldry;
using celldry::testing::central;

TEST(WallFluid, ForceIsMinusGradientOfEnergy) {
  const law::WallFluidLJ lj{4e-6, 6e-6, 2e-10, 2e-11};
  for (double r : {2.5e-6, 3.2e-6, 3.9e-6, 4.3e-6, 5.0e-6, 5.9e-6}) {
    const double magnitude = lj.f_over_r(r * r) * r;  // force on the fluid along r_vec (positive: repulsive)
    const double fd = -central([&](double x) { return lj.energy(x); }, r, 1e-12);
    EXPECT_NEAR(magnitude, fd, 1e-6 * std::abs(fd) + 1e-12) << r;
  }
}

TEST(WallFluid, RepulsiveInsideTheGapAttractiveBeyondAndZeroPastTheCutOff) {
  const law::WallFluidLJ lj{4e-6, 6e-6, 2e-10, 2e-11};
  EXPECT_GT(lj.f_over_r(3e-6 * 3e-6), 0.0);
  EXPECT_LT(lj.f_over_r(5e-6 * 5e-6), 0.0);
  EXPECT_EQ(lj.f_over_r(6.1e-6 * 6.1e-6), 0.0);
  EXPECT_EQ(lj.range(), 6e-6);
  const law::WallFluidLJ repulsion_only{4e-6, 6e-6, 2e-10, 0.0};
  EXPECT_EQ(repulsion_only.range(), 4e-6);
}

TEST(WallFluid, ClosedFormValueAtHalfTheGap) {
  // r = r0/2: f = f0 (2^8 - 2^4) / r^2, force f r = f0 240 / r
  const double r0 = 4e-6, f0 = 2e-10, r = r0 / 2;
  const law::WallFluidLJ lj{r0, 1.5 * r0, f0, 0.0};
  EXPECT_NEAR(lj.f_over_r(r * r) * r, f0 * 240.0 / r, 1e-12 * f0 * 240.0 / r);
  EXPECT_NEAR(lj.f_over_r(r0 * r0 * (1 - 1e-15)), 0.0, 1e-12 * f0 / (r0 * r0));  // zero at r0
}
