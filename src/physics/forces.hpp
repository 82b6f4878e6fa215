// Every force and rate of the model for one state of the particles (docs/model.md), for a system
// of any number of cells. Gather-style loops: each thread writes only its own particles, so the
// results are identical for any number of threads. The formulas are the terms' evaluators
// (physics/*.hpp); physics/reference.hpp computes the same with plain loops, for the tests.
#pragma once
#include <vector>

#include "core/team_barrier.hpp"
#include "neighbours/verlet_lists.hpp"
#include "physics/summation_density.hpp"
#include "physics/terms.hpp"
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

/// One fluid particle's values that the SPH kernels read per pair, in one cache line, so that a
/// pair loads one record instead of gathering eight arrays: x, y, z, P/rho^2, vx, vy, vz, 1/rho.
/// (The mass, the ninth value, comes from State::mass.)
struct alignas(64) FluidRecord {
  double v[8];
};
/// The same values in float, for numerics.sph_precision = single.
struct alignas(32) FluidRecordSingle {
  float v[8];
};

/// Every cell's SPH constants in one precision, as arrays over the cells, for the SPH kernels
/// (force_kernels.inc): law::SplineDerivative's 1/h, alpha(h)/h and (2h)^2 at the cell's h now,
/// and 2 mu.
template <class T>
struct SphConstants {
  std::vector<T> inv_h, coef, support2, two_mu;
};

/// One fluid particle's wall mirror (law::WallPlane) in one cache line, as the batch kernels of
/// the summed density and the image forces read it: origin (the plane's point, or the sphere's
/// centre) x, y, z, unit outward normal x, y, z, the sphere's radius (0 for a plane) and the kind,
/// 0 none, 1 plane, 2 convex sphere, 3 concave sphere (mirror_pair.inc's MirrorField).
struct alignas(64) MirrorRecord {
  double v[8];
};

/// Every cell's cubic spline at its h now (law::CubicSplineAt), as arrays over the cells, for the
/// batch kernels of the summed density and the image forces.
struct SplineConstants {
  std::vector<double> h, alpha, alpha_over_h;
};

/// Scalars the threads of the force region share (scratch; see compute_forces_in_team).
struct TeamShared {
  double fluid_moved2 = 0, wall_moved2 = 0;  // largest squared displacements since the list build [m^2]
  std::vector<double> transfer_rate_max;     // per cell, mass_transfer's maximum rate [1/s]
};

/// Which terms to evaluate (tests switch them off one at a time; all on in a run).
struct ForceSwitches {
  bool sph = true;         // fluid-fluid pressure, viscosity and continuity
  bool coupling = true;    // wall-fluid forces
  bool transfer = true;    // mass transfer across the wall
  bool images = true;      // the wall's mirror images in the SPH pressure force (coupling.pressure_boundary)
  bool wall = true;        // every wall term below (false: none of them)
  bool stiff = true, contraction = true, dashpot = true, bending = true, traction = true;
  bool contact = true, lamella = true;  // a tissue's forces between cells (Model::tissue)
  bool plates = true;                   // the compression test's plates (State::plates)
};

/// Wall-only load used by the membrane-inflation validation: uniform pressure on the triangles.
struct ImposedPressure {
  bool active = false;
  double pressure = 0;  // [Pa]
};

