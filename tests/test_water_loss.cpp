// Water-loss drying (physics/water_loss.hpp; procedure.drying = water_loss): what a dryness state
// leaves in the cell, the held fluid's pressure and its load on the wall (-grad of the fluid's
// energy), the fixed mass of a cell that holds its water, and a fresh state that is the paper's.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "analysis/metrics.hpp"
#include "core/error.hpp"
#include "physics/forces.hpp"
#include "physics/pressure.hpp"
#include "physics/stiff_bond.hpp"
#include "physics/water_loss.hpp"
#include "run/setup.hpp"
#include "run/simulation.hpp"
#include "test_util.hpp"

using namespace celldry;

namespace {
std::vector<std::string> water_loss(std::vector<std::string> sets = {}) {
  sets.insert(sets.end(), {"fluid.density_method=summation", "procedure.drying=water_loss"});
  return sets;
}

/// The coarse apple, its fresh reference recorded where it starts, then dried to x at once.
Simulation dried_apple(double x, const std::vector<std::string>& sets = {}) {
  Model m;
  State s;
  initialise(load_params("apple", water_loss(sets)), Resolution::Coarse, m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  sim.record_fresh_reference();
  sim.set_moisture(x);
  return sim;
}
}  // namespace

TEST(WaterLoss, TheStateKeepsItsDryMatterAndConcentratesItsSolutes) {
  // apple: 14.4% dry matter by mass at 1590 kg/m^3 in water at 1000 kg/m^3
  const law::WaterLoss w{0.144, 1590.0, 1000.0, -200e3};
  const double phi = (0.144 / 1590.0) / (0.856 / 1000.0 + 0.144 / 1590.0);
  EXPECT_NEAR(w.dry_volume_share(), phi, 1e-15);
  EXPECT_NEAR(phi, 0.0957, 1e-4);
  EXPECT_DOUBLE_EQ(w.fluid_mass_factor(1.0), 1.0);
  EXPECT_NEAR(w.fluid_mass_factor(0.5), 0.5 * (1 - phi) + phi, 1e-15);
  EXPECT_NEAR(w.fluid_mass_factor(0.0), phi, 1e-15);
  EXPECT_DOUBLE_EQ(w.osmotic(1.0), -200e3);
  EXPECT_DOUBLE_EQ(w.osmotic(0.25), -800e3);  // van 't Hoff: Pi V_water is constant
}

TEST(WaterLoss, TheHeldFluidsPressureIsMinusTheDerivativeOfItsEnergy) {
  const law::TaitEos eos{1000.0, 20e6, 7.0};
  const double mass = 2e-9, layer = 3e-13;  // kg, m^3
  const law::HeldWater held{eos, 2e5, mass, layer};
  // filled at rho0, the fluid is at P_T0
  EXPECT_NEAR(held.pressure(layer + mass / 1000.0), 2e5, 1e-6);
  for (const double stretch : {0.99, 1.0, 1.003, 1.02}) {
    const double V = layer + stretch * mass / 1000.0;
    const double dE = celldry::testing::central([&](double v) { return held.energy(v); }, V, 1e-7 * V);
    EXPECT_NEAR(-dE / held.pressure(V), 1.0, 1e-6) << "V/V* = " << stretch;
  }
  // a larger volume, a lower pressure: the load pulls the wall back
  EXPECT_LT(held.pressure(layer + 1.001 * mass / 1000.0), held.pressure(layer + mass / 1000.0));
}

TEST(WaterLoss, TheWallsTractionIsMinusTheGradientOfTheHeldFluidsEnergy) {
  Simulation sim = dried_apple(0.9, {"relaxation.ramp_time_s=0"});
  const Model& m = sim.model();
  State s = sim.state();
  celldry::testing::perturb(s, 0.05 * m.cells[0].fluid_spacing, 0.0, 5);
  const CellState& cs = s.cells[0];
  ASSERT_TRUE(cs.holds_water);
  // the state's traction as the integrator sets it
  s.cells[0].traction = held_water_pressure(m, s, 0);
  double mass = 0;
  for (int i = 0; i < s.n_fluid(); ++i) mass += s.mass[i];
  const law::HeldWater held{law::TaitEos::from(m.p), cs.turgor, mass, cs.fluid_free_volume};
  EXPECT_NEAR(s.cells[0].traction / held.pressure(wall_geometry(m, s, 0).volume), 1.0, 1e-14);
  EXPECT_LT(s.cells[0].traction, 0.0);  // 10% less water: the fluid pulls on the wall
  Workspace w;
  ForceSwitches only_traction;
  only_traction.sph = only_traction.coupling = only_traction.transfer = only_traction.images = false;
  only_traction.stiff = only_traction.contraction = only_traction.dashpot = only_traction.bending = false;
  compute_forces(m, s, w, only_traction);
  const double R = m.cells[0].R0, scale = std::abs(s.cells[0].traction) * R * R / m.cells[0].n_wall();
  for (const int v : {0, 7, 123, 599})
    for (int axis = 0; axis < 3; ++axis) {
      const auto energy_at = [&](double shift) {
        State t = s;
        (axis == 0 ? t.xw[v].x : axis == 1 ? t.xw[v].y : t.xw[v].z) += shift;
        return held.energy(wall_geometry(m, t, 0).volume);
      };
      const double force = -celldry::testing::central(energy_at, 0.0, 1e-4 * R);
      const double got = axis == 0 ? w.fw[v].x : axis == 1 ? w.fw[v].y : w.fw[v].z;
      EXPECT_NEAR(got, force, 1e-5 * scale) << "vertex " << v << ", axis " << axis;
    }
}

TEST(WaterLoss, ACellThatHoldsItsWaterKeepsItsMass) {
  // at once (no ramp): the fluid's mass is the fresh mass times (1 - phi) x + phi, and the mass
  // transfer is off although fluid.mass_transfer is on
  Model m;
  State s;
  initialise(load_params("apple", water_loss()), Resolution::Coarse, m, s);
  double fresh = 0;
  for (double v : s.mass) fresh += v;
  Simulation sim = dried_apple(0.5, {"relaxation.ramp_time_s=0"});
  ASSERT_TRUE(m.p.mass_transfer);
  double now = 0;
  for (double v : sim.state().mass) now += v;
  const double want = law::WaterLoss::from(m.p).fluid_mass_factor(0.5);
  EXPECT_NEAR(now / fresh, want, 1e-13);
  EXPECT_DOUBLE_EQ(sim.state().cells[0].osmotic, 2.0 * m.p.osmotic_potential);
  EXPECT_DOUBLE_EQ(sim.state().cells[0].contraction_factor, 1.0);  // no contraction force
  for (int k = 0; k < 20; ++k) sim.step();
  double after = 0;
  for (double v : sim.state().mass) after += v;
  EXPECT_EQ(after, now);
  for (double dm : sim.workspace().dmass) ASSERT_EQ(dm, 0.0);
  // over a ramp, the mass moves to the same value
  Simulation ramped = dried_apple(0.5);
  while (ramped.state().time < ramped.state().ramp_time + ramped.model().dt) ramped.step();
  double end = 0;
  for (double v : ramped.state().mass) end += v;
  EXPECT_NEAR(end / fresh, want, 1e-12);
}

TEST(WaterLoss, TheFreshStateIsThePapers) {
  // X/X0 = 1 under water-loss drying runs the paper's fresh state, bit for bit
  const auto run = [](const std::vector<std::string>& sets) {
    Model m;
    State s;
    initialise(load_params("apple", sets), Resolution::Coarse, m, s);
    Simulation sim(m, s);
    sim.set_moisture(1.0);
    for (int k = 0; k < 200; ++k) sim.step();
    return sim.state();
  };
  const State a = run({"fluid.density_method=summation"});
  const State b = run(water_loss());
  ASSERT_EQ(a.n_fluid(), b.n_fluid());
  for (int i = 0; i < a.n_fluid(); ++i) {
    ASSERT_EQ(a.xf[i].x, b.xf[i].x) << i;
    ASSERT_EQ(a.mass[i], b.mass[i]) << i;
  }
  for (int i = 0; i < a.n_wall(); ++i) ASSERT_EQ(a.xw[i].z, b.xw[i].z) << i;
}

TEST(WaterLoss, TheWallsRestLengthsShrinkWithTheWater) {
  // the hygro-eigenstrain: a bond of the shrunk wall is stress-free at its shrunk rest length, its
  // tension is dU/dl of its energy, and it pulls as the unshrunk bond does at the same stretch
  const law::StiffBond bond{3e-4, 5e-6};
  const law::StiffBond shrunk = bond.shrunk(0.85);
  EXPECT_NEAR(shrunk.tension(0.85 * 5e-6), 0.0, 1e-18);
  EXPECT_NEAR(shrunk.tension(0.85 * 5.2e-6) / bond.tension(5.2e-6), 0.85, 1e-13);
  for (const double l : {3.9e-6, 4.4e-6, 4.8e-6}) {
    const double dU = celldry::testing::central([&](double x) { return shrunk.energy(x); }, l, 1e-6 * l);
    EXPECT_NEAR(dU / shrunk.tension(l), 1.0, 1e-6) << l;
  }
  // a state: the rest factor 1 - beta (1 - X), reached over the ramp; only under water-loss drying
  Simulation sim = dried_apple(0.5, {"wall.hygro_shrinkage=0.3", "relaxation.ramp_time_s=0"});
  EXPECT_DOUBLE_EQ(sim.state().cells[0].rest_factor, 0.85);
  Model m;
  State s;
  initialise(load_params("apple", {"wall.hygro_shrinkage=0.3"}), Resolution::Coarse, m, s);
  Simulation paper(m, s);
  paper.set_moisture(1.0);
  paper.record_fresh_reference();
  paper.set_moisture(0.5);
  EXPECT_DOUBLE_EQ(paper.state().cells[0].rest_factor, 1.0);
}

TEST(WaterLoss, NeedsTheSummedDensity) {
  try {
    load_params("apple", {"procedure.drying=water_loss"});
    FAIL() << "accepted water-loss drying with the continuity density";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("procedure.drying = water_loss"), std::string::npos) << what;
    EXPECT_NE(what.find("fluid.density_method = summation"), std::string::npos) << what;
  }
}
