// The wall's mirror boundary (physics/wall_images.hpp, coupling.pressure_boundary = mirror) and
// the renormalised pressure gradient (fluid.renormalised_pressure_gradient): the curved mirror's
// closed forms, the wall curvature on the set-up's mesh, the image force's formula, the completed
// kernel of particles next to a plane and a spherical wall, and the pressure the wall takes; the
// batch form of the mirror's pair formulas (physics/mirror_pair.inc) lane by lane against them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <type_traits>
#include <vector>

#include "core/simd.hpp"

#include "config/params.hpp"
#include "physics/sph_kernel.hpp"
#include "physics/summation_density.hpp"
#include "physics/wall_images.hpp"
#include "run/setup.hpp"

using namespace celldry;

// the batch formulas as the force kernels compile them, here over generic batches
namespace celldry::batch_forms {
#include "physics/sph_pair.inc"
#include "physics/mirror_pair.inc"
}  // namespace celldry::batch_forms

namespace {

/// The symmetric SPH pressure force on i from j, for P_i/rho_i^2 = ai and P_j/rho_j^2 = aj.
Vec3 pair_force(double m, double ai, double aj, const Vec3& xi, const Vec3& xj, double h) {
  return law::MirrorPressure::force(m, m, ai, aj, xi, xj, h);
}

/// Concentric Fibonacci shells of points at R - dx/2 - k dx (each about its area / dx^2 points):
/// a fluid that ends half a spacing inside a sphere of radius R, with no lattice staircase.
std::vector<Vec3> spherical_shells(double R, double dx) {
  std::vector<Vec3> x;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (double r = R - 0.5 * dx; r > 0.3 * dx; r -= dx) {
    const int n = std::max(1, static_cast<int>(std::lround(4 * std::numbers::pi * r * r / (dx * dx))));
    for (int k = 0; k < n; ++k) {
      const double z = 1.0 - (k + 0.5) * 2.0 / n, q = std::sqrt(std::max(0.0, 1 - z * z));
      x.push_back(Vec3{q * std::cos(golden * k + 7 * r), q * std::sin(golden * k + 7 * r), z} * r);
    }
  }
  return x;
}

struct SphereLoad {
  double upper_wall = 0;   // z-force on the upper half of the wall (reactions by the imaged particle's side), / (p pi R^2)
  double top_residual = 0; // |SPH + image force| / |SPH force| along the normal, of the particle nearest the top
};

/// A uniform pressure p in the shells' fluid (unit density), the mirror the sphere of radius R
/// (curvature 1/R, or 0: each particle's tangent plane): the force the wall's upper half takes
/// through the images, the reaction of i's force from j's image going to j's side of the cut as
/// the force computation sends it to the wall next to j; with `renormalised` every P/rho^2 divided
/// by the particle's gradient moment, its images included.
SphereLoad sphere_load(double dx, double h_over_dx, bool curved, bool renormalised) {
  const double R = 1.0, h = h_over_dx * dx, m = dx * dx * dx, p = 1.0;
  const std::vector<Vec3> x = spherical_shells(R, dx);
  const std::size_t n = x.size();
  std::vector<law::WallPlane> mirror(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 u = x[i] / norm(x[i]);
    if (norm(x[i]) > R - 2 * h) mirror[i] = law::WallPlane{u * R, u, true, 0, curved ? 1.0 / R : 0.0};
  }
  std::vector<double> a(n, p);
  if (renormalised)
    for (std::size_t i = 0; i < n; ++i) {
      double g = 0;
      for (std::size_t j = 0; j < n; ++j) {
        const double r = norm(x[i] - x[j]);
        if (j != i && r >= 2 * h) continue;
        if (j != i) g += law::gradient_moment(m, r, h);
        if (mirror[i].found) {
          const law::Image im = mirror[i].mirror(x[j]);
          const double ri = norm(x[i] - im.x);
          if (ri > 0) g += law::gradient_moment(m * im.weight, ri, h);
        }
      }
      a[i] = p / g;
    }
  std::size_t top = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(x[i].x) < dx && std::abs(x[i].y) < dx && x[i].z > x[top].z) top = i;
  SphereLoad out;
  Vec3 top_sph{}, top_image{};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i && norm(x[i] - x[j]) >= 2 * h) continue;
      if (j != i && i == top) top_sph += pair_force(m, a[i], a[j], x[i], x[j], h);
      if (!mirror[i].found) continue;
      const law::Image im = mirror[i].mirror(x[j]);
      const Vec3 f = law::MirrorPressure::force(m, m * im.weight, a[i], a[j], x[i], im.x, h);
      if (x[j].z > 0) out.upper_wall -= f.z;
      if (i == top) top_image += f;
    }
  out.upper_wall /= p * std::numbers::pi * R * R;
  out.top_residual = std::abs(top_sph.z + top_image.z) / std::abs(top_sph.z);
  return out;
}

}  // namespace

