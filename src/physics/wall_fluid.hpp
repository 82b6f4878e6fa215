// The wall-fluid forces (docs/model.md, "Wall-fluid forces"): a Lennard-Jones-type repulsion
// inside the gap r0 and an optional attraction out to r_cut, between a wall site (wall particle
// or virtual site) and a fluid particle.
#pragma once
#include <cmath>

namespace celldry::law {

/// For separation r the force on the fluid particle is F = f(r) r_vec (r_vec from the wall site to
/// the fluid particle), f = f0 [(r0/r)^8 - (r0/r)^4] / r^2, with f0 = f0_rep for r < r0 and f0_att
/// for r0 <= r < r_cut, zero beyond; the site gets -F.
struct WallFluidLJ {
  double r0, rcut, f0_rep, f0_att;
  /// Distance beyond which the force is zero: r_cut with attraction, r0 without.
  double range() const { return f0_att != 0.0 ? rcut : r0; }
  /// The law with every length scaled by s (coupling.gap_follows_smoothing): r0 and r_cut times s,
  /// f0 times s^3, so that the stiffness f0 / r0^3 is unchanged and f0 keeps its definition
  /// f0 = (strength) P_T0 A_site r0 with the site area A_site scaled by s^2.
  WallFluidLJ scaled(double s) const { return {r0 * s, rcut * s, f0_rep * s * s * s, f0_att * s * s * s}; }
  /// f(r) from r^2: multiply by r_vec to get the force on the fluid particle.
  double f_over_r(double r2) const {
    if (r2 >= rcut * rcut) return 0.0;
    const double inv_r2 = 1.0 / r2;
    const double q2 = r0 * r0 * inv_r2, q4 = q2 * q2;
    return (r2 < r0 * r0 ? f0_rep : f0_att) * (q4 * q4 - q4) * inv_r2;
  }
  /// Potential whose -dU/dr equals |F| (continuous at r0 when f0_rep == f0_att; zero at r_cut).
  double energy(double r) const {
    if (r >= rcut) return 0.0;
    auto prim = [&](double f0v, double x) {  // U with -dU/dr = f0 [(r0/x)^8-(r0/x)^4]/x
      return f0v * (std::pow(r0 / x, 8) / 8.0 - std::pow(r0 / x, 4) / 4.0);
    };
    if (r >= r0) return prim(f0_att, r) - prim(f0_att, rcut);
    return prim(f0_rep, r) - prim(f0_rep, r0) + prim(f0_att, r0) - prim(f0_att, rcut);
  }
};

}  // namespace celldry::law
