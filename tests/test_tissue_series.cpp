// Tissues dried through their moisture states at coarse resolution (run/tissue.hpp): mirror
// symmetry of two cells, equal cells of a 2x2x2 block, no interpenetration or leak, vanishing
// forces at steady state, and both drying models.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/params.hpp"
#include "run/tissue.hpp"
#include "test_util.hpp"

using namespace celldry;
namespace fs = std::filesystem;

namespace {

TissueResult run(const std::vector<std::string>& sets, const std::vector<double>& states, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("celldry_test_tissue_" + name);
  fs::remove_all(dir);
  SeriesOutput out;
  out.dir = dir.string();
  out.checkpoint_every = 0;
  out.resume = false;
  return write_tissue(load_params("apple", celldry::testing::spheres(sets)), Resolution::Coarse, states, out);
}

/// Every state steady, with no leak, no interpenetration, every cell's net force below the
/// steady criterion and the tissue's total force and torque at rounding level.
void expect_healthy(const TissueResult& r, const Params& p) {
  const double load = p.turgor * 3.141592653589793 * p.radius * p.radius;
  for (const auto& st : r.series.states) {
    SCOPED_TRACE(st.x_over_x0);
    ASSERT_TRUE(st.ok()) << st.outcome.message;
    const TissueMeasurements& t = st.metrics.tissue;
    ASSERT_TRUE(t.present);
    EXPECT_EQ(t.interpenetrating, 0);
    for (const auto& c : st.metrics.cells) EXPECT_EQ(c.leaked_fluid, 0);
    EXPECT_LT(t.largest_net_force, p.steady_net_force_tol * load);
    EXPECT_LT(norm(t.total_force), 1e-9 * load);
    EXPECT_LT(norm(t.total_torque), 1e-9 * load * p.radius);
    EXPECT_LT(std::abs(t.consistency.error), 0.01);  // the tissue's consistency error, like the single cell's MCE
  }
}

}  // namespace

TEST(TissueSeries, TwoEqualCellsInContactAreMirrorImages) {
  const std::vector<std::string> sets = {"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1"};
  const TissueResult r = run(sets, {1.0, 0.1}, "mirror");
  expect_healthy(r, load_params("apple", sets));
  const double spacing = 2 * load_params("apple").radius + contact_distance(load_params("apple"), Resolution::Coarse);
  for (const auto& st : r.series.states) {
    SCOPED_TRACE(st.x_over_x0);
    const auto &a = st.metrics.cells[0], &b = st.metrics.cells[1];
    // cell 1 is cell 0 reflected in the plane x = spacing / 2
    EXPECT_NEAR(a.wall.centroid.x + b.wall.centroid.x, spacing, 1e-3 * 75e-6);
    EXPECT_NEAR(a.wall.centroid.y, b.wall.centroid.y, 1e-3 * 75e-6);
    EXPECT_NEAR(a.wall.centroid.z, b.wall.centroid.z, 1e-3 * 75e-6);
    EXPECT_NEAR(b.wall.volume / a.wall.volume, 1.0, 1e-4);
    EXPECT_NEAR(b.projected.mean.diameter / a.projected.mean.diameter, 1.0, 1e-4);
  }
}

TEST(TissueSeries, EveryCellOfA2x2x2BlockShrinksAlike) {
  const std::vector<std::string> sets = {"tissue.cells_x=2", "tissue.cells_y=2", "tissue.cells_z=2"};
  const TissueResult r = run(sets, {1.0, 0.5, 0.1}, "block");
  expect_healthy(r, load_params("apple", sets));
  ASSERT_EQ(r.n_cells, 8);
  for (const auto& st : r.series.states) {
    double lo = 1e9, hi = 0;
    for (std::size_t c = 0; c < 8; ++c) {
      const double d = st.metrics.cells[c].projected.mean.diameter / r.series.fresh.metrics.cells[c].projected.mean.diameter;
      lo = std::min(lo, d), hi = std::max(hi, d);
    }
    EXPECT_LT(hi - lo, 0.01) << st.x_over_x0;
  }
  // the files: one row per state, one per cell and state
  const fs::path dir = fs::temp_directory_path() / "celldry_test_tissue_block";
  for (const auto& [file, rows] : {std::pair{"tissue.csv", 3}, std::pair{"cells.csv", 24}}) {
    std::ifstream in(dir / file);
    ASSERT_TRUE(in) << file;
    std::string line;
    int data = 0;
    while (std::getline(in, line))
      if (!line.empty() && line[0] != '#' && line.rfind("x_over_x0", 0) != 0) ++data;
    EXPECT_EQ(data, rows) << file;
  }
  EXPECT_TRUE(fs::exists(dir / "tissue.json"));
  EXPECT_TRUE(fs::exists(dir / "state_0.1" / "final.xyz"));
}

TEST(TissueSeries, WithoutAdhesionCellsInContactComeToRest) {
  // no middle lamella: contact alone, which only pushes; the cells must settle, not drift apart
  const std::vector<std::string> sets = {"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1", "tissue.adhesion=false"};
  const TissueResult r = run(sets, {1.0}, "no_adhesion");
  expect_healthy(r, load_params("apple", sets));
  const auto& st = r.series.fresh;
  EXPECT_LT(std::abs(st.metrics.cells[0].wall.centroid.x), 5e-6);
}

TEST(TissueSeries, WaterLossDryingRunsInTheTissue) {
  const std::vector<std::string> sets = {"tissue.cells_x=2",
                                         "tissue.cells_y=1",
                                         "tissue.cells_z=1",
                                         "fluid.density_method=summation",
                                         "procedure.fluid_packing_iterations=300",
                                         "procedure.drying=water_loss"};
  const TissueResult r = run(sets, {1.0, 0.95}, "water_loss");
  expect_healthy(r, load_params("apple", sets));
  // the cells hold 0.95 of their water: smaller, their envelope too
  const auto& dry = r.series.states.back().metrics.tissue;
  EXPECT_LT(dry.cells_volume, r.series.fresh.metrics.tissue.cells_volume);
  EXPECT_LT(dry.envelope_volume, r.series.fresh.metrics.tissue.envelope_volume);
}

TEST(TissueSeries, AVoronoiBlockIsHealthyFreshAndDried) {
  // the default tissue: rounded Voronoi cells, flat faces pressed together by the turgor, bonded by
  // the middle lamella from set-up
  const std::vector<std::string> sets = {"tissue.geometry=voronoi", "tissue.cells_x=2", "tissue.cells_y=2",
                                         "tissue.cells_z=1"};
  const TissueResult r = run(sets, {1.0, 0.5}, "voronoi");
  expect_healthy(r, load_params("apple", sets));
  ASSERT_EQ(r.n_cells, 4);
  EXPECT_GT(r.series.fresh.metrics.tissue.contact_pairs, 0);
  // the bonds hold the block together while the turgor inflates it
  EXPECT_GT(r.series.fresh.metrics.tissue.lamella_bonds, 0);
  EXPECT_EQ(r.series.fresh.metrics.tissue.lamella_broken, 0);
  // dried, every cell shrinks (the contraction law), by nearly as much as a single cell
  for (std::size_t c = 0; c < 4; ++c) {
    const double v = r.series.states.back().metrics.cells[c].wall.volume / r.series.fresh.metrics.cells[c].wall.volume;
    EXPECT_LT(v, 0.95) << c;
    EXPECT_GT(v, 0.6) << c;
  }
}
