// The fluid's bookkeeping against its particles (physics/consistency.hpp, fluid_consistency): the
// bulk's kernel-summation density and its continuity density.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/params.hpp"
#include "physics/consistency.hpp"
#include "run/setup.hpp"

using namespace celldry;

namespace {
struct Cell {
  Model m;
  State s;
  Cell() { initialise(load_params("apple"), Resolution::Coarse, m, s); }
  WallGeometry wall() const { return wall_geometry(m, s, 0); }
  FluidConsistency check() const { return fluid_consistency(m, s, 0, wall()); }
};
}  // namespace

TEST(FluidConsistency, TheBulkIsTheFluidWithinHalfTheWallRadius) {
  const Cell c;
  const Vec3 o = c.wall().centroid;
  const double r = c.wall().mean_radius;
  int inside = 0;
  double rho = 0;
  for (int i = 0; i < c.s.n_fluid(); ++i)
    if (norm(c.s.xf[i] - o) < 0.5 * r) ++inside, rho += c.s.rho[i];
  const FluidConsistency f = c.check();
  ASSERT_GT(inside, 10);
  EXPECT_EQ(f.bulk_particles, inside);
  EXPECT_NEAR(f.bulk_density, rho / inside, 1e-12 * f.bulk_density);
}

TEST(FluidConsistency, AWideKernelSumsTheWholeFluidMass) {
  // with h far above the cell, W(r, h) = 3 / (2 pi h^3) (2/3 - (r/h)^2 + ...) for every pair:
  // each bulk particle's summation density is the fluid's mass / (pi h^3), to (R/h)^2
  Cell c;
  const double h = 100 * c.wall().mean_radius;
  c.s.cells[0].h = h;
  double mass = 0;
  for (double m : c.s.mass) mass += m;
  const FluidConsistency f = c.check();
  EXPECT_NEAR(f.bulk_summation_density, mass / (std::numbers::pi * h * h * h), 5e-4 * f.bulk_summation_density);
}

TEST(FluidConsistency, TheSummationIsLinearInTheMassesAndIndependentOfTheCarriedDensity) {
  Cell c;
  const FluidConsistency a = c.check();
  for (auto& m : c.s.mass) m *= 2.0;
  for (auto& r : c.s.rho) r *= 1.5;
  const FluidConsistency b = c.check();
  EXPECT_NEAR(b.bulk_summation_density, 2.0 * a.bulk_summation_density, 1e-12 * b.bulk_summation_density);
  EXPECT_NEAR(b.bulk_density, 1.5 * a.bulk_density, 1e-12 * b.bulk_density);
  // the initial lattice at the model's density: the summation agrees to a few percent
  EXPECT_NEAR(a.bulk_summation_density / a.bulk_density, 1.0, 0.05);
}
