// The Voronoi tissue geometry (geometry/voronoi.hpp, run/tissue.hpp voronoi_tissue): the cells'
// half-spaces on a lattice with a known answer, the rounded surface's level, gradient and ray cast
// against closed forms, the Delaunay flips, and a block's cells: closed Delaunay meshes, the
// porosity asked for, the fluid the gap inside the wall, the cells the contact distance apart,
// reproducible bits, and the refusal of a porosity the gaps already exceed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "config/params.hpp"
#include "core/error.hpp"
#include "geometry/initial.hpp"
#include "geometry/packing.hpp"
#include "geometry/voronoi.hpp"
#include "neighbours/cell_list.hpp"
#include "run/tissue.hpp"
#include "test_util.hpp"

using namespace celldry;

namespace {

/// The cube [-h, h]^3 as half-spaces.
std::vector<HalfSpace> cube(double h) {
  return {{{1, 0, 0}, h}, {{-1, 0, 0}, h}, {{0, 1, 0}, h}, {{0, -1, 0}, h}, {{0, 0, 1}, h}, {{0, 0, -1}, h}};
}

/// Whether two half-space lists hold the same planes (in any order), to 1e-12 of `length`.
bool same_planes(std::vector<HalfSpace> a, std::vector<HalfSpace> b, double length) {
  if (a.size() != b.size()) return false;
  for (const HalfSpace& h : a) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const HalfSpace& g) {
      return norm(g.n - h.n) < 1e-12 && std::abs(g.d - h.d) < 1e-12 * length;
    });
    if (it == b.end()) return false;
    b.erase(it);
  }
  return true;
}

}  // namespace

TEST(Voronoi, ASeedOfAnUnjitteredLatticeHasTheCubeOfItsSixNeighbours) {
  // 3 x 3 x 3 seeds, spacing a, in the box half a spacing beyond them; faces g apart
  const double a = 100e-6, g = 10e-6;
  std::vector<Vec3> seeds;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) seeds.push_back(Vec3{i * a, j * a, k * a});
  const Vec3 lo{-0.5 * a, -0.5 * a, -0.5 * a}, hi{2.5 * a, 2.5 * a, 2.5 * a};
  const auto cells = voronoi_cells(seeds, lo, hi, g);
  ASSERT_EQ(cells.size(), 27u);
  // the centre cell: its six neighbours' bisectors, each g/2 nearer; the 20 others are redundant
  EXPECT_TRUE(same_planes(cells[13], cube(0.5 * a - 0.5 * g), a));
  // a corner cell: three bisectors (moved) and three box faces (not moved)
  const std::vector<HalfSpace> corner = {{{1, 0, 0}, 0.5 * a - 0.5 * g}, {{0, 1, 0}, 0.5 * a - 0.5 * g},
                                         {{0, 0, 1}, 0.5 * a - 0.5 * g}, {{-1, 0, 0}, 0.5 * a},
                                         {{0, -1, 0}, 0.5 * a},            {{0, 0, -1}, 0.5 * a}};
  EXPECT_TRUE(same_planes(cells[0], corner, a));
}

TEST(Voronoi, TheRoundedSurfaceIsThePolytopeWithoutSoftnessAndPulledInWithIt) {
  const double h = 50e-6;
  const RoundedPolytope sharp{cube(h), 0.0};
  const Vec3 x{1, 0, 0}, diagonal = Vec3{1, 1, 1} / std::sqrt(3.0);
  EXPECT_NEAR(sharp.distance_along(Vec3{}, x), h, 1e-12 * h);
  EXPECT_NEAR(sharp.distance_along(Vec3{}, diagonal), h * std::sqrt(3.0), 1e-12 * h);
  // with softness l, on the x axis: l log(e^((t-h)/l) + e^((-t-h)/l) + 4 e^(-h/l)) = 0, so
  // e^((t-h)/l) = 1 - 4 e^(-h/l) - e^((-t-h)/l): t just inside h; on the diagonal three planes
  // are equal, 3 e^((t/sqrt3 - h)/l) + 3 e^((-t/sqrt3 - h)/l) = 1: t/sqrt3 = h - l log 3 nearly
  const double l = 5e-6;
  const RoundedPolytope round{cube(h), l};
  const double tx = round.distance_along(Vec3{}, x);
  EXPECT_NEAR(std::exp((tx - h) / l), 1.0 - 4.0 * std::exp(-h / l) - std::exp((-tx - h) / l), 1e-12);
  const double td = round.distance_along(Vec3{}, diagonal) / std::sqrt(3.0);
  EXPECT_NEAR(3.0 * std::exp((td - h) / l) + 3.0 * std::exp((-td - h) / l), 1.0, 1e-12);
  EXPECT_NEAR(td, h - l * std::log(3.0), 1e-6 * h);
  // from an off-centre point too, and the level is zero there
  const Vec3 from{10e-6, -20e-6, 5e-6}, u = Vec3{0.3, 0.8, -0.5} / norm(Vec3{0.3, 0.8, -0.5});
  EXPECT_NEAR(round.level(from + u * round.distance_along(from, u)), 0.0, 1e-12 * h);
}

