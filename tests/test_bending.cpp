// The bending element (physics/bending.hpp): forces = -grad(energy), zero net force and torque,
// no energy or force when flat, the closed-form energy of a folded hinge, and L_n.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "physics/bending.hpp"

using namespace celldry;

TEST(Bending, ForcesAreMinusGradientOfEnergy) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    // a hinge folded by a random amount around edge a-b
    Vec3 x[4] = {{0, 0, 0}, {1, 0, 0}, {0.5, 0.9, 0}, {0.5, -0.9, 0}};
    for (auto& p : x) p += Vec3{u(rng), u(rng), u(rng)};
    const law::Hinge hg{1e-10, 0.8};
    Vec3 f[4];
    hg.forces(x[0], x[1], x[2], x[3], f);
    const double e = 1e-6;
    for (int v = 0; v < 4; ++v)
      for (int d = 0; d < 3; ++d) {
        Vec3 xp[4], xm[4];
        for (int q = 0; q < 4; ++q) xp[q] = xm[q] = x[q];
        double* cp = d == 0 ? &xp[v].x : (d == 1 ? &xp[v].y : &xp[v].z);
        double* cm = d == 0 ? &xm[v].x : (d == 1 ? &xm[v].y : &xm[v].z);
        *cp += e;
        *cm -= e;
        const double fd = -(hg.energy(xp[0], xp[1], xp[2], xp[3]) - hg.energy(xm[0], xm[1], xm[2], xm[3])) / (2 * e);
        EXPECT_NEAR(f[v][d], fd, 1e-6 * 1e-10 + 1e-5 * std::abs(fd)) << "trial " << trial << " vertex " << v;
      }
    // internal: zero net force and torque
    Vec3 F{}, T{};
    for (int v = 0; v < 4; ++v) { F += f[v]; T += cross(x[v], f[v]); }
    EXPECT_NEAR(norm(F), 0.0, 1e-22);
    EXPECT_NEAR(norm(T), 0.0, 1e-22);
  }
}

TEST(Bending, FlatHingeHasNoEnergyOrForce) {
  const law::Hinge hg{1e-10, 1.0};
  Vec3 f[4];
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, 0.8, 0}, d{0.5, -0.8, 0};
  EXPECT_NEAR(hg.energy(a, b, c, d), 0.0, 1e-30);
  hg.forces(a, b, c, d, f);
  for (auto& v : f) EXPECT_NEAR(norm(v), 0.0, 1e-25);
}

TEST(Bending, FoldedHingeHasTheClosedFormEnergy) {
  // fold triangle (b, a, d) about the edge a-b by theta: E = (kb/2) (L/l0) tan^2(theta/2)
  const double theta = 0.3, kb = 1e-10, l0 = 0.5;
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, 0.8, 0}, d{0.5, -0.8 * std::cos(theta), 0.8 * std::sin(theta)};
  const law::Hinge hg{kb, l0};
  EXPECT_NEAR(hg.energy(a, b, c, d), 0.5 * kb * (1.0 / l0) * std::pow(std::tan(theta / 2), 2), 1e-24);
}

TEST(Bending, MetricLengthUsesTheEdgeLengthInMetres) {
  Params p;
  p.bending_stiffness = 2e-10;
  p.bending_length = BendingLength::metric;
  const auto metric = law::Bending::from(p);
  EXPECT_EQ(metric.hinge(6e-6).l0, 1.0);
  p.bending_length = BendingLength::relative;
  EXPECT_EQ(law::Bending::from(p).hinge(6e-6).l0, 6e-6);
  EXPECT_EQ(law::Bending::from(p).hinge(6e-6).kb, 2e-10);
}
