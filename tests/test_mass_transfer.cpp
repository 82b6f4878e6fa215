// Mass transfer across the wall (physics/mass_transfer.hpp): the rate drives P to -Pi, its
// closed-form value, and the continuity equation's share of it.
#include <gtest/gtest.h>

#include "physics/mass_transfer.hpp"

using namespace celldry;

TEST(MassTransfer, WaterLeavesWhenThePressureExceedsMinusPi) {
  const double coef = law::MassTransfer::coefficient(7e-8, 2.5e-6, 3082);
  EXPECT_LT(law::MassTransfer::mass_rate(coef, 1000, 2.1e5, -2e5), 0.0);
  EXPECT_GT(law::MassTransfer::mass_rate(coef, 1000, 1.9e5, -2e5), 0.0);
  EXPECT_EQ(law::MassTransfer::mass_rate(coef, 1000, 2e5, -2e5), 0.0);
}

TEST(MassTransfer, ClosedFormRateAndDensityShare) {
  // dm/dt = -(A L_p rho / n)(P + Pi)
  const double A = 7e-8, Lp = 2.5e-6, rho = 1001, P = 2.05e5, Pi = -2e5, m = 4.8e-13;
  const int n = 3082;
  const double coef = law::MassTransfer::coefficient(A, Lp, n);
  const double dm = law::MassTransfer::mass_rate(coef, rho, P, Pi);
  EXPECT_NEAR(dm, -(A * Lp * rho / n) * (P + Pi), 1e-15 * std::abs(dm));
  EXPECT_NEAR(law::MassTransfer::density_rate(rho, m, dm), rho / m * dm, 1e-15 * std::abs(rho / m * dm));
}