TEST(Voronoi, TheGradientIsTheLevelsDerivativeAndAtMostOne) {
  const RoundedPolytope shape{{{{0.6, 0.8, 0}, 40e-6}, {{-1, 0, 0}, 35e-6}, {{0, -0.6, 0.8}, 45e-6},
                               {{0, 0, -1}, 30e-6}, {{0, 1, 0}, 50e-6}, {{0.48, -0.6, -0.64}, 38e-6}},
                              4e-6};
  for (const Vec3& x : {Vec3{30e-6, 10e-6, 0}, Vec3{-30e-6, -20e-6, 25e-6}, Vec3{5e-6, 45e-6, -25e-6}}) {
    const Vec3 g = shape.gradient(x);
    EXPECT_LE(norm(g), 1.0 + 1e-15);
    for (int axis = 0; axis < 3; ++axis) {
      const auto f = [&](double v) {
        Vec3 y = x;
        (axis == 0 ? y.x : axis == 1 ? y.y : y.z) = v;
        return shape.level(y);
      };
      const double v0 = axis == 0 ? x.x : axis == 1 ? x.y : x.z, gv = axis == 0 ? g.x : axis == 1 ? g.y : g.z;
      EXPECT_NEAR(gv, celldry::testing::central(f, v0, 1e-9), 1e-6);
    }
  }
}

TEST(Voronoi, AnEdgeWithObtuseOppositeAnglesIsFlippedKeepingTheOrientation) {
  // a flat, thin rhombus split along its long diagonal: the angles opposite it are obtuse
  const std::vector<Vec3> x = {{-1, 0, 0}, {1, 0, 0}, {0, 0.2, 0}, {0, -0.2, 0}};
  std::vector<std::array<int, 3>> tris = {{0, 1, 2}, {1, 0, 3}};  // (a,b,c) and (b,a,d), both +z
  const auto normal_z = [&](const std::array<int, 3>& t) { return cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]).z; };
  EXPECT_GT(normal_z(tris[0]), 0);
  EXPECT_GT(normal_z(tris[1]), 0);
  EXPECT_EQ(flip_to_delaunay(x, tris), 1);
  for (const auto& t : tris) {
    EXPECT_GT(normal_z(t), 0);
    EXPECT_TRUE(std::find(t.begin(), t.end(), 2) != t.end() && std::find(t.begin(), t.end(), 3) != t.end());
  }
  EXPECT_EQ(flip_to_delaunay(x, tris), 0);  // now Delaunay
}

