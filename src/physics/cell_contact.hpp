// The forces between the cells of a tissue (docs/model.md 14): the contact repulsion between wall
// sites of different cells and the middle-lamella bond between facing wall particles.
#pragma once
#include <cmath>

#include "core/vec3.hpp"

namespace celldry::law {

/// Contact between two wall sites of different cells: a one-sided harmonic repulsion,
/// F = k (d - r) along the line of centres for r < d, nothing beyond; energy U = k (d - r)^2 / 2,
/// so that F = -dU/dr. Continuous in force at r = d, so it adds no impulse when a pair enters.
struct WallContact {
  double distance;   // d [m]
  double stiffness;  // k [N/m]
  double range() const { return distance; }
  /// The force on the site at x_i from the site at x_j, for d_ij = x_i - x_j [N].
  Vec3 force(const Vec3& d_ij) const {
    const double r2 = norm2(d_ij);
    if (r2 >= distance * distance || r2 == 0.0) return Vec3{};
    const double r = std::sqrt(r2);
    return d_ij * (stiffness * (distance - r) / r);
  }
  double energy(double r) const { return r < distance ? 0.5 * stiffness * (distance - r) * (distance - r) : 0.0; }
};

/// A middle-lamella bond between two wall particles of neighbouring cells: a linear spring about
/// its set-up length, T = k (r - l0) (tension positive), energy k (r - l0)^2 / 2, with
/// k = E_ml A / t_ml (a layer of modulus E_ml and thickness t_ml over the area A of a wall
/// particle). Its strain is the extension over the layer's thickness, (r - l0) / t_ml; past the
/// breaking strain the bond breaks for good (Integrator::step).
struct LamellaBond {
  double l0;         // length at set-up [m]
  double stiffness;  // k [N/m]
  double thickness;  // t_ml [m]
  double tension(double r) const { return stiffness * (r - l0); }
  double energy(double r) const { return 0.5 * stiffness * (r - l0) * (r - l0); }
  double strain(double r) const { return (r - l0) / thickness; }
  /// The force on the particle at x_i from its partner at x_j, for d_ij = x_i - x_j [N].
  Vec3 force(const Vec3& d_ij) const {
    const double r = norm(d_ij);
    return r > 0.0 ? d_ij * (-tension(r) / r) : Vec3{};
  }
};

}  // namespace celldry::law
