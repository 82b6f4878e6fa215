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

/// The wall's tangent plane at the wall particle nearest a fluid particle: a point on it, its unit
/// outward normal; `found` false when no wall particle is within 2h (the kernel then reaches no
/// wall, and there are no images).
struct WallPlane {
  Vec3 point, normal;
  bool found = false;
  /// How far x lies inside the plane (0 when on or past it).
  double depth(const Vec3& x) const { return std::max(0.0, dot(point - x, normal)); }
  /// x reflected across the plane (a point past it is its own image).
  Vec3 image(const Vec3& x) const { return x + normal * (2.0 * depth(x)); }
};

/// The plane of particle x: at its nearest wall particle among `candidates` (indices into xw)
/// within 2h, the lower index on a tie; n the unit outward normals of the wall particles.
template <class Indices>
WallPlane nearest_wall_plane(const Vec3& x, const Indices& candidates, const Vec3* xw, const Vec3* normal, double h) {
  int nearest = -1;
  double best = 4.0 * h * h;
  for (const int k : candidates) {
    const double r2 = norm2(xw[k] - x);
    if (r2 < best || (r2 == best && nearest >= 0 && k < nearest)) best = r2, nearest = k;
  }
  return nearest < 0 ? WallPlane{} : WallPlane{xw[nearest], normal[nearest], true};
}

/// nearest_wall_plane among the wall particles that `wall_cells` (a cell list of xw, cells of at
/// least 2h) finds within 2h of x; `scratch` holds them.
WallPlane nearest_wall_plane(const Vec3& x, const CellList& wall_cells, std::span<const Vec3> xw,
                             std::span<const Vec3> normal, double h, std::vector<int>& scratch);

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

/// vertex_normal of every wall particle.
inline std::vector<Vec3> vertex_normals(const std::vector<Vec3>& xw, const WallTopology& top) {
  std::vector<Vec3> out(xw.size());
  for (std::size_t v = 0; v < xw.size(); ++v) out[v] = vertex_normal(xw.data(), top, static_cast<int>(v));
  return out;
}

struct SummationDensity {
  /// Particle i's own share: m_i [W(0) + W(|x_i - x_i'|)].
  static double self(double mass, const Vec3& x, const WallPlane& plane, double h) {
    double w = CubicSpline::W(0.0, h);
    if (plane.found) w += CubicSpline::W(2.0 * plane.depth(x), h);
    return mass * w;
  }
  /// The kernel weight of neighbour j for particle i, W_ij = W(r_ij) known: W_ij + W(|x_i - x_j'|),
  /// x_j' the image of x_j across i's plane.
  static double weight(double W_ij, const Vec3& xi, const Vec3& xj, const WallPlane& plane_i, double h) {
    return plane_i.found ? W_ij + CubicSpline::W(norm(xi - plane_i.image(xj)), h) : W_ij;
  }
};

/// rho_i of every point of one fluid region of smoothing length h, each with its wall plane, from
/// a cell list (serial; the sums add each point's neighbours in the cell list's fixed order).
std::vector<double> summation_density(std::span<const Vec3> x, std::span<const double> mass,
                                      std::span<const WallPlane> planes, double h);

/// The planes of every fluid point x against the wall particles xw (unit outward normals n),
/// from a cell list of the wall.
std::vector<WallPlane> wall_planes(std::span<const Vec3> x, std::span<const Vec3> xw, std::span<const Vec3> normal,
                                   double h);

/// The masses for which the summation density of every point is rho0: starting from `mass`, the
/// fixed point of m_i <- m_i rho0 / rho_i, iterated until max |rho_i / rho0 - 1| < tolerance or
/// `max_iterations` (returns the last masses). Where the points do not fill the region up to its
/// wall (a lattice's corners), the particles next to the gap get more mass.
std::vector<double> masses_for_density(std::span<const Vec3> x, std::vector<double> mass,
                                       std::span<const WallPlane> planes, double h, double rho0, double tolerance,
                                       int max_iterations);

}  // namespace celldry::law