TEST(Voronoi, ABlocksCellsAreClosedDelaunayMeshesWithTheFluidInsideAndThePorosityAskedFor) {
  const Params p = load_params("apple", {"tissue.geometry=voronoi", "tissue.cells_x=2", "tissue.cells_y=2", "tissue.cells_z=1"});
  const VoronoiTissue t = voronoi_tissue(p, Resolution::Coarse);
  ASSERT_EQ(t.cells.size(), 4u);
  EXPECT_NEAR(t.porosity, p.tissue_porosity, 1e-3);
  EXPECT_LT(t.gap_porosity, t.porosity);
  EXPECT_GT(t.softness, 0.0);
  const double dc = contact_distance(p, Resolution::Coarse);
  const double gap = p.gap_over_spacing * t.cells[0].shape->fluid_spacing;
  double mean_volume = 0;
  for (std::size_t c = 0; c < t.cells.size(); ++c) {
    const CellShape& cs = *t.cells[c].shape;
    EXPECT_NO_THROW(build_topology(cs.wall, cs.triangles)) << "cell " << c;  // closed and oriented
    const MeshQuality q = mesh_quality(cs.wall, cs.triangles);
    EXPECT_EQ(q.negative_cotangent, 0) << "cell " << c;
    EXPECT_GT(q.smallest_angle_deg, 20.0) << "cell " << c;
    const auto [volume, area] = mesh_volume_area(cs.wall, cs.triangles);
    EXPECT_NEAR(volume, t.volume[c], 1e-9 * volume);
    mean_volume += volume / static_cast<double>(t.cells.size());
    // every fluid point at least the gap from every wall vertex, and inside the wall: its solid
    // angle over the mesh is 4 pi
    ASSERT_GT(cs.fluid.size(), 100u);
    for (const Vec3& f : cs.fluid) {
      double nearest = 1e300, solid = 0;
      for (const Vec3& w : cs.wall) nearest = std::min(nearest, norm(w - f));
      for (const auto& tri : cs.triangles) {
        const Vec3 a = cs.wall[tri[0]] - f, b = cs.wall[tri[1]] - f, d = cs.wall[tri[2]] - f;
        const double la = norm(a), lb = norm(b), ld = norm(d);
        solid += 2.0 * std::atan2(dot(a, cross(b, d)), la * lb * ld + dot(a, b) * ld + dot(a, d) * lb + dot(b, d) * la);
      }
      ASSERT_GE(nearest, gap * (1 - 1e-9));
      ASSERT_NEAR(solid, 4.0 * std::numbers::pi, 1e-6);
    }
  }
  // the cells' mean volume is the single cell's: (1 - porosity) a^3 = (4/3) pi R0^3 a cell
  EXPECT_NEAR(std::cbrt(3.0 * mean_volume / (4.0 * std::numbers::pi)), p.radius, 0.02 * p.radius);
  // no two cells nearer than the contact distance (their faces lie on parallel planes d_c apart)
  for (std::size_t c = 0; c < t.cells.size(); ++c)
    for (std::size_t e = c + 1; e < t.cells.size(); ++e) {
      double nearest = 1e300;
      for (const Vec3& u : t.cells[c].shape->wall)
        for (const Vec3& v : t.cells[e].shape->wall)
          nearest = std::min(nearest, norm((t.cells[c].centre + u) - (t.cells[e].centre + v)));
      EXPECT_GE(nearest, dc * (1 - 1e-9)) << c << " " << e;
      // the lattice's face neighbours (cells 0-1, 2-3 along x, 0-2, 1-3 along y) face each other
      // across the gap: their nearest vertices about d_c apart, up to a bond length sideways
      const bool faces = e - c == 1 ? c % 2 == 0 : e - c == 2;
      if (faces) {
        EXPECT_LT(nearest, 1.5 * dc) << c << " " << e;
      }
    }
}

TEST(Voronoi, TheSameSeedGivesTheSameBitsAndAnotherSeedOtherCells) {
  const std::vector<std::string> sets = {"tissue.geometry=voronoi", "tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1"};
  const VoronoiTissue a = voronoi_tissue(load_params("apple", sets), Resolution::Coarse);
  const VoronoiTissue b = voronoi_tissue(load_params("apple", sets), Resolution::Coarse);
  auto other_sets = sets;
  other_sets.push_back("seed=2");
  const VoronoiTissue c = voronoi_tissue(load_params("apple", other_sets), Resolution::Coarse);
  for (std::size_t k = 0; k < a.cells.size(); ++k) {
    EXPECT_TRUE(celldry::testing::same_bits(a.cells[k].shape->wall, b.cells[k].shape->wall));
    EXPECT_TRUE(celldry::testing::same_bits(a.cells[k].shape->fluid, b.cells[k].shape->fluid));
    EXPECT_EQ(a.cells[k].centre.x, b.cells[k].centre.x);
    EXPECT_NE(a.cells[k].centre.x, c.cells[k].centre.x);
  }
}

