// Initial geometry (docs/model.md, section 3): closed wall mesh with exactly n_w vertices; fluid lattice;
// the winding number of a closed mesh counted along a ray (geometry/inside.hpp) against the solid-angle sum.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "geometry/initial.hpp"
#include "geometry/inside.hpp"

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

namespace {

/// The octahedron |x| + |y| + |z| = 1, outward: its vertex and edge shadows lie on the axes, where
/// a ray along z passes exactly through them.
void octahedron(std::vector<Vec3>& x, std::vector<std::array<int, 3>>& tris) {
  x = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  tris.clear();
  for (int sx : {0, 1})
    for (int sy : {2, 3})
      for (int sz : {4, 5}) {
        std::array<int, 3> t{sx, sy, sz};
        const Vec3 n = cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]);
        if (dot(n, x[t[0]] + x[t[1]] + x[t[2]]) < 0) std::swap(t[1], t[2]);
        tris.push_back(t);
      }
}

int rounded(double w) { return static_cast<int>(std::lround(w)); }

}  // namespace

TEST(Winding, TheCountedWindingNumberIsTheSolidAngleSumsIntegerForADentedMesh) {
  // a sphere mesh with a bumpy radius and a deep dent, so that a ray along z crosses it up to
  // four times
  std::vector<Vec3> x = sphere_points(600, 3);
  const auto tris = convex_hull_triangles(x);
  for (Vec3& v : x) {
    const double r = 1.0 + 0.1 * std::sin(5 * v.x) * std::cos(3 * v.y) - 0.6 * std::exp(-8 * (v.x * v.x + v.y * v.y)) * (v.z > 0);
    v = v * r;
  }
  const SurfaceWinding surface(x, tris.data(), tris.data() + tris.size());
  std::mt19937_64 random(12345);
  int inside = 0, tested = 0;
  for (int k = 0; k < 4000; ++k) {
    double u[3];
    for (double& v : u) v = 2.4 * (static_cast<double>(random() >> 11) * 0x1.0p-53) - 1.2;
    const Vec3 p{u[0], u[1], u[2]};
    const double reference = solid_angle_winding(p, x, tris.data(), tris.data() + tris.size());
    if (std::abs(reference - std::round(reference)) > 1e-6) continue;  // on the surface
    ++tested;
    EXPECT_EQ(surface.winding(p), rounded(reference)) << p.x << " " << p.y << " " << p.z;
    inside += surface.winding(p);
  }
  EXPECT_GT(tested, 3900);
  EXPECT_GT(inside, 600);  // the test reaches both sides
  EXPECT_LT(inside, tested - 600);
  // inside the dent (above the dented wall, below the sphere's top): outside the cell
  EXPECT_EQ(surface.winding(Vec3{0.01, 0.02, 0.9}), 0);
  EXPECT_EQ(surface.winding(Vec3{0.01, 0.02, 0.1}), 1);
}

TEST(Winding, ARayThroughAVertexOrAnEdgeIsCountedOnce) {
  std::vector<Vec3> x;
  std::vector<std::array<int, 3>> tris;
  octahedron(x, tris);
  const SurfaceWinding surface(x, tris.data(), tris.data() + tris.size());
  // through the top and bottom vertices, where four triangles meet
  EXPECT_EQ(surface.winding(Vec3{0, 0, 0}), 1);
  EXPECT_EQ(surface.winding(Vec3{0, 0, -0.99}), 1);
  EXPECT_EQ(surface.winding(Vec3{0, 0, 0.99}), 1);
  EXPECT_EQ(surface.winding(Vec3{0, 0, -1.01}), 0);  // below the box: 0 without a test
  // through the shadows of edges on the axes, each shared by an upper and a lower triangle's shadow
  for (const Vec3& p : {Vec3{0.5, 0, 0}, Vec3{-0.3, 0, 0.2}, Vec3{0, 0.7, -0.1}, Vec3{0, -0.25, 0}, Vec3{0.5, 0, -0.45}})
    EXPECT_EQ(surface.winding(p), 1) << p.x << " " << p.y << " " << p.z;
  // below the surface, the ray crosses both halves through edges: 0
  for (const Vec3& p : {Vec3{0.5, 0, -0.6}, Vec3{0, 0.2, -0.85}, Vec3{0, -0.5, -3}})
    EXPECT_EQ(surface.winding(p), 0) << p.x << " " << p.y << " " << p.z;
  // grazing the silhouette: the shadow on the equator's edge (1,0,0)-(0,1,0), which an upper and a
  // lower triangle share with opposite turns
  for (const Vec3& p : {Vec3{0.5, 0.5, -0.5}, Vec3{0.3, 0.7, -2}, Vec3{-0.25, -0.75, -0.1}})
    EXPECT_EQ(surface.winding(p), 0) << p.x << " " << p.y << " " << p.z;
}

TEST(Winding, AFoldedSurfaceWindsTwiceAndAnInvertedOneBackwards) {
  std::vector<Vec3> x;
  std::vector<std::array<int, 3>> tris;
  octahedron(x, tris);
  // the same octahedron at half the size, as more triangles of the same surface list
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) x.push_back(x[i] * 0.5);
  const std::size_t nt = tris.size();
  for (std::size_t k = 0; k < nt; ++k) tris.push_back({tris[k][0] + n, tris[k][1] + n, tris[k][2] + n});
  const SurfaceWinding twice(x, tris.data(), tris.data() + tris.size());
  EXPECT_EQ(twice.winding(Vec3{0.05, 0.1, 0}), 2);
  EXPECT_EQ(twice.winding(Vec3{0.05, 0.1, 0.7}), 1);
  // turned inside out
  std::vector<std::array<int, 3>> inverted(tris.begin(), tris.begin() + static_cast<long>(nt));
  for (auto& t : inverted) std::swap(t[1], t[2]);
  EXPECT_EQ(SurfaceWinding(x, inverted.data(), inverted.data() + inverted.size()).winding(Vec3{0.05, 0.1, 0}), -1);
}
