// Particle state (structure of arrays) and the fixed topology of the wall mesh.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace celldry {

/// Connectivity of the closed triangulated wall; fixed for the whole simulation.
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

/// Everything that evolves in time, plus the per-state drying settings.
struct State {
  // fluid particles
  std::vector<Vec3> xf, vf;
  std::vector<double> rho, mass;
  // wall particles
  std::vector<Vec3> xw, vw;
  double wall_mass = 0;  // mass of one wall particle [kg]
  // contraction reference L0' per bond (fresh steady length); empty until the fresh state is done
  std::vector<double> bond_ref;

  double h = 0;     // current smoothing length [m]
  double time = 0;  // simulated time [s]
  std::int64_t step = 0;

  // drying state; turgor, Pi and the contraction factor move linearly from their *_from to
  // their *_to values over the first `ramp_time` of a state (relaxation stage, see docs)
  double x_over_x0 = 1.0;
  double turgor = 0;     // P_T now [Pa]
  double osmotic = 0;    // Pi now [Pa]
  double contraction_factor = 1.0;  // target length = bond_ref * factor
  double turgor_from = 0, turgor_to = 0, osmotic_from = 0, osmotic_to = 0, factor_from = 1, factor_to = 1;
  double ramp_time = 0;  // [s]

  // steady.method = relaxation: the damped stage is on (velocities damped every step) until the
  // steady criteria first hold; then the undamped verification runs from `verify_from` [s]
  bool damped = false;
  double verify_from = -1;

  int n_fluid() const { return static_cast<int>(xf.size()); }
  int n_wall() const { return static_cast<int>(xw.size()); }
};

}  // namespace celldry
