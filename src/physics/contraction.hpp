// Drying of the wall (docs/model.md, "Wall contraction"): the contraction force of a bond and the
// drying law that sets its target length, the turgor and the osmotic potential of a dryness
// state X/X0.
#pragma once
#include <algorithm>

#include "config/params.hpp"

namespace celldry::law {

/// Tension T = k (L - L_target); one-sided: only while L > L_target. Energy k (L - L_target)^2 / 2.
struct Contraction {
  double k;       // k_wc [N/m]
  double target;  // target length [m]
  bool one_sided;
  double tension(double l) const { const double d = l - target; return (one_sided & (d < 0)) ? 0.0 : k * d; }  // & (not &&): no branch
  double energy(double l) const { const double d = l - target; return (one_sided && d < 0) ? 0.0 : 0.5 * k * d * d; }
};

/// The paper's moisture-domain drying law: at dryness X = X/X0 the turgor is P_T0 X, the osmotic
/// potential Pi0 X and each bond's contraction target L0' (1 - (a/b)(1 - X)), L0' its length in
/// the fresh steady state.
struct DryingLaw {
  double a, b;        // contraction factors [-]
  double turgor0;     // P_T0 [Pa]
  double osmotic0;    // Pi0 [Pa]
  double k;           // k_wc [N/m]
  bool one_sided;

  static DryingLaw from(const Params& p) {
    return {p.contraction_a, p.contraction_b, p.turgor, p.osmotic_potential, p.contraction_stiffness,
            p.contraction_mode == ContractionMode::one_sided};
  }
  double turgor(double x) const { return turgor0 * x; }
  double osmotic(double x) const { return osmotic0 * x; }
  /// Target length over L0'.
  double target_factor(double x) const { return 1.0 - (a / b) * (1.0 - x); }
  /// The contraction of a bond whose fresh steady length is `fresh_length` at target factor f.
  Contraction bond(double fresh_length, double f) const { return {k, fresh_length * f, one_sided}; }
};

/// A value moving linearly from `from` to `to` over `ramp` seconds of simulated time (at once for
/// ramp = 0): how a dried state's turgor, osmotic potential and target factor leave the fresh
/// values.
inline double ramped(double from, double to, double time, double ramp) {
  const double f = ramp > 0 ? std::min(1.0, time / ramp) : 1.0;
  return from + f * (to - from);
}

}  // namespace celldry::law
