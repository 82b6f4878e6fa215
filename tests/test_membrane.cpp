// Wall-only validation (docs/model.md, section 5.1): a wall inflated by a uniform pressure obeys
// P = 2 G t0 (1 - lambda^-6) / (lambda R0).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "run/setup.hpp"
#include "analysis/metrics.hpp"
#include "run/simulation.hpp"

using namespace celldry;

namespace {
double laplace_pressure(double lam, double G, double t0, double R0) {
  return 2 * G * t0 * (1 - std::pow(lam, -6)) / (lam * R0);
}

/// Stretch ratio at equilibrium under pressure P (wall only, no bending).
double inflate(double P) {
  Params p = load_params("apple");
  p.bending_stiffness = 0;
  p.damping = 5e-5;  // faster relaxation; the equilibrium does not depend on it
  Model m;
  State s;
  initialise(p, Resolution::Coarse, m, s);
  remove_fluid(m, s);
  Simulation sim(m, s);
  const double V0 = wall_geometry(sim.model(), sim.state(), 0).volume;
  sim.set_imposed_pressure(P);
  double speed = 1;
  for (int k = 0; k < 400 && speed > 1e-7; ++k) {
    for (int j = 0; j < 500; ++j) sim.step();
    speed = 0;
    for (const auto& v : sim.state().vw) speed = std::max(speed, norm(v));
  }
  EXPECT_LT(speed, 1e-5) << "wall not at rest under P = " << P;
  const double V = wall_geometry(sim.model(), sim.state(), 0).volume;
  return std::cbrt(V / V0);
}
}  // namespace

TEST(Membrane, InflationFollowsTheNeoHookeanLaplaceLaw) {
  const Params p = load_params("apple");
  const double pmax = limit_pressure(p);
  for (double frac : {0.1, 0.4, 0.8}) {
    const double P = frac * pmax;
    const double lam = inflate(P);
    const double predicted = laplace_pressure(lam, p.shear_modulus, p.wall_thickness, p.radius);
    EXPECT_NEAR(predicted / P, 1.0, 0.01) << "P = " << P << " Pa, lambda = " << lam;
  }
}
