// Shape metrics on analytic shapes (docs/model.md, section 10): the raster outline must give the analytic
// projected area and perimeter of a sphere and an ellipsoid, not depend on position or
// orientation, not grow with particle noise, and see non-convex outlines.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/metrics.hpp"
#include "geometry/initial.hpp"

using namespace celldry;

namespace {
constexpr double kR = 50e-6;
constexpr double kPi = std::numbers::pi;

struct Mesh {
  std::vector<Vec3> x;
  std::vector<std::array<int, 3>> tris;
};

// A triangulated sphere of radius R (vertices on the sphere), scaled per axis to an ellipsoid.
Mesh ellipsoid(double a, double b, double c, int n = 2000) {
  Mesh m;
  m.x = sphere_points(n, 7);
  m.tris = convex_hull_triangles(m.x);
  for (auto& p : m.x) p = Vec3{p.x * a, p.y * b, p.z * c};
  return m;
}

OutlineOptions raster(double pixels_per_radius = 200) {
  OutlineOptions o;
  o.method = OutlineMethod::raster;
  o.pixel = kR / pixels_per_radius;
  return o;
}

// Ramanujan's second approximation of an ellipse's perimeter (relative error ~1e-10 here).
double ellipse_perimeter(double a, double b) {
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return kPi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

Vec3 rotate(const Vec3& p, double ax, double ay, double az) {
  Vec3 q = p;
  q = Vec3{q.x, std::cos(ax) * q.y - std::sin(ax) * q.z, std::sin(ax) * q.y + std::cos(ax) * q.z};
  q = Vec3{std::cos(ay) * q.x + std::sin(ay) * q.z, q.y, -std::sin(ay) * q.x + std::cos(ay) * q.z};
  q = Vec3{std::cos(az) * q.x - std::sin(az) * q.y, std::sin(az) * q.x + std::cos(az) * q.y, q.z};
  return q;
}
}  // namespace

// Tolerances: the mesh's silhouette is an inscribed polygon (2000 vertices: edge ~ 0.085 R), and
// the pixel is R/200, so A and P are within 0.5% of the smooth shape's values.
TEST(Metrics, SphereGivesCircleAreaPerimeterAndRoundness) {
  const Mesh m = ellipsoid(kR, kR, kR);
  const auto pm = projected_metrics(m.x, m.tris, raster());
  for (const auto& v : pm.views) {
    EXPECT_NEAR(v.area / (kPi * kR * kR), 1.0, 5e-3);
    EXPECT_NEAR(v.perimeter / (2 * kPi * kR), 1.0, 5e-3);
    EXPECT_NEAR(v.diameter / (2 * kR), 1.0, 3e-3);
    EXPECT_NEAR(v.roundness, 1.0, 5e-3);
  }
  EXPECT_LT(pm.spread.diameter / pm.mean.diameter, 2e-3);
}

TEST(Metrics, EllipsoidGivesAnalyticProjectedAreaAndPerimeter) {
  const double a = kR, b = 0.7 * kR, c = 0.45 * kR;
  const Mesh m = ellipsoid(a, b, c);
  const auto pm = projected_metrics(m.x, m.tris, raster());
  // view along x sees (b, c); along y (c, a); along z (a, b)
  const double semi[3][2] = {{b, c}, {c, a}, {a, b}};
  for (int k = 0; k < 3; ++k) {
    const double A = kPi * semi[k][0] * semi[k][1];
    const double P = ellipse_perimeter(semi[k][0], semi[k][1]);
    EXPECT_NEAR(pm.views[k].area / A, 1.0, 5e-3) << "view " << k;
    EXPECT_NEAR(pm.views[k].perimeter / P, 1.0, 5e-3) << "view " << k;
    EXPECT_NEAR(pm.views[k].roundness, 4 * kPi * A / (P * P), 5e-3) << "view " << k;
  }
  EXPECT_GT(pm.spread.area, 0.3 * pm.mean.area);  // the views really differ
}

TEST(Metrics, TranslatedOrRotatedCellGivesTheSameMetrics) {
  const Mesh base = ellipsoid(kR, 0.8 * kR, 0.6 * kR);
  const auto ref = projected_metrics(base.x, base.tris, raster());
  // translation: identical up to the pixel grid's offset
  Mesh moved = base;
  for (auto& p : moved.x) p += Vec3{3.3e-4, -1.7e-4, 2.05e-5};
  const auto t = projected_metrics(moved.x, moved.tris, raster());
  EXPECT_NEAR(t.mean.area / ref.mean.area, 1.0, 1e-3);
  EXPECT_NEAR(t.mean.perimeter / ref.mean.perimeter, 1.0, 1e-3);
  // a quarter turn about z exchanges the x and y views: the mean over the views is unchanged
  Mesh turned = base;
  for (auto& p : turned.x) p = Vec3{-p.y, p.x, p.z};
  const auto q = projected_metrics(turned.x, turned.tris, raster());
  EXPECT_NEAR(q.mean.area / ref.mean.area, 1.0, 1e-3);
  EXPECT_NEAR(q.mean.diameter / ref.mean.diameter, 1.0, 1e-3);
  EXPECT_NEAR(q.mean.roundness / ref.mean.roundness, 1.0, 1e-3);
  // a sphere in any orientation
  const Mesh sphere = ellipsoid(kR, kR, kR);
  const auto s0 = projected_metrics(sphere.x, sphere.tris, raster());
  Mesh spun = sphere;
  for (auto& p : spun.x) p = rotate(p, 0.3, 1.1, -0.7);
  const auto s1 = projected_metrics(spun.x, spun.tris, raster());
  EXPECT_NEAR(s1.mean.area / s0.mean.area, 1.0, 2e-3);
  EXPECT_NEAR(s1.mean.perimeter / s0.mean.perimeter, 1.0, 2e-3);
}

// Vertex noise of 0.2% of R (100 nm here, far above a steady state's jitter) makes the silhouette
// itself slightly lumpy; the traced perimeter must follow that outline, not the vertex zigzag:
// it stays within 0.1% of the convex hull's perimeter, and A, P and roundness move < 0.3%.
TEST(Metrics, PerimeterDoesNotGrowWithParticleNoise) {
  Mesh m = ellipsoid(kR, kR, kR);
  const auto clean = projected_metrics(m.x, m.tris, raster());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.002);
  for (auto& p : m.x) p = p * (1.0 + n(rng));
  const auto noisy = projected_metrics(m.x, m.tris, raster());
  OutlineOptions hull;
  hull.method = OutlineMethod::convex_hull;
  const auto noisy_hull = projected_metrics(m.x, m.tris, hull);
  EXPECT_NEAR(noisy.mean.perimeter / noisy_hull.mean.perimeter, 1.0, 1e-3);
  EXPECT_NEAR(noisy.mean.perimeter / clean.mean.perimeter, 1.0, 3e-3);
  EXPECT_NEAR(noisy.mean.area / clean.mean.area, 1.0, 3e-3);
  EXPECT_NEAR(noisy.mean.roundness / clean.mean.roundness, 1.0, 3e-3);
}

