// All forces and rates of the model for one state of the particles (MODEL sections 4 and 5).
// Gather-style loops: each thread writes only its own particles, so results are identical for
// any number of threads.
#pragma once
#include <array>
#include <vector>

#include "neighbours/cell_list.hpp"
#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

/// Wall-clock seconds spent per phase (accumulated).
struct PhaseTimes {
  double neighbours = 0, sph = 0, wall = 0, coupling = 0, transfer = 0, integrate = 0, checks = 0;
  double total() const { return neighbours + sph + wall + coupling + transfer + integrate + checks; }
};
/// Time spent between two readings of the accumulated phase times.
inline PhaseTimes operator-(const PhaseTimes& a, const PhaseTimes& b) {
  return {a.neighbours - b.neighbours, a.sph - b.sph,           a.wall - b.wall,      a.coupling - b.coupling,
          a.transfer - b.transfer,     a.integrate - b.integrate, a.checks - b.checks};
}

/// Verlet neighbour lists (CSR) with a skin; rebuilt when particles have moved far enough.
struct NeighbourLists {
  std::vector<int> ff_offset, ff;  // fluid -> fluid within 2h + skin
  std::vector<int> fs_offset, fs;  // fluid -> wall site within r_cut + skin
  std::vector<int> sf_offset, sf;  // wall site -> fluid (transpose of fs)
  std::vector<Vec3> xf_ref, xw_ref;
  double h_ref = 0;
  bool valid = false;
  long builds = 0;
};

struct Workspace {
  std::vector<Vec3> af;        // fluid acceleration [m/s^2]
  std::vector<double> pressure;  // pressure used in the SPH force: P, or P - P_T with wall traction [Pa]
  std::vector<double> drho, dmass;
  std::vector<Vec3> fw;        // total force on wall particles [N]
  std::vector<Vec3> sites;     // wall sites: vertices then bond midpoints (virtual particles)
  std::vector<Vec3> fsite;     // wall-fluid force on each site [N]
  std::vector<double> bond_tension;  // stiff + contraction tension per bond [N]
  std::vector<Vec3> bond_force;      // total bond force on bonds[k][0] (tension + damping) [N]
  std::vector<std::array<Vec3, 4>> hinge_force;
  std::vector<Vec3> traction;  // turgor traction on each wall vertex [N] (scratch)
  CellList fluid_cells, site_cells;
  NeighbourLists lists;
  double wall_area = 0;        // current wall surface area A_c [m^2]
  PhaseTimes times;
};

/// Which force groups to evaluate (tests switch groups off).
struct ForceSwitches {
  bool sph = true, wall = true, coupling = true, transfer = true;
};

/// Wall-only load used by the membrane-inflation validation: uniform pressure on the triangles.
struct ImposedPressure {
  bool active = false;
  double pressure = 0;  // [Pa]
};

/// Fills the workspace with accelerations, forces and rates for the current state.
void compute_forces(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw = {},
                    const ImposedPressure& imposed = {});

/// Rebuilds the Verlet lists from `at_reference` (the positions and h of the last rebuild), so
/// that a restored run sees the very lists, in the very order, of the run it continues.
void rebuild_neighbour_lists(const Model& m, const State& at_reference, Workspace& w);

/// Positions of the wall sites (vertices followed by bond midpoints when virtual particles are on).
void update_sites(const Model& m, const State& s, std::vector<Vec3>& sites);

/// Current target length of every bond's contraction, or empty if contraction is off.
double contraction_target(const State& s, std::size_t bond);

double wall_surface_area(const Model& m, const State& s);

}  // namespace celldry