struct Workspace {
  std::vector<CellTerms> terms;  // every cell's term parameters, built once from the model
  std::vector<Vec3> af;          // fluid acceleration [m/s^2]
  std::vector<double> pressure;  // pressure used in the SPH force: P, or P - P_T with wall traction [Pa]
  std::vector<double> drho, dmass;
  // fluid.density_method = summation: each particle's summation density at the current positions,
  // which the pressures and the mass transfer use, and per fluid-fluid pair slot m_i W_ij for the
  // pair's second particle (scratch)
  std::vector<double> density, ff_second_density;
  std::vector<law::WallPlane> wall_plane;  // per fluid particle: the wall's plane its images use
  std::vector<MirrorRecord> mirror_record; // per fluid particle: its wall_plane for the batch kernels
  std::vector<double> fk_weight;           // per fluid-wall pair (NeighbourLists::fk): its weight in the plane
  std::vector<double> fk_total;            // per fluid particle: the sum of its fk_weight
  SplineConstants spline;                  // per cell: the cubic spline at its h now
  std::vector<Vec3> wall_normal;           // per wall particle: unit outward normal
  std::vector<double> wall_curvature;      // per wall particle: mean curvature [1/m]
  // coupling.pressure_boundary = mirror: per fluid-fluid pair slot of pair (i, j), the force on j
  // from i's image and the reaction that goes with j, as x, y and z arrays; per fluid particle
  // P/rho^2 as the images' forces use it, and the reactions that go with it, shared among the
  // wall particles near it (all scratch)
  std::vector<double> image_force_second[3], image_reaction_second[3], image_a;
  std::vector<Vec3> image_reaction;
  // fluid.renormalised_pressure_gradient: per fluid particle its gradient moment gamma_i, and per
  // pair slot the pair's share of the second particle's (scratch)
  std::vector<double> gradient_moment, ff_second_moment;
  std::vector<Vec3> fimage;  // per wall particle: the images' reactions [N] (empty without the mirror)
  std::vector<FluidRecord> fluid_record;  // per fluid particle (double SPH)
  SphConstants<double> sph_double;        // per cell, for the double and single SPH kernels
  SphConstants<float> sph_single;
  // per fluid-fluid pair slot (NeighbourLists::ff_slot_j) of pair (i, j): mi C_ij, minus the
  // pair's acceleration of its second particle j, as x, y and z arrays; and mi S_ij, the pair's
  // drho/dt of j (scratch; C and S as in law::sph_pair)
  std::vector<double> ff_second_acc[3];
  std::vector<double> ff_second_drho;
  // numerics.sph_precision = single: the FluidRecords and masses in float, and per slot mi C and
  // mi S in float (x, y, z of C, then S) instead of the arrays above (scratch)
  std::vector<FluidRecordSingle> fluid_record_single;
  std::vector<float> mass_single;
  std::vector<float> ff_second_single[4];
  std::vector<Vec3> fs_pair_force;   // per fluid-site pair: force on the fluid particle [N] (scratch)
  std::vector<Vec3> fw;        // total force on wall particles [N]
  // a tissue (Model::tissue): per wall site the contact force from other cells' sites, and per
  // wall particle the force from other cells (its sites' contact forces, a midpoint's shared by
  // its two ends, and its middle-lamella bonds), included in fw [N]
  std::vector<Vec3> fcontact_site, ftissue;
  // the wall particles the forces between cells can reach (a lamella bond, or a site of theirs
  // with contact pairs), in increasing order, found at the list build `tissue_rows_at_build`;
  // the others' ftissue and the pair-less sites' fcontact_site stay the zeros they got then
  std::vector<int> tissue_rows;
  long tissue_rows_at_build = -1;
  std::vector<Vec3> sites;     // wall sites: every cell's vertices, then its bond midpoints (virtual particles)
  std::vector<Vec3> fsite;     // wall-fluid force on each site [N]
  long fsite_zeroed_at_build = -1;  // the list build for whose pair-less sites fsite holds zeros
  // per bond k, the forces on the vertices of hinges[k] = (a, b, c, d), a-b being the bond: its
  // tension and damping, half the wall-fluid force on its midpoint site, its hinge [N], as x, y
  // and z arrays. Entry s nb + k (nb bonds) is slot s of hinge k, the numbering of
  // Topology::vertex_hinge_slot: one slot's entries for consecutive bonds are adjacent.
  std::vector<double> edge_force[3];
  std::vector<Vec3> tri_area_vector;  // per wall triangle: outward normal times area [m^2]
  std::vector<double> tri_area;       // per wall triangle: area [m^2]
  std::vector<double> wall_area;      // per cell: current wall surface area A_c [m^2]
  std::vector<ListCell> list_cells;   // per cell: what the Verlet lists need
  NeighbourLists lists;
  PhaseTimes times;
  TeamShared team_shared;
};

/// The density the forces of the current state use: the continuity density s.rho, or under
/// fluid.density_method = summation the summation density the last force computation summed
/// (Workspace::density).
inline const double* fluid_density(const Model& m, const State& s, const Workspace& w) {
  return m.p.density_method == DensityMethod::summation ? w.density.data() : s.rho.data();
}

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

/// Positions of the wall sites: every cell's vertices, then (with virtual particles) its bond
/// midpoints.
void update_sites(const Model& m, const State& s, std::vector<Vec3>& sites);

/// The site of wall particle i and of bond k's midpoint (with virtual particles).
inline int vertex_site(const Model& m, int i) {
  const CellModel& c = m.cells[m.wall_cell[i]];
  return c.sites.begin + (i - c.wall.begin);
}
inline int midpoint_site(const Model& m, int k) {
  const CellModel& c = m.cells[m.bond_cell(k)];
  return c.sites.begin + c.n_wall() + (k - c.bonds.begin);
}

}  // namespace celldry
