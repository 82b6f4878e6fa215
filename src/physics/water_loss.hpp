// Water-loss drying (procedure.drying = water_loss; docs/model.md 4.9): a dried state X/X0 holds
// X/X0 of the fresh water and all of its dry matter, and the turgor is whatever pressure the
// fluid then has.
#pragma once
#include <cmath>

#include "config/params.hpp"
#include "physics/sph_fluid.hpp"

namespace celldry::law {

/// What a dryness state x = X/X0 leaves in the cell. The SPH fluid stands for the whole content at
/// the fluid's density rho0, so its mass is rho0 times the content's volume: a share phi of the
/// fresh volume is dry matter (at its own density), 1 - phi water. The solutes stay in the cell,
/// so the osmotic potential grows as the water's volume shrinks (van 't Hoff, ideal dilute
/// solution).
struct WaterLoss {
  double dry_fraction;   // dry matter's share of the fresh mass [-]
  double dry_density;    // [kg/m^3]
  double water_density;  // rho0 [kg/m^3]
  double osmotic0;       // Pi0 [Pa]

  static WaterLoss from(const Params& p) {
    return {p.dry_matter_fraction, p.dry_matter_density, p.density, p.osmotic_potential};
  }
  /// phi: the dry matter's share of the fresh content's volume.
  double dry_volume_share() const {
    const double dry = dry_fraction / dry_density, water = (1.0 - dry_fraction) / water_density;
    return dry / (dry + water);
  }
  /// The content's volume, and so the fluid's mass, over the fresh one: (1 - phi) x + phi.
  double fluid_mass_factor(double x) const {
    const double phi = dry_volume_share();
    return (1.0 - phi) * x + phi;
  }
  /// Pi0 / x.
  double osmotic(double x) const { return osmotic0 / x; }
};

/// The pressure of a cell that holds its water, under coupling.turgor_load = wall_traction: the
/// fluid of mass M fills the volume inside the wall V less the fluid-free layer at the wall
/// (V_layer, the fresh steady state's V - sum m/rho), so its density is M / (V - V_layer) and its
/// pressure the Tait law's P_T0 + K ((M / (rho0 (V - V_layer)))^n - 1). The wall carries it as a
/// traction. The traction's forces are -grad E of the fluid's energy
///   E(V) = -(P_T0 - K) V' + K V*^n V'^(1-n) / (n - 1),  V' = V - V_layer, V* = M / rho0,
/// so dE/dV = -P: the load is conservative.
struct HeldWater {
  TaitEos eos;
  double turgor0;  // P_T0, the equation of state's pressure at rho0 [Pa]
  double mass;     // M [kg]
  double layer;    // V_layer [m^3]

  double pressure(double volume) const { return eos.pressure(mass / (volume - layer), turgor0); }
  double energy(double volume) const {
    const double v = volume - layer, vs = mass / eos.rho0;
    return -(turgor0 - eos.K) * v + eos.K * std::pow(vs, eos.n) * std::pow(v, 1.0 - eos.n) / (eos.n - 1.0);
  }
};

}  // namespace celldry::law