TEST(WallMirror, ACurvedMirrorReflectsAlongTheRayWithTheMassOfTheShell) {
  // convex: the sphere of radius 2 about the origin, seen from inside
  const law::WallPlane convex{Vec3{0, 0, 2}, Vec3{0, 0, 1}, true, 0, 0.5};
  const Vec3 c = convex.centre();
  EXPECT_DOUBLE_EQ(norm(c), 0.0);
  const Vec3 x{0.3, -0.4, 1.2};  // r = 1.3
  const law::Image im = convex.mirror(x);
  EXPECT_NEAR(norm(im.x), 2.7, 1e-15);                   // 2 R - r
  EXPECT_NEAR(norm(cross(im.x, x)), 0.0, 1e-15);         // on the same ray
  EXPECT_NEAR(im.weight, (2.7 / 1.3) * (2.7 / 1.3), 1e-14);  // the shell's volume ratio
  EXPECT_NEAR(convex.depth(x), 0.7, 1e-15);
  EXPECT_EQ(convex.mirror(Vec3{0, 0, 2.5}).x.z, 2.5);  // past the wall: its own image
  EXPECT_EQ(convex.mirror(Vec3{0, 0, 2.5}).weight, 1.0);
  // concave: the fluid outside a sphere of radius 2 about (0, 0, 4)
  const law::WallPlane concave{Vec3{0, 0, 2}, Vec3{0, 0, 1}, true, 0, -0.5};
  EXPECT_NEAR(concave.centre().z, 4.0, 1e-15);
  const law::Image ic = concave.mirror(Vec3{0, 0, 1.5});  // 2.5 from the centre
  EXPECT_NEAR(ic.x.z, 2.5, 1e-15);
  EXPECT_NEAR(ic.weight, (1.5 / 2.5) * (1.5 / 2.5), 1e-15);
  // a flat mirror is the plane's reflection with unit weight, and the curvature is capped at 1/(4h)
  const law::WallPlane flat{Vec3{0, 0, 2}, Vec3{0, 0, 1}, true};
  EXPECT_EQ(flat.mirror(x).weight, 1.0);
  EXPECT_NEAR(flat.mirror(x).x.z, 2.8, 1e-15);
  EXPECT_EQ(law::mirror_curvature(10.0, 0.1), 2.5);
  EXPECT_EQ(law::mirror_curvature(-10.0, 0.1), -2.5);
  EXPECT_EQ(law::mirror_curvature(1e-12, 0.1), 0.0);
}

TEST(WallMirror, TheWallCurvatureOfTheInitialSphereIsOneOverItsRadius) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  const auto normal = law::vertex_normals(s.xw, m.top);
  const auto k = law::vertex_curvatures(s.xw, m.top, normal);
  // the ring estimate is exact where the normal is the sphere's; the area-weighted normal of the
  // irregular mesh tilts a little, which lowers it by up to 4.3% (rms 1.5%) at coarse resolution
  const double R = m.cells[0].p.radius;
  double sum2 = 0;
  for (std::size_t v = 0; v < k.size(); ++v) {
    ASSERT_NEAR(k[v] * R, 1.0, 0.05) << "wall particle " << v;
    sum2 += (k[v] * R - 1.0) * (k[v] * R - 1.0);
  }
  EXPECT_LT(std::sqrt(sum2 / static_cast<double>(k.size())), 0.02);
}

