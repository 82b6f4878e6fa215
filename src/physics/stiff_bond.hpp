// The stiff force of a wall bond (docs/model.md, "Stiff bond"): an incompressible neo-Hookean
// membrane mapped onto the bonds of the triangulated wall.
#pragma once
#include <cmath>

#include "config/options.hpp"

namespace celldry::law {

/// Tension T = c (lambda - lambda^-5), lambda = l / l0; energy U = c l0 (lambda^2/2 + lambda^-4/4)
/// (up to a constant), so that T = dU/dl.
struct StiffBond {
  double c;   // prefactor [N]
  double l0;  // initial length [m]
  double tension(double l) const {
    const double lam = l / l0, lam2 = lam * lam;
    return c * (lam - 1.0 / (lam2 * lam2 * lam));
  }
  double energy(double l) const { const double lam = l / l0; return c * l0 * (0.5 * lam * lam + 0.25 * std::pow(lam, -4)); }
  /// The bond of a wall whose rest lengths have shrunk by `rest` (a hygro-eigenstrain,
  /// wall.hygro_shrinkage): the membrane, uniformly smaller, keeps its tension per unit length, so
  /// both l0 and c (proportional to a length for every bond coefficient) scale by `rest`.
  StiffBond shrunk(double rest) const { return {c * rest, l0 * rest}; }
};

/// The prefactor c of one bond with shear modulus G, thickness t0 and initial length l0:
///  paper:         G l0 t0 / sqrt(3) (exact on an equilateral mesh);
///  area_weighted: 2 G t0 A_b / l0, A_b a third of the two adjacent triangles' area;
///  cotangent:     G t0 l0 (cot alpha + cot beta) / 2, alpha and beta the angles opposite the bond
///                 (the discrete membrane operator: an equibiaxial stretch of any Delaunay mesh is
///                 in equilibrium).
/// All three agree on an equilateral mesh.
inline double bond_coefficient(BondCoefficient kind, double G, double t0, double l0, double bond_area, double cot_sum) {
  const double Gt = G * t0;
  switch (kind) {
    case BondCoefficient::paper: return Gt * l0 / std::sqrt(3.0);
    case BondCoefficient::area_weighted: return 2.0 * Gt * bond_area / l0;
    case BondCoefficient::cotangent: break;
  }
  return Gt * l0 * 0.5 * cot_sum;
}

}  // namespace celldry::law
