// The wall contraction and the drying law (physics/contraction.hpp): tension = dU/dl, one-sided
// or not, the target factor, turgor and osmotic potential of a dryness state, and the ramp.
#include <gtest/gtest.h>

#include <cmath>

#include "config/params.hpp"
#include "physics/contraction.hpp"
#include "physics/membrane_balance.hpp"
#include "test_util.hpp"

using namespace celldry;
using celldry::testing::central;

TEST(Contraction, TensionIsDerivativeOfEnergy) {
  for (const bool one_sided : {true, false}) {
    const law::Contraction c{1e4, 5e-6, one_sided};
    for (double l : {4.2e-6, 5.5e-6, 6e-6, 7e-6}) {
      if (one_sided && l < c.target) continue;
      EXPECT_NEAR(c.tension(l), central([&](double x) { return c.energy(x); }, l, 1e-11), 1e-6) << l;
    }
  }
}

TEST(Contraction, OneSidedActsOnlyAboveTheTarget) {
  const law::Contraction one{1e4, 5e-6, true}, two{1e4, 5e-6, false};
  EXPECT_EQ(one.tension(4.9e-6), 0.0);
  EXPECT_NEAR(two.tension(4.9e-6), -1e4 * 0.1e-6, 1e-15);
  EXPECT_NEAR(one.tension(5.2e-6), 1e4 * 0.2e-6, 1e-15);
  EXPECT_EQ(one.energy(4.9e-6), 0.0);
}

TEST(DryingLaw, ClosedFormValuesOfADrynessState) {
  const Params p = load_params("apple");  // a = 0.20, b = 0.90, P_T0 = 200 kPa
  const auto law = law::DryingLaw::from(p);
  EXPECT_DOUBLE_EQ(law.target_factor(1.0), 1.0);
  EXPECT_NEAR(law.target_factor(0.1), 1.0 - (0.2 / 0.9) * 0.9, 1e-15);  // 0.8
  EXPECT_NEAR(law.target_factor(0.0), 1.0 - 0.2 / 0.9, 1e-15);
  EXPECT_DOUBLE_EQ(law.turgor(0.5), 100e3);
  EXPECT_DOUBLE_EQ(law.osmotic(0.5), -100e3);
  const law::Contraction bond = law.bond(6e-6, law.target_factor(0.1));
  EXPECT_NEAR(bond.target, 6e-6 * 0.8, 1e-18);
  EXPECT_EQ(bond.k, p.contraction_stiffness);
  EXPECT_TRUE(bond.one_sided);
}

TEST(DryingLaw, TheRampIsLinearAndEndsAtItsTarget) {
  EXPECT_DOUBLE_EQ(law::ramped(200e3, 20e3, 0.0, 1e-5), 200e3);
  EXPECT_DOUBLE_EQ(law::ramped(200e3, 20e3, 0.5e-5, 1e-5), 110e3);
  EXPECT_DOUBLE_EQ(law::ramped(200e3, 20e3, 2e-5, 1e-5), 20e3);
  EXPECT_DOUBLE_EQ(law::ramped(200e3, 20e3, 0.0, 0.0), 20e3);  // no ramp: at once
}

// The wall-alone balance of a spherical cell (physics/membrane_balance.hpp), which under the
// paper's drying law gives D/D0 from the parameters.
TEST(MembraneBalance, FreshStretchFollowsTheInflationLaw) {
  const Params p = load_params("apple");
  const law::MembraneBalance b = law::MembraneBalance::from(p);
  const double l = b.fresh_stretch();
  EXPECT_GT(l, 1.0);
  EXPECT_LT(l, std::pow(7.0, 1.0 / 6.0));
  // P = 2 G t0 (1 - lambda^-6) / (lambda R0), the membrane law of docs/model.md section 5.1
  EXPECT_NEAR(2 * p.shear_modulus * p.wall_thickness * (1 - std::pow(l, -6)) / (l * p.radius), p.turgor, 1e-9 * p.turgor);
  EXPECT_EQ(b.diameter_ratio(1.0), 1.0);
}

TEST(MembraneBalance, TheDriedRatioBalancesTheTensionsAndTendsToTheTarget) {
  for (const char* cell : {"apple", "potato", "grape", "carrot"}) {
    const Params p = load_params(cell);
    const law::MembraneBalance b = law::MembraneBalance::from(p);
    const double lf = b.fresh_stretch();
    for (double x : {0.9, 0.5, 0.1}) {
      const double s = b.diameter_ratio(x), f = b.drying.target_factor(x);
      EXPECT_NEAR(b.residual(x, s, lf), 0.0, 1e-9 * p.shear_modulus * p.wall_thickness) << cell << " " << x;
      EXPECT_GT(s, f) << cell << " " << x;  // the turgor and the compressed wall hold the bonds above target
      EXPECT_LT(s, 1.0) << cell << " " << x;
    }
    // a contraction far stiffer than the wall is a constraint: the ratio is the target factor
    Params stiff = p;
    stiff.contraction_stiffness = 1e12;
    EXPECT_NEAR(law::MembraneBalance::from(stiff).diameter_ratio(0.1), b.drying.target_factor(0.1), 1e-6) << cell;
    // the contraction's tension by hand: sqrt(3) k_wc (s - f) / s
    EXPECT_NEAR(b.contraction_tension(0.9, 0.8), std::sqrt(3.0) * p.contraction_stiffness * 0.1 / 0.9, 1e-9);
  }
}
