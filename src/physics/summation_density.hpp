// The summation density of the SPH fluid (docs/model.md, "Cell fluid"; fluid.density_method =
// summation): a particle's density is the kernel-weighted sum of the masses around it, so that the
// fluid's volume sum m/rho follows the particle positions instead of drifting from them as the
// integrated continuity density can.
//
// Near the wall the kernel reaches past the fluid, and a plain sum would miss the fluid's share
// beyond the wall. celldry adds the mirror images of the particles across the wall's tangent plane
// (the ghost particles of Libersky et al. 1993 and Colagrossi & Landrini, J. Comput. Phys. 2003,
// 191, 448): particle i sums m_j W(|x_i - x_j|) and m_j W(|x_i - x_j'|), x_j' the image of x_j
// across the tangent plane at i's nearest wall particle, its own image included. A lattice that
// ends half a spacing from a plane wall then sums to its bulk density up to the wall (its images
// are the lattice's next layers), which the continuous kernel renormalisation does not (test
// SummationDensity.*).
#pragma once
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "core/vec3.hpp"
#include "neighbours/cell_list.hpp"
#include "physics/sph_kernel.hpp"
#include "state/state.hpp"

namespace celldry::law {

/// A particle's mirror image across the wall: its position, and the factor by which its mass is
/// scaled (the Jacobian of the reflection: 1 across a plane).
struct Image {
  Vec3 x;
  double weight = 1;
};

/// The wall's local mirror for a fluid particle: a point on the wall, the wall's unit outward
/// normal and its mean curvature there (1/m, positive where the wall is convex, as a sphere seen
/// from inside); `found` false when no wall particle is within 2h (the kernel then reaches no wall,
/// and there are no images). With curvature k the mirror is the sphere of radius 1/|k| through the
/// point (centre c = point - normal / k), and a particle at distance r from c has its image at
/// 2/|k| - r along the same ray, its mass scaled by ((2/|k| - r)/r)^2 so that the image of a
/// uniform fluid is uniform: a spherical shell of fluid inside the wall maps onto the shell outside
/// it, and the kernel of a particle near a curved wall is complete to second order in h |k| (a flat
/// mirror leaves a lens between the wall and its tangent plane, an error of first order). With
/// k = 0 the mirror is the tangent plane.
struct WallPlane {
  Vec3 point, normal;
  bool found = false;
  int vertex = -1;       // the nearest wall particle (-1 when none)
  double curvature = 0;  // 1/m

  WallPlane() = default;
  WallPlane(const Vec3& point_, const Vec3& normal_, bool found_, int vertex_ = -1, double curvature_ = 0)
      : point(point_), normal(normal_), found(found_), vertex(vertex_), curvature(curvature_) {
    if (curvature != 0.0) centre_ = point - normal / curvature, radius_ = 1.0 / std::abs(curvature);
  }
  /// How far x lies inside the mirror (negative past it).
  double signed_depth(const Vec3& x) const {
    if (curvature == 0.0) return dot(point - x, normal);
    const double r = norm(x - centre_);
    return curvature > 0 ? radius_ - r : r - radius_;
  }
  /// How far x lies inside the mirror (0 when on or past it).
  double depth(const Vec3& x) const { return std::max(0.0, signed_depth(x)); }
  /// x reflected across the mirror, with its mass factor (a point past it is its own image).
  Image mirror(const Vec3& x) const {
    if (curvature == 0.0) return {x + normal * (2.0 * depth(x)), 1.0};
    const Vec3 u = x - centre_;
    const double r = norm(u);
    if (!(curvature > 0 ? r < radius_ : r > radius_) || !(r > 0)) return {x, 1.0};
    const double ratio = (2.0 * radius_ - r) / r;
    return {centre_ + u * ratio, ratio * ratio};
  }
  Vec3 image(const Vec3& x) const { return mirror(x).x; }
  /// The centre of the mirror's sphere and its radius (curvature nonzero).
  Vec3 centre() const { return centre_; }
  double radius() const { return radius_; }

