// The cell fluid as weakly compressible SPH (docs/model.md, "Cell fluid"): the Tait equation of
// state, and (physics/sph_pair.inc) the kernel derivative and the pair terms of the momentum and
// continuity equations. The pair formula is written once, over the arithmetic type
// (core/simd.hpp), and every force kernel, the reference implementation and the tests call it.
#pragma once
#include <cmath>
#include <type_traits>

#include "config/params.hpp"
#include "core/simd.hpp"
#include "physics/sph_kernel.hpp"

namespace celldry::law {

/// Tait-like equation of state P = P_T + K ((rho/rho0)^n - 1).
struct TaitEos {
  double rho0;  // reference density [kg/m^3]
  double K;     // compression modulus [Pa]
  double n;     // exponent [-]

  static TaitEos from(const Params& p) { return {p.density, p.compression_modulus, p.eos_exponent}; }
  double pressure(double rho, double turgor) const {
    const double x = rho / rho0;
    if (n == 7.0) {  // the usual exponent: multiplications instead of pow (same value to rounding)
      const double x2 = x * x, x4 = x2 * x2;
      return turgor + K * (x4 * x2 * x - 1.0);
    }
    return turgor + K * (std::pow(x, n) - 1.0);
  }
  /// dP/drho at pressure P: n (P - P_T + K) / rho.
  double derivative(double pressure_minus_turgor, double rho) const { return n * (pressure_minus_turgor + K) / rho; }
  /// Sound speed c0 = sqrt(n K / rho0) [m/s].
  double sound_speed() const { return std::sqrt(n * K / rho0); }
};

#include "physics/sph_pair.inc"

}  // namespace celldry::law
