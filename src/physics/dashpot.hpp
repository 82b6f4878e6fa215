// Damping of a wall bond (docs/model.md, "Damping"): a linear dashpot on the relative velocity of
// its ends, or on its component along the bond.
#pragma once
#include "config/params.hpp"
#include "core/vec3.hpp"

namespace celldry::law {

struct Dashpot {
  double gamma;  // [N s/m]
  bool axial;    // only the component along the bond

  static Dashpot from(const Params& p) { return {p.damping, p.damping_mode == DampingMode::axial}; }
  /// Force on end a of the bond a-b (its opposite on b): -gamma v_ab, or -gamma (v_ab . n) n, with
  /// v_ab = v_a - v_b and n the unit vector from a to b. In components, as scalar functions of
  /// scalars, so that the wall's loop over bonds vectorises: `normal_rate` is -gamma (v_ab . n),
  /// and each component of the force is component(n_c, v_c, normal_rate) (both forms computed, one
  /// chosen).
  double normal_rate(double nx, double ny, double nz, double vx, double vy, double vz) const {
    return -gamma * (vx * nx + vy * ny + vz * nz);
  }
  double component(double n_c, double v_c, double normal) const { return axial ? n_c * normal : v_c * -gamma; }
  /// The same with `axial` known at compile time (the force kernels' loops, which GCC vectorises
  /// only without a run-time choice inside).
  template <bool Axial>
  double component(double n_c, double v_c, double normal) const {
    if constexpr (Axial) {
      return n_c * normal;
    } else {
      return v_c * -gamma;
    }
  }
  Vec3 force(const Vec3& n, const Vec3& v_ab) const {
    const double vn = normal_rate(n.x, n.y, n.z, v_ab.x, v_ab.y, v_ab.z);
    return {component(n.x, v_ab.x, vn), component(n.y, v_ab.y, vn), component(n.z, v_ab.z, vn)};
  }
};

}  // namespace celldry::law