TEST(Metrics, RasterSeesNonConvexOutlinesTheConvexHullDoesNot) {
  // two separate spheres side by side: the outline is two discs, not their convex hull
  Mesh a = ellipsoid(kR, kR, kR, 800), two = a;
  for (auto& p : a.x) p += Vec3{0, 3 * kR, 0};
  const int off = static_cast<int>(two.x.size());
  two.x.insert(two.x.end(), a.x.begin(), a.x.end());
  for (auto t : a.tris) two.tris.push_back({t[0] + off, t[1] + off, t[2] + off});
  const auto r = projected_outline(two.x, two.tris, 0, raster());  // view along x: the discs side by side
  EXPECT_NEAR(r.area / (2 * kPi * kR * kR), 1.0, 1e-2);
  EXPECT_NEAR(r.perimeter / (4 * kPi * kR), 1.0, 1e-2);
  OutlineOptions hull;
  hull.method = OutlineMethod::convex_hull;
  const auto h = projected_outline(two.x, two.tris, 0, hull);
  EXPECT_GT(h.area, 1.4 * r.area);  // hull: pi R^2 + 6 R^2 against the discs' 2 pi R^2
}

TEST(Metrics, RasterConvergesWithPixelSize) {
  const Mesh m = ellipsoid(kR, 0.7 * kR, 0.5 * kR);
  const auto coarse = projected_metrics(m.x, m.tris, raster(50));
  const auto fine = projected_metrics(m.x, m.tris, raster(400));
  EXPECT_NEAR(coarse.mean.area / fine.mean.area, 1.0, 2e-3);
  EXPECT_NEAR(coarse.mean.perimeter / fine.mean.perimeter, 1.0, 5e-3);
}

// The coverage image is filled in bands of rows, one per thread: the outline must not depend on
// the thread count (a wobbly ellipsoid, so that every band holds edges).
TEST(Metrics, RasterOutlineIsTheSameForAnyThreadCount) {
  Mesh m = ellipsoid(1.2 * kR, kR, 0.7 * kR);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 0.01 * kR);
  for (auto& p : m.x) p += Vec3{g(rng), g(rng), g(rng)};
  const int before = omp_get_max_threads();
  std::vector<Outline> got;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    for (int axis = 0; axis < 3; ++axis) got.push_back(projected_outline(m.x, m.tris, axis, raster()));
  }
  omp_set_num_threads(before);
  for (std::size_t k = 3; k < got.size(); ++k) {
    EXPECT_EQ(got[k].area, got[k % 3].area) << "view " << k % 3 << ", run " << k / 3;
    EXPECT_EQ(got[k].perimeter, got[k % 3].perimeter) << "view " << k % 3 << ", run " << k / 3;
  }
}

TEST(Metrics, AWallSpreadFarBeyondItsSizeIsNotRasterised) {
  // the last state of a run that blew up: one vertex thrown a million radii away would need a
  // raster of 1e16 pixels; the outline is left empty instead of exhausting the memory
  Mesh m = ellipsoid(kR, kR, kR, 200);
  m.x[0] = Vec3{0, 1e6 * kR, 1e6 * kR};
  const auto r = projected_outline(m.x, m.tris, 0, raster());
  EXPECT_EQ(r.area, 0.0);
  EXPECT_EQ(r.perimeter, 0.0);
}
