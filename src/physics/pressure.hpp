// Every fluid particle's absolute pressure, by its cell's equation of state at its cell's turgor:
// the field that measurements and particle files report.
#pragma once
#include <vector>

#include "analysis/metrics.hpp"
#include "physics/sph_fluid.hpp"
#include "physics/water_loss.hpp"
#include "state/model.hpp"

namespace celldry {

inline std::vector<double> fluid_pressures(const Model& m, const State& s) {
  std::vector<double> p(static_cast<std::size_t>(s.n_fluid()));
  for (int c = 0; c < m.n_cells(); ++c) {
    const auto eos = law::TaitEos::from(m.cells[c].p);
    for (int i = m.cells[c].fluid.begin; i < m.cells[c].fluid.end; ++i) p[i] = eos.pressure(s.rho[i], s.cells[c].turgor);
  }
  return p;
}

/// The pressure on the wall of a cell that holds its water (CellState::holds_water): under
/// coupling.turgor_load = wall_traction the held fluid's pressure in the volume inside the wall
/// (law::HeldWater); under fluid_particles the fluid's volume-weighted mean pressure, sums in
/// particle and triangle order.
inline double held_water_pressure(const Model& m, const State& s, int cell) {
  const CellModel& cm = m.cells[cell];
  const CellState& cs = s.cells[cell];
  const auto eos = law::TaitEos::from(cm.p);
  if (m.p.turgor_load == TurgorLoad::fluid_particles) {
    double pv = 0, v = 0;
    for (int i = cm.fluid.begin; i < cm.fluid.end; ++i) {
      const double vol = s.mass[i] / s.rho[i];
      pv += eos.pressure(s.rho[i], cs.turgor) * vol;
      v += vol;
    }
    return v > 0 ? pv / v : cs.turgor;
  }
  double mass = 0;
  for (int i = cm.fluid.begin; i < cm.fluid.end; ++i) mass += s.mass[i];
  const law::HeldWater held{eos, cs.turgor, mass, cs.fluid_free_volume};
  return held.pressure(wall_geometry(m, s, cell).volume);
}

/// The pressure a cell's SPH gauge pressure is measured from under coupling.turgor_load =
/// wall_traction [Pa], and the pressure a sealed cell's mass transfer fills its fluid to: the wall's
/// traction (the turgor, a held fluid's pressure, a sealed content's pressure), except in a sealed
/// cell under coupling.pressure_boundary = mirror, where it is the turgor at the sealing.
/// Under the mirror the fluid passes its gauge pressure P - P_g to the wall through its images. A
/// sealed content's pressure P_w rises with its bulk modulus (water's: 2200 MPa) as the wall's
/// volume changes, and the fluid's own, of its much softer equation of state, barely does. With
/// P_g = P_w the wall would see P_w + gamma (P - P_w), the content's stiffness largely cancelled,
/// and the mass transfer filling the fluid to P_w would couple the stiff content's breathing to
/// the fluid's masses (the coarse apple's undrained test blew up in its first 1000 steps). At the
/// sealing's turgor the fluid's gauge stays near zero and the traction alone carries the content.
/// `load` is the wall's traction: CellState::traction, or the reference implementation's own.
inline double gauge_reference(const Model& m, const CellState& cs, double load) {
  return cs.sealed && m.p.pressure_boundary == PressureBoundary::mirror ? cs.turgor : load;
}
inline double gauge_reference(const Model& m, const CellState& cs) { return gauge_reference(m, cs, cs.traction); }

/// The pressure on the wall of a sealed cell (CellState::sealed, the undrained compression test)
/// under coupling.turgor_load = wall_traction: its content, of the fluid's mass M at the sealing
/// (CellState::sealed_mass), fills the volume inside the wall less the fluid-free layer at the
/// sealing, with the Tait law of the fluid's exponent n and the bulk modulus
/// B = CellState::sealed_modulus at the turgor P_T:
/// P = P_T + (B / n) ((M / (rho0 (V - V_layer)))^n - 1), P_T at the sealing's volume.
/// (law::HeldWater with K = B / n; its energy makes the load conservative.) Under the literal
/// reading the fluid pushes the wall itself: the turgor.
inline double sealed_pressure(const Model& m, const State& s, int cell) {
  const CellModel& cm = m.cells[cell];
  const CellState& cs = s.cells[cell];
  if (m.p.turgor_load == TurgorLoad::fluid_particles) return cs.turgor;
  law::TaitEos eos = law::TaitEos::from(cm.p);
  eos.K = cs.sealed_modulus / eos.n;
  return law::HeldWater{eos, cs.turgor, cs.sealed_mass, cs.fluid_free_volume}.pressure(wall_geometry(m, s, cell).volume);
}

}  // namespace celldry
