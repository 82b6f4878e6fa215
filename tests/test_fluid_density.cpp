// The fluid's bookkeeping through a drying series at coarse resolution (label "long"):
// fluid.density_method = summation with the packed initial fluid keeps the fluid's volume share
// of the cell and its density consistent with the particle positions, where the continuity
// density drifts from them (issue 24; docs/model-choices.md, "The fluid's density").
#include <gtest/gtest.h>

#include <cmath>

#include "config/params.hpp"
#include "physics/consistency.hpp"
#include "physics/sph_fluid.hpp"
#include "run/simulation.hpp"
#include "run/series.hpp"
#include "run/setup.hpp"

using namespace celldry;

namespace {
/// The coarse apple's fresh state under `sets`, run until steady or its step budget.
Simulation fresh_apple(const std::vector<std::string>& sets, RunOutcome* outcome = nullptr) {
  Model m;
  State s;
  initialise(load_params("apple", sets), Resolution::Coarse, m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  const RunOutcome out = sim.run_to_steady();
  if (outcome) *outcome = out;
  return sim;
}

SeriesResult series(const std::vector<std::string>& sets) {
  Model m;
  State s;
  initialise(load_params("apple", sets), Resolution::Coarse, m, s);
  return run_series(m, s, {1.0, 0.5, 0.1});
}
}  // namespace

TEST(FluidDensity, SummationKeepsTheFluidsShareOfTheCellAndAgreesWithThePositions) {
  const SeriesResult r = series({"fluid.density_method=summation", "procedure.fluid_packing_iterations=300"});
  ASSERT_TRUE(r.all_ok());
  const double fresh = r.states.front().metrics.one_cell().fluid_volume_share();
  EXPECT_GT(fresh, 0.9);  // the packed fluid fills the cell up to the gap
  for (const StateResult& st : r.states) {
    const CellMeasurements& c = st.metrics.one_cell();
    EXPECT_NEAR(c.fluid_volume_share() / fresh, 1.0, 0.02) << "X/X0 = " << st.x_over_x0;
    EXPECT_NEAR(c.fluid_consistency.bulk_summation_density / c.fluid_consistency.bulk_density, 1.0, 1e-6)
        << "X/X0 = " << st.x_over_x0;
  }
}

TEST(FluidDensity, TheContinuityDensityDriftsFromThePositions) {
  // the default, for comparison: its fluid claims ever more of the cell and its particles are
  // packed ever tighter than its density says (coarse: share 0.712 -> 0.990, summation 998 ->
  // 1065 kg/m^3 at X/X0 = 0.1, docs/model-choices.md)
  const SeriesResult r = series({});
  ASSERT_TRUE(r.all_ok());
  const CellMeasurements& fresh = r.states.front().metrics.one_cell();
  const CellMeasurements& dried = r.states.back().metrics.one_cell();
  EXPECT_GT(dried.fluid_volume_share() / fresh.fluid_volume_share(), 1.2);
  EXPECT_GT(dried.fluid_consistency.bulk_summation_density / dried.fluid_consistency.bulk_density, 1.05);
}

namespace {
/// The SPH pressure force that the fluid below a plane through `centre` (normal n) exerts on the
/// fluid above it, along n: sum over pairs straddling the plane of m_i m_j C_ij . n (the
/// pressure part of law::sph_pair, velocities left out), pressures as the SPH force uses them.
double sph_force_across(const Model& m, const State& s, const Vec3& centre, const Vec3& n) {
  const CellModel& c = m.cells[0];
  const auto eos = law::TaitEos::from(c.p);
  const double gauge = m.p.turgor_load == TurgorLoad::wall_traction ? s.cells[0].turgor : 0.0;
  const auto dW = law::SplineDerivative<double>::of(s.cells[0].h);
  double sum = 0;
  for (int i = c.fluid.begin; i < c.fluid.end; ++i) {
    if (dot(s.xf[i] - centre, n) <= 0) continue;
    const double pi = (eos.pressure(s.rho[i], s.cells[0].turgor) - gauge) / (s.rho[i] * s.rho[i]);
    for (int j = c.fluid.begin; j < c.fluid.end; ++j) {
      if (dot(s.xf[j] - centre, n) > 0) continue;
      const Vec3 d = s.xf[i] - s.xf[j];
      const double r2 = norm2(d);
      if (!(r2 < dW.support2)) continue;
      const double pj = (eos.pressure(s.rho[j], s.cells[0].turgor) - gauge) / (s.rho[j] * s.rho[j]);
      const auto rates = law::sph_pair(d.x, d.y, d.z, 0.0, 0.0, 0.0, dW.over_r(r2), 0.0, 1.0 / s.rho[j], pi, pj);
      sum += s.mass[i] * s.mass[j] * dot(Vec3{rates.cx, rates.cy, rates.cz}, n);
    }
  }
  return sum;
}
}  // namespace

TEST(FluidDensity, TheFluidSideErrorOfTheLiteralReadingIsTheSphForceThatReachesTheWall) {
  // coupling.turgor_load = fluid_particles: the fluid carries the full pressure and pushes the wall.
  // After 40000 steps (coarse apple; no steady state is reached in this reading) the wall's push on
  // the upper half of the fluid balances the SPH pressure force across the plane, and both fall
  // short of P pi R_f^2 by about a quarter (measured -0.245; docs/model-choices.md, "How the
  // turgor reaches the wall": 0.755 in celldry 0.1.0)
  const Simulation sim = fresh_apple({"coupling.turgor_load=fluid_particles", "numerics.max_steps=40000"});
  const WallGeometry wall = wall_geometry(sim.model(), sim.state(), 0);
  const FluidConsistency f = fluid_consistency(sim.model(), sim.state(), 0, wall);
  EXPECT_GT(f.bulk_pressure, 0.9 * sim.state().cells[0].turgor);
  EXPECT_GT(f.fluid_side_mce, -0.35);
  EXPECT_LT(f.fluid_side_mce, -0.15);
  double across = 0;
  const auto normals = plane_normals(sim.model().p.mce_planes);
  for (const Vec3& n : normals) across += sph_force_across(sim.model(), sim.state(), wall.centroid, n);
  across /= static_cast<double>(normals.size());
  EXPECT_NEAR(across / f.wall_push, 1.0, 0.05);
}

TEST(FluidDensity, UnderTheWallTractionTheFluidCarriesNoPressureToPass) {
  RunOutcome outcome;
  const Simulation sim = fresh_apple({}, &outcome);
  ASSERT_TRUE(outcome.steady);
  const FluidConsistency f = fluid_consistency(sim.model(), sim.state(), 0, wall_geometry(sim.model(), sim.state(), 0));
  EXPECT_LT(std::abs(f.bulk_pressure), 1e-3 * sim.state().cells[0].turgor);
  EXPECT_TRUE(std::isnan(f.fluid_side_mce));
}