TEST(Voronoi, APorosityBelowTheGapsShareIsRefusedNamingTheKey) {
  const Params p = load_params("apple", {"tissue.geometry=voronoi", "tissue.porosity=0.05"});
  try {
    voronoi_tissue(p, Resolution::Coarse);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("tissue.porosity = 0.05"), std::string::npos) << m;
    EXPECT_NE(m.find("the gaps between the cells' faces alone leave"), std::string::npos) << m;
  }
}

TEST(Voronoi, TheOtherGeometrysKeysAreRefused) {
  EXPECT_THROW(load_params("apple", {"tissue.geometry=voronoi", "tissue.lattice=hexagonal"}), InputError);
  EXPECT_THROW(load_params("apple", {"tissue.lattice=hexagonal"}), InputError);  // Voronoi is the default
  EXPECT_THROW(load_params("apple", {"tissue.geometry=spheres", "tissue.porosity=0.3"}), InputError);
  EXPECT_THROW(load_params("apple", {"tissue.geometry=spheres", "tissue.jitter=0.1"}), InputError);
  EXPECT_NO_THROW(load_params("apple", {"tissue.porosity=0.3", "tissue.jitter=0"}));
  EXPECT_NO_THROW(load_params("apple", {"tissue.geometry=spheres", "tissue.lattice=hexagonal"}));
}

