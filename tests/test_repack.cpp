// Re-packing the fluid into the wall as it stands (procedure.fluid_repack_iterations,
// run/repack.hpp), and the measurement of a state that blew up.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "analysis/metrics.hpp"
#include "config/params.hpp"
#include "physics/summation_density.hpp"
#include "run/procedure.hpp"
#include "run/repack.hpp"
#include "run/setup.hpp"
#include "run/simulation.hpp"

using namespace celldry;

namespace {

/// The fluid's volume sum m/rho over the volume inside the wall, the densities summed afresh from
/// the positions against the wall as it stands (not the State's stored densities).
double fluid_share(const Model& m, const State& s) {
  const std::vector<Vec3> normal = law::vertex_normals(s.xw, m.top);
  const std::vector<double> curvature = law::vertex_curvatures(s.xw, m.top, normal);
  const double h = s.cells[0].h;
  const auto planes = law::wall_planes(s.xf, s.xw, normal, curvature, h);
  const std::vector<double> rho = law::summation_density(s.xf, s.mass, planes, h);
  double volume = 0;
  for (std::size_t i = 0; i < rho.size(); ++i) volume += s.mass[i] / rho[i];
  return volume / wall_geometry(m, s, 0).volume;
}

/// The coarse carrot with its initial fluid packed into the wall and the re-packing on.
void packed_carrot(Model& m, State& s) {
  initialise(load_params("carrot", {"fluid.density_method=summation", "procedure.fluid_packing_iterations=300",
                                    "procedure.fluid_repack_iterations=300"}),
             Resolution::Coarse, m, s);
}

}  // namespace

TEST(Repack, TheFluidFillsAWallThatMovedAwayFromItAtTheReferenceDensity) {
  // coarse carrot, its initial fluid packed into the wall; then the wall moves out by 3% in
  // radius, as the fresh carrot's wall inflates under its turgor (D = 1.028 D0), and the fluid is
  // left behind: its share of the cell falls by about 1 - 1/1.03^3 = 8.5%. Packed again, it fills
  // the larger wall as it filled the first, every particle at rho0 and at rest.
  Model m;
  State s;
  packed_carrot(m, s);
  const double packed = fluid_share(m, s);
  const Vec3 centre = m.cells[0].centre;
  for (Vec3& x : s.xw) x = centre + (x - centre) * 1.03;
  for (Vec3& v : s.vf) v = Vec3{1e-3, 0, 0};
  const double left_behind = fluid_share(m, s);
  EXPECT_LT(left_behind, packed - 0.05) << packed;
  State again = s;
  repack_fluid(m, s, 300);
  const double refilled = fluid_share(m, s);
  EXPECT_NEAR(refilled / packed, 1.0, 0.01) << "packed " << packed << ", left behind " << left_behind;
  double worst = 0;
  for (std::size_t i = 0; i < s.rho.size(); ++i) worst = std::max(worst, std::abs(s.rho[i] / m.p.density - 1.0));
  EXPECT_LT(worst, 1e-8);
  for (const Vec3& v : s.vf) EXPECT_EQ(norm(v), 0.0);
  // every particle inside the wall, at least half the gap r0 from its mirror
  const std::vector<Vec3> normal = law::vertex_normals(s.xw, m.top);
  const std::vector<double> curvature = law::vertex_curvatures(s.xw, m.top, normal);
  const auto planes = law::wall_planes(s.xf, s.xw, normal, curvature, s.cells[0].h);
  const double gap = 0.5 * m.p.gap_over_spacing * m.cells[0].fluid_spacing;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < planes.size(); ++i)
    if (planes[i].found) nearest = std::min(nearest, planes[i].signed_depth(s.xf[i]));
  EXPECT_GT(nearest, gap * (1 - 1e-9));
  // serial and deterministic: the same state packs to the same bits
  repack_fluid(m, again, 300);
  ASSERT_EQ(again.xf.size(), s.xf.size());
  for (std::size_t i = 0; i < s.xf.size(); ++i) {
    EXPECT_EQ(again.xf[i].x, s.xf[i].x);
    EXPECT_EQ(again.xf[i].y, s.xf[i].y);
    EXPECT_EQ(again.xf[i].z, s.xf[i].z);
  }
  EXPECT_EQ(again.mass, s.mass);
}

TEST(Repack, IsDoneOnceAtTheEndOfTheFirstDampedStageAndTheSteadyWindowStartsAfterIt) {
  // coarse carrot, fresh: the wall inflates away from the packed fluid; the state ends steady,
  // packed again once, with only samples since the re-packing in its steady window
  Model m;
  State s;
  packed_carrot(m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  const RunOutcome out = sim.run_to_steady();
  ASSERT_TRUE(out.steady) << out.message;
  const State& end = sim.state();
  ASSERT_GT(end.repacked_at, 0.0);
  EXPECT_EQ(out.repacked_at, end.repacked_at);  // summary.json's fluid_repacked_at_s
  EXPECT_LT(end.repacked_at, out.damping_off_at);
  EXPECT_GE(out.damping_off_at - end.repacked_at, m.p.relaxation_window * (1 - 1e-9));
  const double share = measure(sim).one_cell().fluid.volume / measure(sim).one_cell().wall.volume;
  // measured 0.9525; the same state without the re-packing keeps 0.880 (docs/model-choices.md)
  EXPECT_GT(share, 0.94);
}

TEST(Repack, ASimulationToldNotToPackAgainKeepsItsFluid) {
  // Simulation::set_fluid_repacking(false), as the compression test's plates' steps run: the same
  // state as above ends steady without a re-packing, its fluid left where the run put it
  Model m;
  State s;
  packed_carrot(m, s);
  Simulation sim(m, s);
  sim.set_fluid_repacking(false);
  sim.set_moisture(1.0);
  const RunOutcome out = sim.run_to_steady();
  ASSERT_TRUE(out.steady) << out.message;
  EXPECT_LT(out.repacked_at, 0.0);
  EXPECT_LT(sim.state().repacked_at, 0.0);
  const Measurements mm = measure(sim);
  // the inflation gap the re-packing closes (0.880 at coarse resolution, docs/model-choices.md)
  EXPECT_LT(mm.one_cell().fluid.volume / mm.one_cell().wall.volume, 0.92);
}

TEST(Procedure, AStateThatBlewUpIsMeasuredWithoutANeighbourSearchOverItsSpread) {
  // the last state of a run that blew up: a wall particle a metre away would need a list of the
  // wall's sites over 1e13 cells; the fluid's consistency is left unmeasured (NaN) and the other
  // measurements stand
  Model m;
  State s;
  initialise(load_params("apple", {}), Resolution::Coarse, m, s);
  Simulation sim(m, s);
  // two wall particles thrown to opposite sides keep the centroid, and a compressed fluid carries
  // the pressure whose passing to the wall the consistency measures
  State& blown = sim.mutable_state();
  blown.xw[0] = m.cells[0].centre + Vec3{1.0, 1.0, 1.0};
  blown.xw[1] = m.cells[0].centre - Vec3{1.0, 1.0, 1.0};
  for (double& rho : blown.rho) rho *= 1.01;
  Measurements mm;
  ASSERT_NO_THROW(mm = measure(sim));
  EXPECT_TRUE(std::isnan(mm.one_cell().fluid_consistency.bulk_density));
  EXPECT_TRUE(std::isfinite(mm.one_cell().wall.volume));
}
