// The fluid's bookkeeping through a drying series at coarse resolution (label "long"):
// fluid.density_method = summation with the packed initial fluid keeps the fluid's volume share
// of the cell and its density consistent with the particle positions, where the continuity
// density drifts from them (issue 24; docs/model-choices.md, "The fluid's density").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/params.hpp"
#include "physics/consistency.hpp"
#include "physics/sph_fluid.hpp"
#include "physics/water_loss.hpp"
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

SeriesResult series(const std::vector<std::string>& sets, const std::string& cell = "apple",
                    const std::vector<double>& states = {1.0, 0.5, 0.1}) {
  Model m;
  State s;
  initialise(load_params(cell, sets), Resolution::Coarse, m, s);
  return run_series(m, s, states);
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

TEST(FluidDensity, TheConsistentFluidFillsTheSameShareOfTheCellInEveryState) {
  // --consistent-fluid (consistent_fluid_sets()): grape and carrot, the cells that shrink most
  // (D/D0 0.66 and 0.67 at X/X0 = 0.1). Without the re-packing the fresh carrot's wall inflates
  // away from its fluid (share 0.880, then 0.955 once dried); with the re-packing and a fixed gap
  // the dried states' layer at the wall grows (grape -4.5% at 0.1). Measured here: within 0.95%
  // (grape) and 0.32% (carrot); at the paper's resolution within 0.44% in all 24 states
  // (docs/model-choices.md, "The fluid's density").
  for (const std::string cell : {"grape", "carrot"}) {
    const SeriesResult r = series(consistent_fluid_sets(), cell, {1.0, 0.1});  // 0.1: the largest change
    ASSERT_TRUE(r.all_ok()) << cell;
    const double fresh = r.states.front().metrics.one_cell().fluid_volume_share();
    EXPECT_GT(fresh, 0.94) << cell;
    for (const StateResult& st : r.states) {
      const CellMeasurements& c = st.metrics.one_cell();
      EXPECT_NEAR(c.fluid_volume_share() / fresh, 1.0, 0.02) << cell << " X/X0 = " << st.x_over_x0;
      EXPECT_NEAR(c.fluid_consistency.bulk_summation_density / c.fluid_consistency.bulk_density, 1.0, 0.01)
          << cell << " X/X0 = " << st.x_over_x0;
    }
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

namespace {
/// The options under which the fluid passes its pressure to the wall (docs/model.md 4.8).
std::vector<std::string> passing(std::vector<std::string> sets) {
  for (const char* s : {"fluid.density_method=summation", "procedure.fluid_packing_iterations=300",
                        "coupling.pressure_boundary=mirror", "fluid.renormalised_pressure_gradient=true"})
    sets.emplace_back(s);
  return sets;
}

/// P(lambda) = 2 G t0 (1 - lambda^-6) / (lambda R0) of the stiff-bond membrane, solved for lambda.
double membrane_stretch(const Params& p, double pressure) {
  double lo = 0.9, hi = std::pow(7.0, 1.0 / 6.0);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double P = 2.0 * p.shear_modulus * p.wall_thickness * (1.0 - std::pow(mid, -6.0)) / (mid * p.radius);
    (P < pressure ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

TEST(FluidDensity, TheMirrorBoundaryPassesTheLiteralReadingsPressureToTheWall) {
  // the literal reading with the mirror images and the renormalised gradient (coarse apple, 40000
  // steps; the fluid keeps moving at a few mm/s, so no steady state is declared): the wall's
  // tension carries P pi R^2 to a few per cent (measured -1.2% with the fluid's radius, -2.7%
  // with the wall's, the fluid side -2.1%), against -22% without them (docs/model-choices.md)
  const Simulation sim = fresh_apple(passing({"coupling.turgor_load=fluid_particles", "numerics.max_steps=40000"}));
  const Consistency c = model_consistency(sim.model(), sim.state(), 0);
  EXPECT_NEAR(c.mce, 0.0, 0.03);
  EXPECT_NEAR(c.mce_wall_radius, 0.0, 0.04);
  const FluidConsistency f = fluid_consistency(sim.model(), sim.state(), 0, wall_geometry(sim.model(), sim.state(), 0));
  EXPECT_GT(f.bulk_pressure, 0.95 * sim.state().cells[0].turgor);
  EXPECT_NEAR(f.fluid_side_mce, 0.0, 0.05);
}

TEST(FluidDensity, AnOsmoticOffsetReachesTheWallThroughTheFluid) {
  // Pi = -1.5 P_T under the wall traction: the steady pressure is -Pi = 300 kPa, the traction
  // applies P_T = 200 kPa and the fluid must pass the other 100 kPa to the wall through the mirror
  // images. The radius then grows from its Pi = -P_T value as the membrane law says it grows
  // from 200 to 300 kPa (coarse apple, until steady or 60000 steps)
  RunOutcome at_turgor, offset;
  const Simulation base = fresh_apple(passing({"numerics.max_steps=60000"}), &at_turgor);
  const Simulation sim = fresh_apple(passing({"cell.osmotic_potential_kpa=-300", "numerics.max_steps=60000"}), &offset);
  const FluidConsistency f = fluid_consistency(sim.model(), sim.state(), 0, wall_geometry(sim.model(), sim.state(), 0));
  EXPECT_NEAR(f.bulk_pressure / 100e3, 1.0, 0.01);  // the gauge pressure P - P_T
  const double R0 = std::cbrt(wall_geometry(base.model(), base.state(), 0).volume);
  const double R1 = std::cbrt(wall_geometry(sim.model(), sim.state(), 0).volume);
  const Params& p = sim.model().cells[0].p;
  const double want = membrane_stretch(p, 300e3) / membrane_stretch(p, 200e3) - 1.0;
  EXPECT_NEAR((R1 / R0 - 1.0) / want, 1.0, 0.1) << "radius ratio " << R1 / R0 << ", membrane law " << 1.0 + want;
  // the wall's tension carries the traction's P_T pi R^2 and what the fluid passes: the gauge
  // pressure's (P - P_T) pi R^2 to a few per cent at this resolution (measured -3.4%)
  const Consistency c = model_consistency(sim.model(), sim.state(), 0);
  EXPECT_NEAR(c.pressure / 300e3, 1.0, 0.01);
  const double area = std::numbers::pi * c.radius * c.radius, turgor = sim.state().cells[0].turgor;
  EXPECT_NEAR((c.model_hoop - turgor * area) / ((c.pressure - turgor) * area), 1.0, 0.05);
}

TEST(FluidDensity, UnderWaterLossTheTurgorIsWhatTheHeldFluidAndTheWallBalanceAt) {
  // procedure.drying = water_loss, coarse apple, X/X0 = 0.97: the cell keeps 97% of its water,
  // no contraction force and no mass transfer act, and the turgor is an output. A sphere of the
  // membrane law around a fluid of that mass predicts it: the turgor P at which the wall's volume
  // V_fresh (lambda(P) / lambda(P_T0))^3 holds the fluid-free layer plus M / rho(P). Measured
  // 66.96 kPa, 0.9% below the prediction of 67.58 kPa (P falls 44.5 kPa per 1% of the water)
  Model m;
  State s;
  initialise(load_params("apple", {"fluid.density_method=summation", "procedure.fluid_packing_iterations=300",
                                   "procedure.drying=water_loss"}),
             Resolution::Coarse, m, s);
  const SeriesResult r = run_series(m, s, {1.0, 0.97});
  ASSERT_TRUE(r.all_ok()) << r.states[1].outcome.message;
  const StateResult& dried = r.states[1];
  const Params& p = m.p;
  const CellMeasurements& fresh = r.fresh.metrics.one_cell();
  const CellMeasurements& now = dried.metrics.one_cell();
  const double factor = law::WaterLoss::from(p).fluid_mass_factor(0.97);
  EXPECT_NEAR(now.fluid.total_mass / fresh.fluid.total_mass, factor, 1e-12);
  EXPECT_NEAR(dried.osmotic / (p.osmotic_potential / 0.97), 1.0, 1e-12);
  const double layer = fresh.wall.volume - fresh.fluid.volume;
  const auto eos = law::TaitEos::from(p);
  const auto room_left = [&](double P) {  // wall volume at P less what the fluid needs at P
    const double stretch = membrane_stretch(p, P) / membrane_stretch(p, p.turgor);
    const double rho = eos.rho0 * std::pow((P - p.turgor) / eos.K + 1.0, 1.0 / eos.n);
    return fresh.wall.volume * stretch * stretch * stretch - layer - now.fluid.total_mass / rho;
  };
  double lo = 0.0, hi = p.turgor;
  ASSERT_LT(room_left(lo), 0.0);
  ASSERT_GT(room_left(hi), 0.0);
  for (int it = 0; it < 100; ++it) (room_left(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  const double predicted = 0.5 * (lo + hi);
  EXPECT_GT(dried.turgor, 0.0);
  EXPECT_LT(dried.turgor, 0.5 * p.turgor);
  EXPECT_NEAR(dried.turgor / predicted, 1.0, 0.03) << "simulated " << dried.turgor << " Pa, predicted " << predicted;
  // the fluid fills the room the wall leaves it, and the wall carries the turgor
  EXPECT_NEAR((now.wall.volume - layer) / now.fluid.volume, 1.0, 2e-3);
  EXPECT_LT(std::abs(now.consistency.mce), 0.01);
  EXPECT_NEAR(now.fluid.mean_pressure / dried.turgor, 1.0, 0.01);
}