TEST(Voronoi, TheSeedsKeysAreRefusedWhereTheyDoNotApply) {
  EXPECT_THROW(load_params("apple", {"tissue.geometry=spheres", "tissue.seeds=random_packing"}), InputError);
  EXPECT_THROW(load_params("apple", {"tissue.geometry=voronoi", "tissue.radius_cv=0.2"}), InputError);
  EXPECT_THROW(load_params("apple", {"tissue.geometry=voronoi", "tissue.seeds=random_packing", "tissue.jitter=0.1"}),
               InputError);
  EXPECT_THROW(load_params("apple", {"tissue.geometry=voronoi", "tissue.seeds=random_packing", "tissue.radius_cv=0.6"}),
               InputError);
  try {
    load_params("apple", {"tissue.geometry=voronoi", "tissue.radius_cv=0.2"});
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("tissue.radius_cv = 0.2"), std::string::npos) << m;
    EXPECT_NE(m.find("tissue.seeds = random_packing"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(load_params("apple", {"tissue.geometry=voronoi", "tissue.seeds=random_packing", "tissue.radius_cv=0.3"}));
}

TEST(Packing, TheSpheresLieInTheBoxWithoutOverlapAndJam) {
  const Vec3 lo{0, 0, 0}, hi{4, 4, 4};
  for (const double cv : {0.0, 0.25}) {
    const SpherePacking s = random_sphere_packing(64, lo, hi, cv, 3);
    ASSERT_EQ(s.centre.size(), 64u);
    double mean = 0, volume = 0;
    for (double r : s.radius) mean += r / 64.0, volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    EXPECT_LE(largest_overlap(s, lo, hi), 1e-6 * mean) << cv;
    EXPECT_NEAR(s.fraction, volume / 64.0, 1e-12) << cv;
    // jammed: no sphere can grow by 1% alone without an overlap, and the packing is far denser than
    // the 10% it starts from (a random packing of equal spheres in a box of 4 diameters or so)
    EXPECT_GT(s.fraction, 0.45) << cv;
    int free_to_grow = 0;
    for (std::size_t i = 0; i < s.radius.size(); ++i) {
      SpherePacking grown = s;
      grown.radius[i] *= 1.01;
      if (largest_overlap(grown, lo, hi) <= 1e-6 * mean) ++free_to_grow;
    }
    EXPECT_LT(free_to_grow, 16) << cv;  // a few rattlers may be loose
    // the radii's spread is the one asked for, to the sampling error of 64 draws
    double var = 0;
    for (double r : s.radius) var += (r - mean) * (r - mean) / 63.0;
    EXPECT_NEAR(std::sqrt(var) / mean, cv, 0.06) << cv;
  }
}

TEST(Packing, TheSameSeedGivesTheSameBitsAndAnotherSeedAnotherPacking) {
  const Vec3 lo{0, 0, 0}, hi{3, 2, 2};
  const SpherePacking a = random_sphere_packing(12, lo, hi, 0.2, 5), b = random_sphere_packing(12, lo, hi, 0.2, 5),
                      c = random_sphere_packing(12, lo, hi, 0.2, 6);
  EXPECT_TRUE(celldry::testing::same_bits(a.centre, b.centre));
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_NE(a.centre[0].x, c.centre[0].x);
}

TEST(Voronoi, ALaguerreFaceIsTheRadicalPlaneAndEqualRadiiGiveTheVoronoiCells) {
  const std::vector<Vec3> seeds = {{0, 0, 0}, {3, 0, 0}};
  const Vec3 lo{-2, -2, -2}, hi{5, 2, 2};
  const double r0 = 1.2, r1 = 0.7;
  const auto cells = voronoi_cells(seeds, lo, hi, 0.0, {r0, r1});
  // cell 0's face towards seed 1: the radical plane x = (d^2 + r0^2 - r1^2) / (2d), where a point
  // has the same power |x - s|^2 - r^2 about both spheres
  const double at = (9.0 + r0 * r0 - r1 * r1) / 6.0;
  bool found = false;
  for (const HalfSpace& h : cells[0])
    if (h.n.x > 0.5) {
      found = true;
      EXPECT_NEAR(h.d, at, 1e-12);
      const Vec3 x{at, 0.3, -0.4};
      EXPECT_NEAR(norm2(x - seeds[0]) - r0 * r0, norm2(x - seeds[1]) - r1 * r1, 1e-12);
    }
  EXPECT_TRUE(found);
  // the larger sphere's cell is the larger; equal radii give the bisector, bit for bit
  EXPECT_GT(at, 1.5);
  const auto equal = voronoi_cells(seeds, lo, hi, 0.1, {1.0, 1.0}), plain = voronoi_cells(seeds, lo, hi, 0.1);
  ASSERT_EQ(equal.size(), plain.size());
  for (std::size_t c = 0; c < equal.size(); ++c) {
    ASSERT_EQ(equal[c].size(), plain[c].size());
    for (std::size_t k = 0; k < equal[c].size(); ++k) EXPECT_EQ(equal[c][k].d, plain[c][k].d);
  }
}

TEST(Voronoi, ARandomPackingsLargerSpheresMakeTheLargerCells) {
  const std::vector<std::string> base = {"tissue.geometry=voronoi", "tissue.seeds=random_packing", "tissue.cells_x=3",
                                         "tissue.cells_y=3", "tissue.cells_z=2"};
  auto varied_sets = base;
  varied_sets.push_back("tissue.radius_cv=0.25");
  const Params p = load_params("apple", varied_sets);
  const VoronoiTissue t = voronoi_tissue(p, Resolution::Coarse);
  ASSERT_EQ(t.cells.size(), 18u);
  ASSERT_EQ(t.packing.radius.size(), 18u);
  EXPECT_NEAR(t.porosity, p.tissue_porosity, 1e-3);
  for (const auto& c : t.cells) EXPECT_NO_THROW(build_topology(c.shape->wall, c.shape->triangles));
  // the rank correlation of the spheres' radii with the cells' volumes (Spearman's rho)
  const auto ranks = [](const std::vector<double>& v) {
    std::vector<int> order(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return v[a] < v[b]; });
    std::vector<double> rank(v.size());
    for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = static_cast<double>(k);
    return rank;
  };
  const auto rr = ranks(t.packing.radius), rv = ranks(t.volume);
  double d2 = 0;
  for (std::size_t i = 0; i < rr.size(); ++i) d2 += (rr[i] - rv[i]) * (rr[i] - rv[i]);
  const double n = static_cast<double>(rr.size()), rho = 1.0 - 6.0 * d2 / (n * (n * n - 1.0));
  EXPECT_GT(rho, 0.7);
  // and the cells spread more in size than those of the packing of equal spheres
  const auto cv_of = [](const std::vector<double>& volume) {
    std::vector<double> r;
    for (double v : volume) r.push_back(std::cbrt(v));
    double m = 0, s = 0;
    for (double x : r) m += x / static_cast<double>(r.size());
    for (double x : r) s += (x - m) * (x - m) / static_cast<double>(r.size() - 1);
    return std::sqrt(s) / m;
  };
  const VoronoiTissue equal = voronoi_tissue(load_params("apple", base), Resolution::Coarse);
  EXPECT_GT(cv_of(t.volume), 1.5 * cv_of(equal.volume));
}