 private:
  // the sphere's centre point - normal / curvature and radius 1/|curvature|, kept from the
  // construction: mirror() is called for every pair near the wall
  Vec3 centre_{};
  double radius_ = 0;
};

/// The mirror's curvature is kept within 1/(4h) in magnitude (a radius of at least 4h, so that
/// every point within 2h of the wall has its image on the same side of the centre), and a
/// curvature below 1e-9/h is taken as a plane.
inline double mirror_curvature(double k, double h) {
  const double cap = 0.25 / h;
  if (std::abs(k) < 1e-9 / h) return 0.0;
  return std::clamp(k, -cap, cap);
}

/// The running sums of nearest_wall_plane over its candidates, in candidate order: each wall
/// particle v within 2h of x adds its kernel weight w_v, w_v times x's depth below v's osculating
/// sphere, w_v times its normal and w_v times its curvature (computed by the caller, one at a time
/// or several side by side: force_kernels.inc), and is the nearest if closest (the lower index on
/// a tie).
struct WallPlaneSums {
  int nearest = -1;
  double best, weight = 0, k = 0, depth = 0;
  Vec3 direction{};
  explicit WallPlaneSums(double h) : best(4.0 * h * h) {}
  void add(int v, double r2, double wv, double weighted_depth, const Vec3& weighted_normal, double weighted_curvature) {
    depth += weighted_depth;
    weight += wv;
    direction += weighted_normal;
    k += weighted_curvature;
    if (r2 < best || (r2 == best && nearest >= 0 && v < nearest)) best = r2, nearest = v;
  }
  /// The mirror the sums give (nearest_wall_plane).
  WallPlane plane(const Vec3& x, const Vec3* xw, const Vec3* normal, const double* curvature, double h) const {
    if (nearest < 0 || !(weight > 0)) return WallPlane{};
    // where the normals disagree (walls facing each other within 2h), the nearest particle's own
    if (norm(direction) < 0.5 * weight)
      return WallPlane{xw[nearest], normal[nearest], true, nearest, curvature ? mirror_curvature(curvature[nearest], h) : 0.0};
    const Vec3 n = direction / norm(direction);
    return WallPlane{x + n * (depth / weight), n, true, nearest, mirror_curvature(k / weight, h)};
  }
};

/// The wall's mirror at particle x, from the wall particles among `candidates` (indices into xw)
/// within 2h, each with its unit outward normal n and curvature k (k null: planes): the normalised
/// kernel-weighted sum of their normals, the kernel-weighted mean of their curvatures
/// (law::mirror_curvature of it), and the point at x's kernel-weighted mean depth below their
/// osculating spheres along that normal (the mean of their positions would lie inside a curved
/// wall, by the sag of the wall over 2h). The weights W(|x - x_k|, h) vanish at 2h, so the mirror moves
/// continuously with x (a plane at the nearest wall particle alone jumps where the nearest one
/// changes, and the images' forces with it). Where the weighted normals cancel to less than half
/// their weight (walls facing each other within 2h), the mirror is the nearest particle's tangent
/// sphere alone. `vertex` is the nearest of them (the lower index on a tie). Where `weights` is
/// given, it receives each candidate's weight in candidate order (0 beyond 2h).
template <class Indices>
WallPlane nearest_wall_plane(const Vec3& x, const Indices& candidates, const Vec3* xw, const Vec3* normal,
                             const double* curvature, double h, double* weights = nullptr) {
  const auto K = CubicSplineAt::of(h);
  WallPlaneSums sums(h);
  for (const int v : candidates) {
    const Vec3 d = xw[v] - x;
    const double r2 = norm2(d);
    if (weights) *weights++ = 0.0;
    if (!(r2 < 4.0 * h * h)) continue;
    const double wv = K.W(std::sqrt(r2)), kv = curvature ? curvature[v] : 0.0;
    if (weights) weights[-1] = wv;
    // x's depth below v's osculating sphere, to second order: the normal distance to v's tangent
    // plane less the sphere's fall k t^2 / 2 over the tangential offset t
    const double along = dot(normal[v], d);
    sums.add(v, r2, wv, wv * (along - 0.5 * kv * (r2 - along * along)), normal[v] * wv, kv * wv);
  }
  return sums.plane(x, xw, normal, curvature, h);
}

/// nearest_wall_plane among the wall particles that `wall_cells` (a cell list of xw, cells of at
/// least 2h) finds within 2h of x; `scratch` holds them.
WallPlane nearest_wall_plane(const Vec3& x, const CellList& wall_cells, std::span<const Vec3> xw,
                             std::span<const Vec3> normal, std::span<const double> curvature, double h,
                             std::vector<int>& scratch);

/// The unit outward normal at wall particle v: the sum of the area vectors of its triangles
/// (top.vertex_tri, counter-clockwise from outside, in increasing order), normalised.
inline Vec3 vertex_normal(const Vec3* xw, const WallTopology& top, int v) {
  Vec3 sum{};
  for (int e = top.vertex_tri_offset[v]; e < top.vertex_tri_offset[v + 1]; ++e) {
    const auto& tri = top.triangles[top.vertex_tri[e]];
    sum += cross(xw[tri[1]] - xw[tri[0]], xw[tri[2]] - xw[tri[0]]);
  }
  return sum / norm(sum);
}

/// The mean curvature at wall particle v (unit outward normal n): the mean over the corners u of
/// its triangles of 2 n.(x_v - x_u) / |x_v - x_u|^2, the inverse radius of the sphere through x_u
/// that touches the wall at x_v (exact on a sphere; positive where the wall is convex).
inline double vertex_curvature(const Vec3* xw, const WallTopology& top, int v, const Vec3& n) {
  double sum = 0;
  int count = 0;
  for (int e = top.vertex_tri_offset[v]; e < top.vertex_tri_offset[v + 1]; ++e)
    for (const int u : top.triangles[top.vertex_tri[e]]) {
      if (u == v) continue;
      const Vec3 d = xw[v] - xw[u];
      sum += 2.0 * dot(n, d) / norm2(d);
      ++count;
    }
  return count > 0 ? sum / count : 0.0;
}

/// vertex_curvature of every wall particle.
inline std::vector<double> vertex_curvatures(const std::vector<Vec3>& xw, const WallTopology& top,
                                             const std::vector<Vec3>& normal) {
  std::vector<double> out(xw.size());
  for (std::size_t v = 0; v < xw.size(); ++v) out[v] = vertex_curvature(xw.data(), top, static_cast<int>(v), normal[v]);
  return out;
}

/// vertex_normal of every wall particle.
inline std::vector<Vec3> vertex_normals(const std::vector<Vec3>& xw, const WallTopology& top) {
  std::vector<Vec3> out(xw.size());
  for (std::size_t v = 0; v < xw.size(); ++v) out[v] = vertex_normal(xw.data(), top, static_cast<int>(v));
  return out;
}

struct SummationDensity {
  /// Particle i's own share: m_i [W(0) + J W(|x_i - x_i'|)], J its image's mass factor.
  static double self(double mass, const Vec3& x, const WallPlane& plane, const CubicSplineAt& K) {
    double w = K.W(0.0);
    if (plane.found) {
      const Image im = plane.mirror(x);
      w += im.weight * K.W(norm(x - im.x));
    }
    return mass * w;
  }
  static double self(double mass, const Vec3& x, const WallPlane& plane, double h) {
    return self(mass, x, plane, CubicSplineAt::of(h));
  }
  /// The kernel weight of neighbour j for particle i, W_ij = W(r_ij) known: W_ij + J W(|x_i - x_j'|),
  /// x_j' the image of x_j across i's mirror, J its mass factor. Only a neighbour within 2h has an
  /// image for i (across a flat or convex mirror no other image comes within 2h).
  static double weight(double W_ij, const Vec3& xi, const Vec3& xj, const WallPlane& plane_i, const CubicSplineAt& K) {
    if (!plane_i.found || W_ij == 0.0) return W_ij;
    const Image im = plane_i.mirror(xj);
    return with_image(W_ij, im.weight, norm(xi - im.x), K);
  }
  /// The same with j's image known: its mass factor J and its distance from i.
  static double with_image(double W_ij, double J, double image_distance, const CubicSplineAt& K) {
    return W_ij == 0.0 ? W_ij : W_ij + J * K.W(image_distance);
  }
  static double weight(double W_ij, const Vec3& xi, const Vec3& xj, const WallPlane& plane_i, double h) {
    return weight(W_ij, xi, xj, plane_i, CubicSplineAt::of(h));
  }
};

/// rho_i of every point of one fluid region of smoothing length h, each with its wall plane, from
/// a cell list (serial; the sums add each point's neighbours in the cell list's fixed order).
std::vector<double> summation_density(std::span<const Vec3> x, std::span<const double> mass,
                                      std::span<const WallPlane> planes, double h);

/// The planes of every fluid point x against the wall particles xw (unit outward normals n),
/// from a cell list of the wall.
std::vector<WallPlane> wall_planes(std::span<const Vec3> x, std::span<const Vec3> xw, std::span<const Vec3> normal,
                                   std::span<const double> curvature, double h);

/// The masses for which the summation density of every point is rho0: starting from `mass`, the
/// fixed point of m_i <- m_i rho0 / rho_i, iterated until max |rho_i / rho0 - 1| < tolerance or
/// `max_iterations` (returns the last masses). Where the points do not fill the region up to its
/// wall (a lattice's corners), the particles next to the gap get more mass.
std::vector<double> masses_for_density(std::span<const Vec3> x, std::vector<double> mass,
                                       std::span<const WallPlane> planes, double h, double rho0, double tolerance,
                                       int max_iterations);

/// One cell's fluid at rho0 against its wall (points xw, unit outward normals, curvatures): the
/// masses of masses_for_density from `mass` (to 1e-9, at most 1000 iterations), with the planes as
/// the force computation finds them (wall_planes), and the summation densities they give. The
/// fluid's start (run/setup.cpp) and its re-packing (run/repack.hpp).
struct FluidAtDensity {
  std::vector<double> mass, rho;
};
FluidAtDensity fluid_at_density(std::span<const Vec3> x, std::vector<double> mass, std::span<const Vec3> xw,
                                std::span<const Vec3> normal, std::span<const double> curvature, double h, double rho0);

}  // namespace celldry::law
