// Particle state of a system of cells (structure of arrays) and the fixed topology of its walls.
//
// The particles of every cell are in the same arrays, cell after cell: cell c owns a contiguous
// range of the fluid arrays, of the wall arrays, of the bonds and of the triangles (Model::cells
// says which). A single cell is a system of one cell.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace celldry {

/// Connectivity of the closed triangulated walls, in the system's wall-particle indices; fixed for
/// the whole simulation.
struct WallTopology {
  int n_vertices = 0;
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
  std::vector<std::array<int, 2>> bonds;      // mesh edges
  std::vector<double> bond_l0;                // initial bond length l0 [m]
  std::vector<double> bond_area;              // A_b: a third of the two adjacent triangles' area [m^2]
  /// Bending element per bond: {a, b, c, d}: triangles (a, b, c) and (b, a, d), both outward.
  std::vector<std::array<int, 4>> hinges;
  // vertex -> (slot * n_bonds + hinge) entries (CSR), in increasing hinge and slot order; slots
  // 0 and 1 of hinge k are bond k's ends, so these also list every vertex's bonds
  std::vector<int> vertex_hinge_offset, vertex_hinge_slot;
  // vertex -> incident triangles, in increasing order (CSR)
  std::vector<int> vertex_tri_offset, vertex_tri;
};

/// One cell's drying state and smoothing length: what changes from one dryness state to the
/// next, and during a state's ramp.
struct CellState {
  double x_over_x0 = 1.0;  // dryness state X/X0
  // P_T now [Pa]: the equation of state's pressure at rho0. Under the paper's drying the state's
  // turgor; under water-loss drying P_T0 in every state (the turgor is then `traction`)
  double turgor = 0;
  double osmotic = 0;      // Pi now [Pa]
  double contraction_factor = 1.0;  // contraction target = bond_ref * factor
  // the fluid's mass over its fresh steady mass (water-loss drying; 1 otherwise)
  double mass_factor = 1.0;
  // turgor, Pi, the contraction factor and the mass factor move linearly from their *_from to
  // their *_to values over the state's first State::ramp_time
  double turgor_from = 0, turgor_to = 0, osmotic_from = 0, osmotic_to = 0, factor_from = 1, factor_to = 1;
  double mass_factor_from = 1, mass_factor_to = 1;
  // the wall's rest lengths over their initial ones (wall.hygro_shrinkage; 1 otherwise)
  double rest_factor = 1.0, rest_factor_from = 1, rest_factor_to = 1;
  // the pressure on the wall triangles under coupling.turgor_load = wall_traction, and (but in a
  // sealed cell under the mirror boundary: gauge_reference) the reference of the SPH force's gauge
  // pressure [Pa]: the turgor P_T, in a state that holds its water the held fluid's pressure
  // (held_water_pressure), in a sealed cell its content's (set every step by
  // Integrator::update_drying)
  double traction = 0;
  // the fluid-free layer at the wall, V - sum m/rho in the fresh steady state [m^3]
  // (Simulation::record_fresh_reference; law::HeldWater)
  double fluid_free_volume = 0;
  // water-loss drying's dried state: the fluid's mass is fixed (no mass transfer) and the turgor
  // is the held fluid's pressure, `traction`
  bool holds_water = false;
  // the undrained compression test: the cell's content is sealed, and the traction is its
  // pressure (sealed_pressure: the content's mass `sealed_mass` [kg] and bulk modulus
  // `sealed_modulus` [Pa], its reference volume at the sealing); the SPH particles go on filling
  // the cell as in any state: their gauge pressure relative to gauge_reference (the traction, or
  // under the mirror boundary the turgor at the sealing), their mass transfer towards it
  // (osmotic = -gauge_reference)
  bool sealed = false;
  double sealed_mass = 0, sealed_modulus = 0;
  double h = 0;  // current smoothing length [m]

  /// The state's turgor [Pa]: the drying law's P_T, or the held fluid's pressure in a cell that
  /// holds its water.
  double state_turgor() const { return holds_water ? traction : turgor_to; }
};

/// The plates of a compression test (State::plates; the law is physics/plates.hpp): their faces'
/// heights now, and the heights they move between, linearly over the state's ramp
/// (State::ramp_time), so that a displacement step is not an impulse. Inactive in every other run.
struct Plates {
  bool active = false;
  double lower = 0, upper = 0;          // the faces now [m]
  double lower_from = 0, lower_to = 0;  // the lower face over the ramp [m]
  double upper_from = 0, upper_to = 0;  // the upper face over the ramp [m]
  double range = 0, stiffness = 0, damping = 0;  // law::PlateRepulsion's [m], [N/m], [N s/m]
};

/// Everything that evolves in time.
struct State {
  // fluid particles, every cell's in turn
  std::vector<Vec3> xf, vf;
  std::vector<double> rho, mass;
  // wall particles, every cell's in turn
  std::vector<Vec3> xw, vw;
  // contraction reference L0' per bond (fresh steady length); empty until the fresh state is done
  std::vector<double> bond_ref;
  std::vector<CellState> cells;
  // per middle-lamella bond (Model::tissue): the step at which it broke, -1 while it holds
  std::vector<std::int64_t> lamella_broken_at;

  double time = 0;  // simulated time [s]
  std::int64_t step = 0;
  double ramp_time = 0;  // [s]

  // steady.method = relaxation: the damped stage is on (velocities damped every step) until the
  // steady criteria first hold; then the undamped verification runs from `verify_from` [s]
  bool damped = false;
  double verify_from = -1;
  // procedure.fluid_repack_iterations > 0: when this state's fluid was packed again
  // (run/repack.hpp), once, at the end of its first damped stage [s] (-1: not yet); only samples
  // taken since then count towards the steady criteria
  double repacked_at = -1;
  // the compression test's plates (inactive otherwise; not checkpointed: a compression test
  // writes no checkpoints)
  Plates plates;

  int n_fluid() const { return static_cast<int>(xf.size()); }
  int n_wall() const { return static_cast<int>(xw.size()); }
  int n_cells() const { return static_cast<int>(cells.size()); }
  bool lamella_intact(int b) const { return lamella_broken_at[b] < 0; }
};

}  // namespace celldry