TEST(WallMirror, TheImageForceIsTheSymmetricPressureForceOfThePair) {
  const double h = 1.1, mi = 2.0, mj = 3.0, ai = 0.7, aj = 0.4;
  const Vec3 xi{0.1, 0.2, 0.3}, xj{0.9, -0.3, 1.0};
  const Vec3 d = xi - xj;
  const double r = norm(d);
  const Vec3 want = d * (-mi * mj * (ai + aj) * law::CubicSpline::dW(r, h) / r);
  const Vec3 f = law::MirrorPressure::force(mi, mj, ai, aj, xi, xj, h);
  EXPECT_NEAR(norm(f - want), 0.0, 1e-15 * norm(want));
  EXPECT_GT(dot(f, d), 0.0);  // a positive pressure pushes i away from the image
  EXPECT_EQ(norm(law::MirrorPressure::force(mi, mj, ai, aj, xi, xi, h)), 0.0);
  EXPECT_EQ(norm(law::MirrorPressure::force(mi, mj, ai, aj, xi, xi + Vec3{2.2, 0, 0}, h)), 0.0);
}

TEST(WallMirror, ALatticeNextToAPlaneWallFeelsNoForceUnderAUniformPressure) {
  // a cubic lattice under z = 0, its top layer at -dx/2: with the images every particle near the
  // wall has the full lattice around it, and a uniform pressure pushes it nowhere; without them
  // the top layer is pushed against the wall
  const double dx = 1.0, h = 0.87 * dx, m = 1.0, a = 1.0;
  std::vector<Vec3> x;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j)
      for (int k = -5; k <= 0; ++k) x.push_back(Vec3{i * dx, j * dx, (k - 0.5) * dx});
  const law::WallPlane wall{Vec3{}, Vec3{0, 0, 1}, true};
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::abs(x[i].x) > 2 || std::abs(x[i].y) > 2 || x[i].z < -2) continue;  // away from the block's other faces
    Vec3 sph{}, image{};
    double scale = 0;
    for (const Vec3& y : x) {
      sph += pair_force(m, a, a, x[i], y, h);
      image += law::MirrorPressure::force(m, m, a, a, x[i], wall.image(y), h);
      scale += norm(pair_force(m, a, a, x[i], y, h));
    }
    EXPECT_LT(norm(sph + image), 1e-12 * scale) << "particle at z = " << x[i].z;
    if (x[i].z == -0.5 * dx) {
      EXPECT_GT(sph.z, 0.1 * scale);
    }
  }
}

TEST(WallMirror, TheCurvedMirrorCompletesTheKernelNextToASphere) {
  // the particle nearest the top of the shells: its images across the sphere balance its SPH
  // force along the normal (to 1%), across its tangent plane they leave the lens between plane and
  // sphere (> 5%); along the wall the shells' disorder pushes it either way
  EXPECT_LT(sphere_load(0.1, 0.82, true, false).top_residual, 0.01);
  EXPECT_GT(sphere_load(0.1, 0.82, false, false).top_residual, 0.05);
}

TEST(WallMirror, TheRenormalisedGradientPassesThePressureToTheWall) {
  // at the paper's h/spacing the particle sums pass about 0.9 of p pi R^2 to the wall's upper
  // half (the kernel's gradient moment is 0.9 there, whatever the boundary); renormalised, the
  // load is p pi R^2 within 2% (h/R = 0.08; docs/model-choices.md has the series)
  const SphereLoad plain = sphere_load(0.1, 0.82, true, false), renormalised = sphere_load(0.1, 0.82, true, true);
  EXPECT_LT(plain.upper_wall, 0.92);
  EXPECT_NEAR(renormalised.upper_wall, 1.0, 0.02);
}

