// Initial geometry (docs/model.md, section 3): closed wall mesh with exactly n_w vertices; fluid lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "geometry/initial.hpp"

using namespace celldry;

TEST(Wall, ClosedOrientedMeshWithEulerCharacteristicTwo) {
  for (int n : {600, 1611, 2067}) {
    auto pts = sphere_points(n, 1);
    ASSERT_EQ(static_cast<int>(pts.size()), n);
    auto tris = convex_hull_triangles(pts);
    WallTopology top = build_topology(pts, tris);
    const long V = n, E = static_cast<long>(top.bonds.size()), F = static_cast<long>(tris.size());
    EXPECT_EQ(V - E + F, 2) << n;
    EXPECT_EQ(E, 3 * V - 6);
    for (const auto& t : tris) {
      const Vec3 N = cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]);
      EXPECT_GT(dot(N, pts[t[0]] + pts[t[1]] + pts[t[2]]), 0.0);  // outward
    }
    // the mesh is even: bond lengths within a narrow band of their mean
    double mean = 0, lo = 1e9, hi = 0;
    for (double l : top.bond_l0) { mean += l; lo = std::min(lo, l); hi = std::max(hi, l); }
    mean /= static_cast<double>(E);
    EXPECT_GT(lo / mean, 0.6);
    EXPECT_LT(hi / mean, 1.4);
  }
}

TEST(Wall, EveryHingeStartsWithItsBondAndEveryVertexSlotPointsBack) {
  // the force evaluation relies on both: hinge k's slots 0 and 1 are bond k's ends, and the
  // vertex -> hinge-slot lists name each vertex's slots exactly once
  auto pts = sphere_points(600, 3);
  WallTopology top = build_topology(pts, convex_hull_triangles(pts));
  ASSERT_EQ(top.hinges.size(), top.bonds.size());
  std::vector<int> seen(4 * top.hinges.size(), 0);
  for (std::size_t k = 0; k < top.bonds.size(); ++k) {
    EXPECT_EQ(top.hinges[k][0], top.bonds[k][0]) << k;
    EXPECT_EQ(top.hinges[k][1], top.bonds[k][1]) << k;
  }
  // entry s nb + k is slot s of hinge k; a vertex's entries are in increasing (hinge, slot) order
  const int nb = static_cast<int>(top.bonds.size());
  for (int v = 0; v < top.n_vertices; ++v) {
    int previous = -1;
    for (int e = top.vertex_hinge_offset[v]; e < top.vertex_hinge_offset[v + 1]; ++e) {
      const int entry = top.vertex_hinge_slot[e], k = entry % nb, slot = entry / nb;
      EXPECT_EQ(top.hinges[k][slot], v);
      EXPECT_GT(4 * k + slot, previous);
      previous = 4 * k + slot;
      ++seen[entry];
    }
  }
  for (int c : seen) EXPECT_EQ(c, 1);
}

TEST(Fluid, LatticeIsStoredInSlabOrder) {
  auto lat = fluid_lattice(3082, 75e-6, 0.5, LatticeKind::cubic);
  for (std::size_t i = 1; i < lat.points.size(); ++i) {
    const Vec3 &p = lat.points[i - 1], &q = lat.points[i];
    EXPECT_TRUE(p.z < q.z || (p.z == q.z && (p.y < q.y || (p.y == q.y && p.x < q.x)))) << i;
  }
}

TEST(Wall, BondAreasAddUpToTheSurface) {
  auto pts = sphere_points(600, 2);
  WallTopology top = build_topology(pts, convex_hull_triangles(pts));
  double area = 0, tri_area = 0;
  for (double a : top.bond_area) area += a;
  for (const auto& t : top.triangles) tri_area += 0.5 * norm(cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]));
  EXPECT_NEAR(area, tri_area, 1e-12);
  EXPECT_NEAR(tri_area, 4 * std::numbers::pi, 0.02 * 4 * std::numbers::pi);
}

TEST(Fluid, LatticeHasExactCountInsideTheGap) {
  for (const LatticeKind kind : {LatticeKind::cubic, LatticeKind::fcc}) {
    const double R = 75e-6;
    auto lat = fluid_lattice(3082, R, 0.5, kind);
    ASSERT_EQ(lat.points.size(), 3082u);
    double rmax = 0;
    for (const auto& p : lat.points) rmax = std::max(rmax, norm(p));
    EXPECT_LE(rmax, R - 0.5 * lat.spacing + 1e-15) << option_name(kind);
    // the lattice fills most of that sphere: spacing close to the filling spacing
    const double fill = std::cbrt(4.0 / 3.0 * std::numbers::pi * std::pow(R - 0.5 * lat.spacing, 3) / 3082);
    EXPECT_NEAR(lat.spacing / fill, 1.0, 0.08) << option_name(kind);
    std::set<std::tuple<double, double, double>> unique;
    for (const auto& p : lat.points) unique.insert({p.x, p.y, p.z});
    EXPECT_EQ(unique.size(), 3082u);
  }
}
