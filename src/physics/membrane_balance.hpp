// The scalar balance of a spherical wall without any fluid (docs/model.md, "What the model
// predicts, and what it restates"): the turgor's membrane tension P R / 2 against the stiff
// bonds' neo-Hookean tension and the contraction's pull. Under the paper's drying law it gives
// the dried cell's D/D0 from the parameters alone; celldry's report sets it beside the simulated
// value to show how little the fluid adds.
#pragma once
#include <cmath>

#include "config/params.hpp"
#include "physics/contraction.hpp"

namespace celldry::law {

/// A spherical wall of stress-free radius R0, uniformly stretched by lambda (R = lambda R0),
/// with membrane tensions per unit length
///   neo-Hookean (section 5.1):  G t0 (1 - lambda^-6),
///   contraction (section 5.4):  sqrt(3) k_wc (s - f) / s   (on an equilateral mesh, where a bond
///                                tension T is a membrane tension sqrt(3) T / l; s = lambda /
///                                lambda_fresh, f the target factor; one-sided: 0 while s < f),
/// balanced by the turgor's P R / 2. Bending is left out (it is small on a cell of this size).
struct MembraneBalance {
  double shear_modulus;  // G [Pa]
  double thickness;      // t0 [m]
  double radius;         // R0, the stress-free radius [m]
  DryingLaw drying;

  static MembraneBalance from(const Params& p) {
    return {p.shear_modulus, p.wall_thickness, p.radius, DryingLaw::from(p)};
  }

  /// The membrane tension of the wall at stretch lambda [N/m] (without the contraction).
  double neo_hookean_tension(double lambda) const {
    return shear_modulus * thickness * (1.0 - std::pow(lambda, -6.0));
  }
  /// The contraction's membrane tension at s = lambda / lambda_fresh and target factor f [N/m].
  double contraction_tension(double s, double f) const {
    const double d = s - f;
    return drying.one_sided && d < 0 ? 0.0 : std::sqrt(3.0) * drying.k * d / s;
  }
  /// The fresh wall's stretch: P_T0 lambda R0 / 2 = G t0 (1 - lambda^-6) on the inflated branch
  /// (1 <= lambda < 7^(1/6), below the limit pressure the configuration check enforces).
  double fresh_stretch() const {
    const double p = drying.turgor(1.0);
    auto g = [&](double l) { return neo_hookean_tension(l) - 0.5 * p * l * radius; };
    return bisect(g, 1.0, std::pow(7.0, 1.0 / 6.0));
  }
  /// The balance's residual at dryness x and s = R / R_fresh: tensions minus the turgor's [N/m].
  double residual(double x, double s, double lambda_fresh) const {
    const double lambda = s * lambda_fresh;
    return neo_hookean_tension(lambda) + contraction_tension(s, drying.target_factor(x)) -
           0.5 * drying.turgor(x) * lambda * radius;
  }
  /// D/D0 = R/R_fresh of the balance at dryness x = X/X0 (1 at x = 1).
  double diameter_ratio(double x) const {
    if (x >= 1.0) return 1.0;
    const double lf = fresh_stretch();
    return bisect([&](double s) { return residual(x, s, lf); }, 1e-3, 1.0);
  }

 private:
  /// The root of an increasing g on [lo, hi] (g(lo) < 0 <= g(hi)), to the last bits.
  template <class G>
  static double bisect(G g, double lo, double hi) {
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      (g(mid) < 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

}  // namespace celldry::law
