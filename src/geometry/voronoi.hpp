// Voronoi tissue geometry (docs/model.md 14.1): the cells of a block are the Voronoi cells of
// jittered seed points, each shrunk from its faces by half the contact distance and rounded at its
// edges and corners by a smooth maximum of its face planes, its wall meshed into near-uniform
// triangles and its fluid lattice filled inside.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "config/options.hpp"
#include "core/vec3.hpp"

namespace celldry {

/// The half-space n.x <= d (|n| = 1), x relative to a cell's seed.
struct HalfSpace {
  Vec3 n;
  double d = 0;
};

/// A convex cell with rounded edges: the zero set of
///   phi(x) = l log sum_k exp((n_k.x - d_k) / l),
/// a smooth maximum of the planes' signed distances with softness l. Far from the edges only one
/// plane counts and the face lies on its plane; where two or three planes meet the surface is
/// pulled in by about l log 2 or l log 3 and rounded over a width of a few l. phi is convex and
/// |grad phi| <= 1, so a point with phi <= -g lies at least g inside the surface.
struct RoundedPolytope {
  std::vector<HalfSpace> planes;
  double softness = 0;  // l [m]
  double level(const Vec3& x) const;
  Vec3 gradient(const Vec3& x) const;
  /// The distance t > 0 from `from` (a point inside) along the unit direction u to the surface.
  double distance_along(const Vec3& from, const Vec3& u) const;
};

/// A point deep inside the polytope of `planes` (about its Chebyshev centre): the minimum of the
/// smooth maximum of the planes' signed distances, of softness a twentieth of their mean distance.
Vec3 central_point(const std::vector<HalfSpace>& planes);

/// The Voronoi cell of every seed, clipped to the box [lo, hi]: for each seed the half-spaces of
/// its faces (x relative to the seed), the redundant ones dropped (Qhull's half-space
/// intersection). The bisector planes of two seeds are moved towards each seed by `gap / 2`, so
/// that neighbouring faces lie `gap` apart; the box's planes are not moved. With `power_radii`
/// (one per seed) the cells are the Laguerre (power) cells of the spheres about the seeds: the face
/// between seeds i and j is the radical plane, where |x - s_i|^2 - r_i^2 = |x - s_j|^2 - r_j^2,
/// which lies at (d^2 + r_i^2 - r_j^2) / (2 d) from seed i (d = |s_j - s_i|); equal radii give the
/// Voronoi cells. Throws std::runtime_error if Qhull fails or a seed lies outside its own cell.
std::vector<std::vector<HalfSpace>> voronoi_cells(const std::vector<Vec3>& seeds, const Vec3& lo, const Vec3& hi,
                                                  double gap, const std::vector<double>& power_radii = {});

/// A closed, outward-oriented triangle mesh of a cell's wall.
struct CellMesh {
  std::vector<Vec3> x;  // relative to `centre`
  std::vector<std::array<int, 3>> triangles;
  Vec3 centre;          // the cell's centroid, relative to its seed
  double volume = 0;    // enclosed volume [m^3]
  double area = 0;      // surface area [m^2]
};

/// Volume and area of a closed outward-oriented mesh (the divergence theorem).
std::array<double, 2> mesh_volume_area(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles);

/// Meshes the surface of `shape` with n vertices: the sphere's points (sphere_points, from `seed`)
/// cast onto the surface from the cell's centroid, relaxed along the surface by the sphere's
/// short-range repulsion (`smoothing` sweeps, each point cast back onto the surface), then
/// triangulated as the hull of their directions from the centroid and flipped to the Delaunay
/// condition on the surface, so that the triangles are near-uniform and the cotangent weights
/// non-negative.
CellMesh mesh_rounded_polytope(const RoundedPolytope& shape, int n, std::uint64_t seed, int smoothing);

/// Flips every edge whose two opposite angles sum to more than pi (the Delaunay condition on the
/// surface), until none is left or `max_sweeps` sweeps have run; returns the number of flips. An
/// edge whose flip would duplicate an existing edge is kept.
int flip_to_delaunay(const std::vector<Vec3>& x, std::vector<std::array<int, 3>>& triangles, int max_sweeps = 50);

/// The quality of a wall mesh: the shortest and longest edge over the mean, the smallest angle of
/// any triangle and the number of bonds whose cotangent weight is negative.
struct MeshQuality {
  double shortest = 0, longest = 0, smallest_angle_deg = 0;
  int negative_cotangent = 0;
};
MeshQuality mesh_quality(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles);

}  // namespace celldry
