// A random packing of spheres in a box, the seeds of a tissue whose cells vary in size
// (docs/model.md 14.1): the Laguerre (power) cells of a packing of spheres of random radii are
// large where the spheres are large, so the cells take the spread of the radii.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace celldry {

struct SpherePacking {
  std::vector<Vec3> centre;
  std::vector<double> radius;  // [m]
  double fraction = 0;         // the spheres' share of the box's volume
};

/// n non-overlapping spheres in the box [lo, hi], grown together until they jam: the radii are a
/// common scale times log-normal factors of mean 1 and coefficient of variation `cv` (seeded), the
/// centres start uniform in the box. The scale grows by a factor 1 + delta at a time and the
/// overlaps are relaxed away (pairs pushed apart along their line of centres, spheres pushed back
/// inside the box, in index order); a growth that cannot be relaxed is undone and delta halved,
/// until delta < 1e-3. Every sphere then lies in the box and no two overlap by more than 1e-6 of
/// the mean radius. Deterministic: the same arguments give the same packing on any machine.
SpherePacking random_sphere_packing(int n, const Vec3& lo, const Vec3& hi, double cv, std::uint64_t seed);

/// The largest overlap r_i + r_j - |x_i - x_j| of any two spheres, or of a sphere past a face of the
/// box (0 if none overlaps).
double largest_overlap(const SpherePacking& packing, const Vec3& lo, const Vec3& hi);

}  // namespace celldry
