// Initial geometry (docs/model.md, section 3): triangulated spherical wall and fluid lattice.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "config/options.hpp"
#include "core/vec3.hpp"
#include "state/state.hpp"

namespace celldry {

/// n points on the unit sphere: Fibonacci lattice, relaxed by short-range repulsion, then rotated
/// by a random rotation drawn from `seed`.
std::vector<Vec3> sphere_points(int n, std::uint64_t seed, int relax_iterations = 60);

/// Convex hull of points on a sphere (Qhull), as an outward-oriented triangle list.
std::vector<std::array<int, 3>> convex_hull_triangles(const std::vector<Vec3>& points);

/// Builds bonds, hinges and vertex adjacency from a closed outward-oriented triangle mesh.
WallTopology build_topology(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles);

/// (Re)computes the vertex incidence lists (WallTopology::vertex_hinge_*, vertex_tri_*) from the
/// triangles and hinges: after meshes are joined into one system.
void build_incidence(WallTopology& top);

struct FluidLattice {
  std::vector<Vec3> points;
  double spacing = 0;            // lattice nearest-neighbour-equivalent spacing s = (volume per particle)^(1/3) [m]
  double volume_per_particle = 0;  // [m^3]
};

/// The points of a lattice (LatticeKind) of nearest-neighbour-equivalent spacing s (volume s^3
/// per point) about the origin, within distance rmax of it, in no particular order.
std::vector<Vec3> lattice_points(double s, double rmax, LatticeKind kind);

/// Sorts points into slab order (z, then y, then x), the order every fluid is stored in:
/// neighbours get nearby indices, so a thread's block of particles is a block of space (cache
/// locality, and few pairs shared between threads).
void sort_slab_order(std::vector<Vec3>& points);

/// Exactly n lattice points (LatticeKind) closest to the origin, all inside radius
/// R - gap_over_spacing * s, with the largest spacing s for which that is possible.
FluidLattice fluid_lattice(int n, double radius, double gap_over_spacing, LatticeKind kind);

}  // namespace celldry