// The batch kernels of the summed density and the image forces (force_kernels.inc) compute the
// scalar laws lane by lane: every lane of mirror_pair.inc's image, spline and image force has the
// bits of law::WallPlane::mirror, law::CubicSplineAt and law::MirrorPressure::force, for mirrors
// of every kind (none, plane, convex and concave sphere) and for points inside, on and past them
// and at the sphere's centre, at distances across the kernel's support.
TEST(WallMirror, TheBatchFormulasHaveTheScalarLawsBitsInEveryLane) {
  namespace bf = celldry::batch_forms;
  constexpr int N = 4;
  using B = simd::Batch<double, N>;
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 0.3;
  const auto K = law::CubicSplineAt::of(h);
  int compared = 0, moved = 0;
  for (int trial = 0; trial < 400; ++trial) {
    law::WallPlane plane[N];
    Vec3 x[N], xi[N];
    for (int l = 0; l < N; ++l) {
      const Vec3 n = [&] {
        const Vec3 v{u(rng), u(rng), u(rng) + 1.5};
        return v / norm(v);
      }();
      const int kind = (trial + l) % 4;  // none, plane, convex, concave
      const double k = kind == 2 ? 1.0 / (1.2 + u(rng)) : kind == 3 ? -1.0 / (1.2 + u(rng)) : 0.0;
      plane[l] = kind == 0 ? law::WallPlane{} : law::WallPlane{Vec3{u(rng), u(rng), u(rng)}, n, true, 0, k};
      x[l] = plane[l].point + Vec3{u(rng), u(rng), u(rng)} * 0.6;
      if (trial % 7 == 0 && kind >= 2) x[l] = plane[l].centre();  // a point at the sphere's centre
      xi[l] = x[l] + Vec3{u(rng), u(rng), u(rng)} * (trial % 3 == 0 ? 0.0 : 0.4);  // 0: the image on xi
    }
    alignas(64) double records[N][8];
    for (int l = 0; l < N; ++l) {
      const law::WallPlane& p = plane[l];
      const Vec3 o = p.found && p.curvature != 0.0 ? p.centre() : p.point;
      const double kind = !p.found ? 0.0 : p.curvature == 0.0 ? 1.0 : p.curvature > 0 ? 2.0 : 3.0;
      const double r[8] = {o.x, o.y, o.z, p.normal.x, p.normal.y, p.normal.z, p.found ? p.radius() : 0.0, kind};
      std::memcpy(records[l], r, sizeof r);
    }
    B mr[8];
    for (int f = 0; f < 8; ++f)
      for (int l = 0; l < N; ++l) mr[f].v[l] = records[l][f];
    B px, py, pz, qx, qy, qz;
    for (int l = 0; l < N; ++l) px.v[l] = x[l].x, py.v[l] = x[l].y, pz.v[l] = x[l].z;
    for (int l = 0; l < N; ++l) qx.v[l] = xi[l].x, qy.v[l] = xi[l].y, qz.v[l] = xi[l].z;
    const bf::BatchImage<B> im = bf::mirror_image(mr, px, py, pz);
    const B hb = B::broadcast(h), alpha = B::broadcast(K.alpha), aoh = B::broadcast(K.alpha_over_h);
    const B mi = B::broadcast(2e-12), mj = B::broadcast(3e-12), ai = B::broadcast(0.7), aj = B::broadcast(1.3);
    B f[3];
    bf::image_pressure_force(mi, mj, ai, aj, qx, qy, qz, im, hb, aoh, f);
    const B dx = qx - im.x, dy = qy - im.y, dz = qz - im.z;
    const B W_image = bf::spline_W(sqrt(dx * dx + dy * dy + dz * dz), hb, alpha);  // the summed density's (ADL: the batch's sqrt)
    for (int l = 0; l < N; ++l) {
      if (!plane[l].found) continue;  // the kernels never read a lane without a mirror
      SCOPED_TRACE("trial " + std::to_string(trial) + ", lane " + std::to_string(l));
      const law::Image want = plane[l].mirror(x[l]);
      EXPECT_TRUE(same(im.x.v[l], want.x.x) && same(im.y.v[l], want.x.y) && same(im.z.v[l], want.x.z));
      EXPECT_TRUE(same(im.weight.v[l], want.weight));
      EXPECT_TRUE(same(W_image.v[l], K.W(norm(xi[l] - want.x))));
      const Vec3 force = law::MirrorPressure::force(2e-12, 3e-12 * want.weight, 0.7, 1.3, xi[l], want.x, K);
      EXPECT_TRUE(same(f[0].v[l], force.x) && same(f[1].v[l], force.y) && same(f[2].v[l], force.z));
      moved += want.weight != 1.0 || norm(want.x - x[l]) > 0;
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
  // the points cover both cases: an image of their own, and their own image (on or past the mirror)
  EXPECT_GT(moved, compared / 4);
  EXPECT_LT(moved, compared * 3 / 4);
  for (double r = 0.0; r < 2.5 * h; r += 0.0137 * h) {
    const B W = bf::spline_W(B::broadcast(r), B::broadcast(h), B::broadcast(K.alpha));
    const B dW = bf::spline_dW(B::broadcast(r), B::broadcast(h), B::broadcast(K.alpha_over_h));
    EXPECT_TRUE(same(W.v[0], law::CubicSpline::W(r, h))) << r;
    EXPECT_TRUE(same(dW.v[0], law::CubicSpline::dW(r, h))) << r;
  }
}
