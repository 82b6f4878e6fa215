// Water crossing the semi-permeable wall (docs/model.md, "Mass transfer"): every fluid particle
// loses or gains mass at a rate that drives its pressure towards -Pi.
#pragma once
#include "config/params.hpp"

namespace celldry::law {

struct MassTransfer {
  double permeability;  // L_p [m Pa^-1 s^-1]

  static MassTransfer from(const Params& p) { return {p.permeability}; }
  /// dm_i/dt = -(A_c L_p rho_i / n_f)(P_i + Pi) for a particle of density rho_i and pressure P_i
  /// in a cell of wall area A_c and n_f fluid particles; `coefficient` = A_c L_p / n_f.
  static double coefficient(double wall_area, double permeability, int n_fluid) { return wall_area * permeability / n_fluid; }
  static double mass_rate(double coefficient, double rho, double pressure, double osmotic) {
    return -coefficient * rho * (pressure + osmotic);
  }
  /// The continuity equation's share of it: (rho/m) dm/dt.
  static double density_rate(double rho, double mass, double mass_rate) { return rho / mass * mass_rate; }
};

}  // namespace celldry::law
