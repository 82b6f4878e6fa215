// Each force law: force = -grad(energy) by central differences; Newton's third law; zero net
// force and torque of a bending hinge (MODEL section 5).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "physics/laws.hpp"

using namespace celldry;

namespace {
double central(const std::function<double(double)>& U, double x, double h) { return (U(x + h) - U(x - h)) / (2 * h); }
}  // namespace

TEST(StiffBond, TensionIsDerivativeOfEnergy) {
  const law::StiffBond b{3.2e-4, 6.3e-6};
  for (double lam : {0.6, 0.9, 1.0, 1.05, 1.2, 1.383, 1.6}) {
    const double l = lam * b.l0;
    const double fd = central([&](double x) { return b.energy(x); }, l, 1e-6 * b.l0);
    EXPECT_NEAR(b.tension(l), fd, 1e-6 * std::abs(b.c) + 1e-7 * std::abs(fd)) << lam;
  }
  EXPECT_NEAR(b.tension(b.l0), 0.0, 1e-18);
}

TEST(StiffBond, EquibiaxialMembraneLawOnEquilateralMesh) {
  // For an equilateral triangle mesh the paper's prefactor G l0 t0 / sqrt(3) equals the area-weighted one.
  const double G = 18e6, t0 = 6e-6, l0 = 6.3e-6;
  const double area_b = std::sqrt(3.0) * l0 * l0 / 6.0;  // a third of two triangles
  EXPECT_NEAR(2 * G * t0 * area_b / l0, G * l0 * t0 / std::sqrt(3.0), 1e-12 * G * l0 * t0);
}

TEST(Contraction, TensionIsDerivativeOfEnergyAndOneSided) {
  const law::Contraction c{1e4, 5e-6, true};
  for (double l : {5.5e-6, 6e-6, 7e-6}) {
    EXPECT_NEAR(c.tension(l), central([&](double x) { return c.energy(x); }, l, 1e-11), 1e-6);
  }
  EXPECT_EQ(c.tension(4.9e-6), 0.0);
  const law::Contraction two{1e4, 5e-6, false};
  EXPECT_LT(two.tension(4.9e-6), 0.0);
}

TEST(WallFluidLJ, ForceIsMinusGradientOfEnergy) {
  const law::WallFluidLJ lj{4e-6, 6e-6, 2e-10, 2e-11};
  for (double r : {2.5e-6, 3.2e-6, 3.9e-6, 4.3e-6, 5.0e-6, 5.9e-6}) {
    const double magnitude = lj.f_over_r(r * r) * r;  // force on the fluid along r_vec (positive: repulsive)
    const double fd = -central([&](double x) { return lj.energy(x); }, r, 1e-12);
    EXPECT_NEAR(magnitude, fd, 1e-6 * std::abs(fd) + 1e-12) << r;
  }
  EXPECT_GT(lj.f_over_r(3e-6 * 3e-6), 0.0);  // repulsive inside r0
  EXPECT_LT(lj.f_over_r(5e-6 * 5e-6), 0.0);  // attractive between r0 and r_cut
  EXPECT_EQ(lj.f_over_r(6.1e-6 * 6.1e-6), 0.0);
}

TEST(Hinge, ForcesAreMinusGradientOfEnergy) {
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

TEST(Hinge, FlatHingeHasNoEnergyOrForce) {
  const law::Hinge hg{1e-10, 1.0};
  Vec3 f[4];
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, 0.8, 0}, d{0.5, -0.8, 0};
  EXPECT_NEAR(hg.energy(a, b, c, d), 0.0, 1e-30);
  hg.forces(a, b, c, d, f);
  for (auto& v : f) EXPECT_NEAR(norm(v), 0.0, 1e-25);
}
