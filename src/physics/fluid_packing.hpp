// Packing the initial fluid lattice (procedure.fluid_packing): a lattice clipped at a sphere leaves
// gaps between its staircase surface and the wall, so the fluid first fills less of the cell than
// it does once the wall presses it into shape. The packing moves the particles, before the first
// step, until they fill the cell uniformly up to the gap r0 from the wall: particle shifting (Lind
// et al., J. Comput. Phys. 2012, 231, 1499) down the gradient of the particles' kernel-summed
// concentration, with the images across the wall that the summation density uses
// (law::SummationDensity).
#pragma once
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace celldry::law {

struct PackingResult {
  double rms_deviation = 0, max_deviation = 0;  // relative, of the concentration from its mean, at the end
  double rms_deviation_start = 0, max_deviation_start = 0;
};

/// Moves the fluid points x (each of volume `volume`, smoothing length h) inside the closed wall
/// (points xw, unit outward normals and curvatures, fixed) towards a uniform concentration
/// C_i = V sum_j W_ij (the images included; its level is the points' number over the cell's
/// volume, not necessarily 1), keeping every point at least `gap` inside its wall mirror.
/// Serial and deterministic.
PackingResult pack_fluid(std::vector<Vec3>& x, std::span<const Vec3> xw, std::span<const Vec3> normal,
                         std::span<const double> curvature, double h,
                         double volume, double gap, int iterations);

}  // namespace celldry::law
