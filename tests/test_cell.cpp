// Whole-cell runs at coarse resolution (label "long"): steady states, MCE, leaks, drying.
#include <gtest/gtest.h>

#include <cmath>

#include "run/setup.hpp"
#include "run/procedure.hpp"

using namespace celldry;

namespace {
ProcedureResult run(const std::string& cell, double x) {
  Model m;
  State s;
  initialise(load_params(cell), Resolution::Coarse, m, s);
  return run_procedure(m, s, x);
}
}  // namespace

TEST(Cell, FreshAppleIsSteadyWithSmallConsistencyError) {
  const auto r = run("apple", 1.0);
  EXPECT_TRUE(r.fresh.ok()) << r.fresh.outcome.message;
  EXPECT_LT(std::abs(r.fresh.metrics.one_cell().consistency.mce), 0.01) << r.fresh.metrics.one_cell().consistency.mce;
  EXPECT_EQ(r.fresh.metrics.one_cell().leaked_fluid, 0);
  // inflated slightly by the turgor, still round
  EXPECT_GT(r.fresh.metrics.one_cell().wall.mean_radius, load_params("apple").radius);
  EXPECT_GT(r.fresh.metrics.one_cell().projected.mean.roundness, 0.99);
  EXPECT_NEAR(r.fresh.metrics.one_cell().fluid.mean_pressure, 200e3, 0.01 * 200e3);
}

TEST(Cell, FreshCarrotIsSteadyWithSmallConsistencyError) {
  const auto r = run("carrot", 1.0);
  EXPECT_TRUE(r.fresh.ok()) << r.fresh.outcome.message;
  EXPECT_LT(std::abs(r.fresh.metrics.one_cell().consistency.mce), 0.01) << r.fresh.metrics.one_cell().consistency.mce;
  EXPECT_EQ(r.fresh.metrics.one_cell().leaked_fluid, 0);
}

TEST(Cell, DriedAppleIsSmallerAndSteady) {
  const auto r = run("apple", 0.5);
  ASSERT_TRUE(r.fresh.ok()) << r.fresh.outcome.message;
  ASSERT_TRUE(r.dried.has_value());
  EXPECT_TRUE(r.dried->ok()) << r.dried->outcome.message;
  EXPECT_LT(r.dried->metrics.one_cell().projected.mean.diameter, r.fresh.metrics.one_cell().projected.mean.diameter);
  EXPECT_LT(r.dried->metrics.one_cell().wall.volume, r.fresh.metrics.one_cell().wall.volume);
  EXPECT_EQ(r.dried->metrics.one_cell().leaked_fluid, 0);
  EXPECT_LT(std::abs(r.dried->metrics.one_cell().consistency.mce), 0.01) << r.dried->metrics.one_cell().consistency.mce;
  EXPECT_NEAR(r.dried->metrics.one_cell().fluid.mean_pressure, 100e3, 0.01 * 100e3);
}

TEST(Cell, TooSmallStepBudgetIsReportedNotHidden) {
  Model m;
  State s;
  initialise(load_params("apple", {"numerics.max_steps=1000"}), Resolution::Coarse, m, s);
  const auto r = run_procedure(m, s, 1.0);
  EXPECT_FALSE(r.fresh.ok());
  EXPECT_EQ(r.fresh.outcome.stop_reason, "step_budget_exhausted");
}

TEST(Cell, ForcedNanIsDetectedAndNamed) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  s.vf[17].x = std::nan("");
  Simulation sim(m, s);
  const auto out = sim.run_to_steady();
  EXPECT_FALSE(out.steady);
  EXPECT_EQ(out.stop_reason, "non_finite");
  EXPECT_NE(out.message.find("particles 17"), std::string::npos) << out.message;
  ASSERT_EQ(out.health.particle_ids.size(), 1u);
  EXPECT_EQ(out.health.particle_ids[0], 17);
}

TEST(Cell, FluidOutsideTheWallIsDetectedAsLeak) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  s.xf[3] = Vec3{1.2 * m.cells[0].R0, 0, 0};
  Simulation sim(m, s);
  const auto h = sim.check_health();
  EXPECT_FALSE(h.ok);
  EXPECT_EQ(h.criterion, "fluid_leak");
  EXPECT_EQ(h.leaked_fluid, 1);
  ASSERT_EQ(h.particle_ids.size(), 1u);
  EXPECT_EQ(h.particle_ids[0], 3);
}

TEST(Cell, InvertedWallTriangleIsDetected) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  const auto t = m.top.triangles[5];
  std::swap(s.xw[t[0]], s.xw[t[1]]);  // two corners exchanged: the triangle faces inward
  Simulation sim(m, s);
  const auto h = sim.check_health();
  EXPECT_FALSE(h.ok);
  EXPECT_EQ(h.criterion, "inverted_triangle");
}

TEST(Cell, ADentedWallIsNotMistakenForInvertedTriangles) {
  // the wall's cap above z = R/2 reflected inwards across that plane: a dimple whose triangles face
  // the cell's centre, as a buckled wall's do, but none folded over at an edge
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  const double R = m.cells[0].R0;
  for (auto& x : s.xw)
    if (x.z > 0.5 * R) x.z = R - x.z;
  Simulation sim(m, s);
  const auto h = sim.check_health();
  EXPECT_NE(h.criterion, "inverted_triangle") << h.message;
  EXPECT_NE(h.criterion, "degenerate_triangle") << h.message;
}

// Carrot's contracted wall above its damped stability limit falls into a period-2 oscillation
// that keeps the full-step velocities small (found in the first paper-resolution replication,
// where it gave MCE = -421%). It must be detected and named, never reported as a steady state.
TEST(Cell, WallOscillationAboveTheDampedLimitIsDetected) {
  Model m;
  State s;
  initialise(load_params("carrot"), Resolution::Coarse, m, s);
  Simulation fresh(m, s);
  fresh.set_moisture(1.0);
  ASSERT_TRUE(fresh.run_to_steady().steady);
  fresh.record_fresh_reference();
  // bypass the input check on purpose: 1.3 times the damped-wall limit
  Model fast = m;
  fast.p.steady_method = SteadyMethod::dynamic;
  fast.p.time_step = 1.3 * m.limits.wall_damped;
  fast.dt = fast.p.time_step;
  Simulation sim(fast, fresh.state());
  sim.set_moisture(0.1);
  const auto out = sim.run_to_steady();
  EXPECT_FALSE(out.steady);
  EXPECT_EQ(out.stop_reason, "wall_oscillation") << out.message;
  EXPECT_NE(out.message.find("numerics.time_step_s"), std::string::npos) << out.message;
}

TEST(Cell, DriedCarrotAtItsPresetStepIsSteadyAndConsistent) {
  const auto r = run("carrot", 0.1);
  ASSERT_TRUE(r.fresh.ok()) << r.fresh.outcome.message;
  ASSERT_TRUE(r.dried.has_value());
  EXPECT_TRUE(r.dried->ok()) << r.dried->outcome.message;
  EXPECT_LT(std::abs(r.dried->metrics.one_cell().consistency.mce), 0.01) << r.dried->metrics.one_cell().consistency.mce;
}
