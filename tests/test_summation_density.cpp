// The summation density (physics/summation_density.hpp) and the initial fluid packing
// (physics/fluid_packing.hpp): closed forms of the wall's kernel share gamma, the half-space
// lattice sum it stands for, and the packed fluid's concentration.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/params.hpp"
#include "physics/fluid_packing.hpp"
#include "physics/sph_kernel.hpp"
#include "physics/summation_density.hpp"
#include "run/setup.hpp"

using namespace celldry;

TEST(WallPlane, ImagesAreReflectionsAcrossTheTangentPlane) {
  const law::WallPlane plane{Vec3{0, 0, 1}, Vec3{0, 0, 1}, true};
  EXPECT_DOUBLE_EQ(plane.depth(Vec3{3, -2, 0.25}), 0.75);
  const Vec3 image = plane.image(Vec3{3, -2, 0.25});
  EXPECT_DOUBLE_EQ(image.x, 3.0);
  EXPECT_DOUBLE_EQ(image.y, -2.0);
  EXPECT_DOUBLE_EQ(image.z, 1.75);
  EXPECT_EQ(plane.depth(Vec3{0, 0, 2}), 0.0);  // past the plane: its own image
  EXPECT_EQ(plane.image(Vec3{0, 0, 2}).z, 2.0);
  // the wall particles within 2h, weighted; walls facing each other: the nearest particle's plane,
  // the lower index on a tie
  const std::vector<Vec3> xw{{0, 0, 5}, {0, 0, 1}, {0, 0, -1}};
  const std::vector<Vec3> n{{0, 0, 1}, {0, 0, 1}, {0, 0, -1}};
  const std::vector<int> all{2, 1, 0};
  const law::WallPlane facing = law::nearest_wall_plane(Vec3{}, all, xw.data(), n.data(), nullptr, 1.0);
  EXPECT_EQ(facing.point.z, 1.0);
  EXPECT_EQ(facing.vertex, 1);
  EXPECT_FALSE(law::nearest_wall_plane(Vec3{}, all, xw.data(), n.data(), nullptr, 0.4).found);
}

TEST(SummationDensity, TheOwnImageAddsTheKernelAtTwiceTheDepth) {
  const double h = 1.3, m = 2.0;
  const law::WallPlane plane{Vec3{0, 0, 1}, Vec3{0, 0, 1}, true};
  EXPECT_DOUBLE_EQ(law::SummationDensity::self(m, Vec3{0, 0, 0.5}, plane, h),
                   m * (law::CubicSpline::W(0, h) + law::CubicSpline::W(1.0, h)));
  EXPECT_DOUBLE_EQ(law::SummationDensity::self(m, Vec3{}, law::WallPlane{}, h), m * law::CubicSpline::W(0, h));
  // a neighbour's weight: its own kernel plus its image's (x_j = (1, 0, 0.5), image (1, 0, 1.5))
  const Vec3 xi{0, 0, 0.5}, xj{1, 0, 0.5};
  const double W = law::CubicSpline::W(1.0, h);
  EXPECT_DOUBLE_EQ(law::SummationDensity::weight(W, xi, xj, plane, h), W + law::CubicSpline::W(std::sqrt(2.0), h));
}

TEST(SummationDensity, AHalfLatticeAtHalfASpacingFromAPlaneWallIsUniform) {
  // a cubic lattice filling z < 0 up to a wall at z = 0, its top layer at z = -dx/2: with the
  // images every point's summation density is the bulk's (the images are the missing layers),
  // without them the top layer loses a tenth of it
  const double dx = 1.0, h = 0.87 * dx, m = 1000.0 * dx * dx * dx;
  std::vector<Vec3> x;
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j)
      for (int k = -8; k <= 0; ++k) x.push_back(Vec3{i * dx, j * dx, (k - 0.5) * dx});
  const law::WallPlane wall{Vec3{}, Vec3{0, 0, 1}, true};
  std::vector<law::WallPlane> planes(x.size()), none(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    if (-x[i].z < 2 * h) planes[i] = wall;
  const std::vector<double> masses(x.size(), m);
  const auto with = law::summation_density(x, masses, planes, h);
  const auto without = law::summation_density(x, masses, none, h);
  double bulk = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::abs(x[i].x) < 0.1 && std::abs(x[i].y) < 0.1 && std::abs(x[i].z + 4.5) < 0.1) bulk = with[i];
  ASSERT_GT(bulk, 0);
  int checked = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::abs(x[i].x) > 5 || std::abs(x[i].y) > 5 || x[i].z < -5) continue;  // away from the block's other faces
    ++checked;
    EXPECT_NEAR(with[i] / bulk, 1.0, 1e-12) << "z = " << x[i].z;
    if (x[i].z > -1) {
      EXPECT_LT(without[i] / bulk, 0.95);
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(SummationDensity, MassesForTheDensityReachItEverywhere) {
  Model m;
  State s;
  Params p = load_params("apple");
  p.density_method = DensityMethod::summation;
  initialise(p, Resolution::Coarse, m, s);
  for (int i = 0; i < s.n_fluid(); ++i) EXPECT_NEAR(s.rho[i] / p.density, 1.0, 1e-8) << i;
}

TEST(FluidPacking, FillsTheCellAndEvensTheConcentration) {
  // the coarse apple's clipped cubic lattice leaves gaps between its corners and the wall; packed,
  // the particles spread to the wall (the fluid's mass sum then fills nearly the whole sphere)
  // and their concentration is more even (measured with the curved mirror: mass sum / rho0 over
  // the sphere 0.817 -> 0.947 after 300 iterations; with a flat mirror at the nearest wall
  // particle, celldry 0.6.0, 0.975: the masses made up for the lens its images missed)
  Params p = load_params("apple");
  p.density_method = DensityMethod::summation;
  const auto build = [&](int iterations) {
    p.fluid_packing = iterations;
    auto out = std::make_pair(Model{}, State{});
    initialise(p, Resolution::Coarse, out.first, out.second);
    return out;
  };
  const auto fill = [&](const Model& m, const State& s) {
    double total = 0;
    for (double mass : s.mass) total += mass;
    const double R0 = m.cells[0].R0;
    return total / p.density / (4.0 / 3.0 * std::numbers::pi * R0 * R0 * R0);
  };
  const auto [m0, s0] = build(0);
  const auto [m1, s1] = build(300);
  const CellModel& c = m1.cells[0];
  EXPECT_LT(c.packing_rms_after, 0.7 * c.packing_rms_before);
  EXPECT_LT(c.packing_max_after, c.packing_max_before);
  EXPECT_LT(fill(m0, s0), 0.85);
  EXPECT_GT(fill(m1, s1), 0.93);
  EXPECT_LT(fill(m1, s1), 1.0);
  // no particle left the cell, or came nearer to the wall than half the gap
  for (const Vec3& x : s1.xf) EXPECT_LT(norm(x), c.R0 - 0.5 * c.r0 + 1e-12);
}
