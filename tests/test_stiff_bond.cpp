// The stiff bond (physics/stiff_bond.hpp): tension = dU/dl, zero at the rest length, the
// neo-Hookean value at a chosen stretch, and the three bond coefficients equal on an equilateral
// mesh.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/stiff_bond.hpp"
#include "test_util.hpp"

using namespace celldry;
using celldry::testing::central;

TEST(StiffBond, TensionIsDerivativeOfEnergy) {
  const law::StiffBond b{3.2e-4, 6.3e-6};
  for (double lam : {0.6, 0.9, 1.0, 1.05, 1.2, 1.383, 1.6}) {
    const double l = lam * b.l0;
    const double fd = central([&](double x) { return b.energy(x); }, l, 1e-6 * b.l0);
    EXPECT_NEAR(b.tension(l), fd, 1e-6 * std::abs(b.c) + 1e-7 * std::abs(fd)) << lam;
  }
}

TEST(StiffBond, ClosedFormTensionAtRestAndAtAStretch) {
  const law::StiffBond b{3.2e-4, 6.3e-6};
  EXPECT_EQ(b.tension(b.l0), 0.0);
  // lambda = 1.2: c (1.2 - 1.2^-5) = c (1.2 - 0.401878...)
  EXPECT_NEAR(b.tension(1.2 * b.l0), 3.2e-4 * (1.2 - 1.0 / 2.48832), 1e-15);
  EXPECT_LT(b.tension(0.9 * b.l0), 0.0);  // compressed: pushes its ends apart
}

TEST(StiffBond, TheThreeCoefficientsAgreeOnAnEquilateralMesh) {
  // an equilateral mesh: each bond's two opposite angles are 60 degrees (cot = 1/sqrt(3)) and its
  // area A_b is a third of two triangles
  const double G = 18e6, t0 = 6e-6, l0 = 6.3e-6;
  const double area_b = std::sqrt(3.0) * l0 * l0 / 6.0, cot_sum = 2.0 / std::sqrt(3.0);
  const double paper = law::bond_coefficient(BondCoefficient::paper, G, t0, l0, area_b, cot_sum);
  EXPECT_NEAR(paper, G * l0 * t0 / std::sqrt(3.0), 1e-15 * paper);
  EXPECT_NEAR(law::bond_coefficient(BondCoefficient::area_weighted, G, t0, l0, area_b, cot_sum), paper, 1e-12 * paper);
  EXPECT_NEAR(law::bond_coefficient(BondCoefficient::cotangent, G, t0, l0, area_b, cot_sum), paper, 1e-12 * paper);
}
