// A system of several cells: cells side by side that do not touch each evolve as they would
// alone. The first proof of the N-cell model: per-cell lists, sums, drying states, health checks
// and steady-state criteria do not mix the cells.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "run/procedure.hpp"
#include "run/simulation.hpp"
#include "run/setup.hpp"

using namespace celldry;

namespace {

/// A system of `cells` (presets at coarse resolution) with centres 3 R0 apart along x.
void build(const std::vector<std::string>& cells, Model& m, State& s) {
  std::vector<CellSpec> specs;
  double x = 0;
  for (const auto& name : cells) {
    const Params p = load_params(name);
    specs.push_back({p, Vec3{x, 0, 0}});
    x += 3 * p.radius + 20e-6;
  }
  initialise(specs, Resolution::Coarse, m, s);
}

/// Whether cell c of the system holds the very bits of the single cell's particles.
bool same_bits(const Model& m, const State& s, int c, const State& single) {
  const CellModel& cell = m.cells[c];
  if (std::memcmp(&s.xf[cell.fluid.begin], single.xf.data(), single.xf.size() * sizeof(Vec3)) != 0) return false;
  if (std::memcmp(&s.vf[cell.fluid.begin], single.vf.data(), single.vf.size() * sizeof(Vec3)) != 0) return false;
  if (std::memcmp(&s.rho[cell.fluid.begin], single.rho.data(), single.rho.size() * sizeof(double)) != 0) return false;
  if (std::memcmp(&s.mass[cell.fluid.begin], single.mass.data(), single.mass.size() * sizeof(double)) != 0) return false;
  if (std::memcmp(&s.xw[cell.wall.begin], single.xw.data(), single.xw.size() * sizeof(Vec3)) != 0) return false;
  return std::memcmp(&s.vw[cell.wall.begin], single.vw.data(), single.vw.size() * sizeof(Vec3)) == 0;
}

}  // namespace

TEST(Cells, TheSystemsRangesAndIdsCoverEveryParticleOnce) {
  Model m;
  State s;
  build({"apple", "grape", "apple"}, m, s);
  ASSERT_EQ(m.n_cells(), 3);
  int fluid = 0, wall = 0, bonds = 0, triangles = 0, sites = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    const CellModel& cell = m.cells[c];
    EXPECT_EQ(cell.fluid.begin, fluid);
    EXPECT_EQ(cell.wall.begin, wall);
    EXPECT_EQ(cell.bonds.begin, bonds);
    EXPECT_EQ(cell.triangles.begin, triangles);
    EXPECT_EQ(cell.sites.begin, sites);
    fluid = cell.fluid.end, wall = cell.wall.end, bonds = cell.bonds.end, triangles = cell.triangles.end;
    sites = cell.sites.end;
    for (int i = cell.fluid.begin; i < cell.fluid.end; ++i) ASSERT_EQ(m.fluid_cell[i], c);
    for (int i = cell.wall.begin; i < cell.wall.end; ++i) ASSERT_EQ(m.wall_cell[i], c);
    for (int k = cell.bonds.begin; k < cell.bonds.end; ++k) ASSERT_EQ(m.bond_cell(k), c);  // no bond joins two cells
    for (int k = cell.triangles.begin; k < cell.triangles.end; ++k) ASSERT_EQ(m.triangle_cell(k), c);
  }
  EXPECT_EQ(fluid, s.n_fluid());
  EXPECT_EQ(wall, s.n_wall());
  EXPECT_EQ(bonds, static_cast<int>(m.top.bonds.size()));
  EXPECT_EQ(sites, m.n_sites());
}

TEST(Cells, TheSystemRefusesCellsWithDifferentSystemOptions) {
  Model m;
  State s;
  const std::vector<CellSpec> specs = {{load_params("apple"), Vec3{}},
                                       {load_params("apple", {"steady.window_s=2e-6"}), Vec3{300e-6, 0, 0}}};
  try {
    initialise(specs, Resolution::Coarse, m, s);
    FAIL() << "different steady.window_s accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("steady.window_s"), std::string::npos) << e.what();
  }
}

// The first cell of a system sits where a single cell would and holds the same bits, step for
// step (its neighbour lists, sums and drying state are its own); the second, moved, differs only
// by the rounding of its coordinates.
TEST(Cells, TheFirstOfTwoCellsStepsBitForBitAsASingleCell) {
  Model m1;
  State s1;
  initialise(load_params("apple"), Resolution::Coarse, m1, s1);
  Model m2;
  State s2;
  build({"apple", "apple"}, m2, s2);
  Simulation single(m1, s1), pair(m2, s2);
  single.set_moisture(1.0);
  pair.set_moisture(1.0);
  for (int k = 0; k < 400; ++k) {
    single.step();
    pair.step();
  }
  EXPECT_TRUE(same_bits(pair.model(), pair.state(), 0, single.state()));
  EXPECT_EQ(pair.state().cells[0].h, single.state().cells[0].h);
  // the moved copy: the same motion to rounding
  const CellModel& second = pair.model().cells[1];
  double worst = 0;
  for (int i = 0; i < second.n_wall(); ++i)
    worst = std::max(worst, norm(pair.state().xw[second.wall.begin + i] - second.centre - single.state().xw[i]));
  EXPECT_LT(worst, 1e-9 * second.R0);
}

