// The bond dashpot (physics/dashpot.hpp): opposite to the relative velocity, dissipative, blind
// to a rigid translation, and its axial form along the bond only.
#include <gtest/gtest.h>

#include "physics/dashpot.hpp"

using namespace celldry;

TEST(Dashpot, FullFormOpposesTheRelativeVelocity) {
  const law::Dashpot d{5e-6, false};
  const Vec3 n{0, 0, 1}, v{0.2, -0.1, 0.3};
  const Vec3 f = d.force(n, v);
  EXPECT_DOUBLE_EQ(f.x, -5e-6 * 0.2);
  EXPECT_DOUBLE_EQ(f.y, 5e-6 * 0.1);
  EXPECT_DOUBLE_EQ(f.z, -5e-6 * 0.3);
  EXPECT_LT(dot(f, v), 0.0);  // power -gamma |v|^2: dissipates
}

TEST(Dashpot, AxialFormActsAlongTheBondOnly) {
  const law::Dashpot d{5e-6, true};
  const Vec3 n = Vec3{1, 1, 0} / norm(Vec3{1, 1, 0}), v{0.3, -0.3, 0.7};  // v . n = 0
  const Vec3 f0 = d.force(n, v);
  EXPECT_NEAR(norm(f0), 0.0, 1e-20);
  const Vec3 f = d.force(n, n * 0.4);
  EXPECT_NEAR(dot(f, n), -5e-6 * 0.4, 1e-20);
  EXPECT_NEAR(norm(cross(f, n)), 0.0, 1e-20);
}

TEST(Dashpot, TheKernelComponentsEqualTheVectorForm) {
  for (const bool axial : {false, true}) {
    const law::Dashpot d{5e-6, axial};
    const Vec3 n = Vec3{0.3, -0.4, 0.5} / norm(Vec3{0.3, -0.4, 0.5}), v{0.2, 0.7, -0.1};
    const double vn = d.normal_rate(n.x, n.y, n.z, v.x, v.y, v.z);
    const Vec3 f = d.force(n, v);
    EXPECT_EQ(axial ? d.component<true>(n.y, v.y, vn) : d.component<false>(n.y, v.y, vn), f.y);
    EXPECT_EQ(d.component(n.z, v.z, vn), f.z);
  }
}

TEST(Dashpot, ARigidTranslationIsNotDamped) {
  // both ends moving alike: v_ab = 0, and the forces on the two ends (f and -f) cancel anyway
  const law::Dashpot d{5e-6, false};
  const Vec3 f = d.force(Vec3{1, 0, 0}, Vec3{0.5, 0.5, 0.5} - Vec3{0.5, 0.5, 0.5});
  EXPECT_EQ(norm(f), 0.0);
}
