// All forces and rates of the model for one state of the particles (MODEL sections 4 and 5).
// Gather-style loops: each thread writes only its own particles, so results are identical for
// any number of threads.
#pragma once
#include <vector>

#include "core/team_barrier.hpp"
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
/// Each pair's force is computed once, into a per-pair buffer, and every particle then gathers its
/// pairs in a fixed order: the sums do not depend on the number of threads.
struct NeighbourLists {
  // fluid-fluid half list: row i holds the j > i within 2h + skin; pair p is the entry ff[p]
  std::vector<int> ff_offset, ff;
  // The same pairs in slots, for the SPH kernel, which runs `lanes` rows side by side (one per
  // vector lane): the rows form groups of `lanes` (group g: rows g lanes + lane), and the k-th pair
  // of row i = g lanes + lane takes slot ff_group_offset[g] + k lanes + lane, so that the k-th
  // pairs of a group's rows are adjacent. A group has `lanes` times its longest row's slots; those
  // past a row's end are padding. ff_slot_j is each slot's second particle (padding: the row's own
  // particle, a valid index whose values are never used). `lanes` is 8 (an AVX-512 vector of
  // doubles) for numerics.sph_precision = double and 16 (of floats) for single, whatever the
  // instruction set: the slots, and so the results, do not depend on it.
  static constexpr int kLanes = 8, kLanesSingle = 16;
  int lanes = kLanes;
  std::vector<int> ff_group_offset, ff_slot_j;
  // the transpose: row j holds the slots (ff_second_pair[e]) of the pairs in which j is second, in
  // increasing order of the first particle
  std::vector<int> ff_second_offset, ff_second_pair;
  std::vector<int> fs_offset, fs;  // fluid -> wall site within the force's range + skin; pair p is fs[p]
  std::vector<int> sf_offset, sf;  // wall site -> its pairs p in fs (transpose), in increasing fluid order
  // the fluid particles and the sites that have at least one fluid-site pair, in increasing order
  // (most have none: only a layer of fluid lies within the force's range of the wall)
  std::vector<int> fs_rows, sf_rows;
  std::vector<Vec3> xf_ref, xw_ref;
  double h_ref = 0;
  bool valid = false;
  long builds = 0;
};

/// One fluid particle's values that the AVX-512 SPH kernel reads per pair, in one cache line, so
/// that it loads one vector per pair (and transposes eight) instead of gathering eight arrays:
/// x, y, z, P/rho^2, vx, vy, vz, 1/rho. (The mass, the ninth value, it loads from State::mass.)
struct alignas(64) FluidRecord {
  double v[8];
};
/// The same values in float, for numerics.sph_precision = single (every instruction set).
struct alignas(32) FluidRecordSingle {
  float v[8];
};

/// Scalars the threads of the force region share (scratch; see compute_forces_in_team).
struct TeamShared {
  double fluid_moved2 = 0, wall_moved2 = 0;  // largest squared displacements since the list build [m^2]
  double transfer_rate_max = 0;              // mass_transfer's maximum rate [1/s]
};

struct Workspace {
  std::vector<Vec3> af;        // fluid acceleration [m/s^2]
  std::vector<double> pressure;  // pressure used in the SPH force: P, or P - P_T with wall traction [Pa]
  std::vector<double> drho, dmass;
  std::vector<double> p_over_rho2, inv_rho;  // per fluid particle: P/rho^2 and 1/rho (scratch of the baseline and AVX2 kernels)
  std::vector<FluidRecord> fluid_record;       // per fluid particle, with P/rho^2 and 1/rho (scratch of the AVX-512 kernel)
  // per fluid-fluid pair slot (NeighbourLists::ff_slot_j) of pair (i, j): mi C_ij, minus the
  // pair's acceleration of its second particle j, as x, y and z arrays; and mi S_ij, the pair's
  // drho/dt of j (scratch; C and S as in fluid_fluid)
  std::vector<double> ff_second_acc[3];
  std::vector<double> ff_second_drho;
  // numerics.sph_precision = single: the FluidRecords and masses in float, and per slot mi C and
  // mi S in float (x, y, z of C, then S) instead of the arrays above (scratch)
  std::vector<FluidRecordSingle> fluid_record_single;
  std::vector<float> mass_single;
  std::vector<float> ff_second_single[4];
  std::vector<double> ff_pair_scratch;  // per fluid-fluid pair: r^2, then (dW/dr)/r (scratch of the non-AVX-512 kernels)
  std::vector<Vec3> fs_pair_force;   // per fluid-site pair: force on the fluid particle [N] (scratch)
  std::vector<Vec3> fw;        // total force on wall particles [N]
  std::vector<Vec3> sites;     // wall sites: vertices then bond midpoints (virtual particles)
  std::vector<Vec3> fsite;     // wall-fluid force on each site [N]
  long fsite_zeroed_at_build = -1;  // the list build for whose pair-less sites fsite holds zeros
  // per bond k, the forces on the vertices of hinges[k] = (a, b, c, d), a-b being the bond: its
  // tension and damping, half the wall-fluid force on its midpoint site, its hinge [N], as x, y
  // and z arrays. Entry s nb + k (nb bonds) is slot s of hinge k, the numbering of
  // Topology::vertex_hinge_slot: one slot's entries for consecutive bonds are adjacent.
  std::vector<double> edge_force[3];
  std::vector<Vec3> tri_area_vector;  // per wall triangle: outward normal times area [m^2]
  std::vector<double> tri_area;       // per wall triangle: area [m^2]
  CellList fluid_cells, site_cells;
  NeighbourLists lists;
  double wall_area = 0;        // current wall surface area A_c [m^2]
  PhaseTimes times;
  TeamShared team_shared;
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

/// compute_forces for a caller that has opened the parallel region itself (Simulation::step, so
/// that a step opens one region, not four): every thread of the team calls it, with the same
/// arguments. It returns true on every thread when the forces are computed, or false on every
/// thread when the Verlet lists have expired; the caller then calls rebuild_expired_lists outside
/// the region and this again in a new one. Same results as compute_forces.
bool compute_forces_in_team(const Model& m, const State& s, Workspace& w, const Team& team,
                            const ForceSwitches& sw = {}, const ImposedPressure& imposed = {});

/// Rebuilds the Verlet lists from the current positions (opens its own parallel loops).
void rebuild_expired_lists(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw = {});

/// Rebuilds the Verlet lists from `at_reference` (the positions and h of the last rebuild), so
/// that a restored run sees the very lists, in the very order, of the run it continues.
void rebuild_neighbour_lists(const Model& m, const State& at_reference, Workspace& w);

/// Positions of the wall sites (vertices followed by bond midpoints when virtual particles are on).
void update_sites(const Model& m, const State& s, std::vector<Vec3>& sites);

}  // namespace celldry