// Two equal cells apart stop with the single cell (the system is steady when every cell is), and
// each is the single cell: the first bit for bit, the second to the rounding of its moved
// coordinates.
TEST(Cells, TwoEqualCellsApartAreEachTheSingleCellAtItsSteadyState) {
  Model m1;
  State s1;
  initialise(load_params("apple"), Resolution::Coarse, m1, s1);
  const ProcedureResult alone = run_procedure(m1, s1, 0.4);
  ASSERT_TRUE(alone.dried && alone.dried->ok()) << alone.target().outcome.message;
  Model m;
  State s;
  build({"apple", "apple"}, m, s);
  Simulation pair(m, s);
  pair.set_moisture(1.0);
  const RunOutcome fresh = pair.run_to_steady();
  ASSERT_TRUE(fresh.steady) << fresh.message;
  EXPECT_EQ(fresh.steps, alone.fresh.outcome.steps);
  pair.record_fresh_reference();
  pair.set_moisture(0.4);
  const RunOutcome dried = pair.run_to_steady();
  ASSERT_TRUE(dried.steady) << dried.message;
  EXPECT_EQ(dried.steps, alone.dried->outcome.steps);
  const Measurements both = measure(pair);
  const CellMeasurements& a = alone.dried->metrics.one_cell();
  for (int c = 0; c < 2; ++c) {
    SCOPED_TRACE(c);
    const CellMeasurements& b = both.cells[c];
    EXPECT_NEAR(b.projected.mean.diameter / a.projected.mean.diameter, 1.0, 1e-12);
    EXPECT_NEAR(b.wall.volume / a.wall.volume, 1.0, 1e-12);
    EXPECT_NEAR(b.consistency.mce, a.consistency.mce, 1e-10);
    EXPECT_NEAR(b.fluid.mean_pressure / a.fluid.mean_pressure, 1.0, 1e-12);
    EXPECT_EQ(b.leaked_fluid, 0);
  }
  // the first cell: the same bits as the single cell's final state
  Simulation single(m1, s1);
  single.set_moisture(1.0);
  single.run_to_steady();
  single.record_fresh_reference();
  single.set_moisture(0.4);
  single.run_to_steady();
  EXPECT_TRUE(same_bits(pair.model(), pair.state(), 0, single.state()));
}

// Two different cells apart: the system runs until both are steady, so the cell that settles
// first runs on past its own stop; each still reaches its steady state alone to within the
// steady-state tolerances (relaxation.window_s, steady.radius_tol = 2e-5 per window).
TEST(Cells, TwoDifferentCellsApartEachReachTheirOwnSteadyState) {
  Model m;
  State s;
  build({"apple", "grape"}, m, s);
  const ProcedureResult both = run_procedure(m, s, 0.4);
  ASSERT_TRUE(both.fresh.ok()) << both.fresh.outcome.message;
  ASSERT_TRUE(both.dried && both.dried->ok()) << both.target().outcome.message;
  for (int c = 0; c < 2; ++c) {
    const std::string name = c == 0 ? "apple" : "grape";
    SCOPED_TRACE(name);
    Model m1;
    State s1;
    initialise(load_params(name), Resolution::Coarse, m1, s1);
    const ProcedureResult alone = run_procedure(m1, s1, 0.4);
    ASSERT_TRUE(alone.dried && alone.dried->ok());
    const CellMeasurements &a = alone.dried->metrics.one_cell(), &b = both.dried->metrics.cells[c];
    const CellMeasurements &fa = alone.fresh.metrics.one_cell(), &fb = both.fresh.metrics.cells[c];
    EXPECT_NEAR(b.projected.mean.diameter / fb.projected.mean.diameter,
                a.projected.mean.diameter / fa.projected.mean.diameter, 1e-4);
    EXPECT_NEAR(b.wall.volume / fb.wall.volume, a.wall.volume / fa.wall.volume, 3e-4);
    EXPECT_NEAR(b.consistency.mce, a.consistency.mce, 1e-3);
    EXPECT_NEAR(b.fluid.mean_pressure / a.fluid.mean_pressure, 1.0, 1e-4);
    EXPECT_EQ(b.leaked_fluid, 0);
  }
}
