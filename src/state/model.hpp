// The model of a system of cells: every cell's configuration and where its particles are, the
// walls' topology, every derived constant (masses, gaps, force prefactors) and the time step.
// Built once (run/setup.hpp); immutable during a run. The force laws' parameter structs are
// built from it by physics/terms.hpp.
#pragma once
#include <string>
#include <vector>

#include "config/params.hpp"
#include "state/size.hpp"
#include "state/state.hpp"

namespace celldry {

/// A contiguous range [begin, end) of the system's arrays.
struct Range {
  int begin = 0, end = 0;
  int size() const { return end - begin; }
  bool contains(int i) const { return i >= begin && i < end; }
};

/// The time-step limits of a model (physics/stability.hpp).
struct TimeStepLimits {
  double sound_speed = 0;  // c0 = sqrt(n K / rho0) [m/s]
  double cfl = 0;          // 0.25 h / c0 [s]
  double viscous = 0;      // 0.125 h^2 rho0 / mu [s]
  double wall_spring = 0;  // 2 / omega_max of the undamped wall at its rest lengths [s]
  // Damped wall at its most contracted target length (X/X0 -> 0): velocity Verlet with the
  // bond damping taken at the half-step velocity is stable for omega^2 dt^2 + 2 c dt < 4, with
  // omega^2 and c the largest eigenvalues of the wall's stiffness and damping operators over the
  // particle mass (power iteration). The binding wall limit for dried states. [s]
  double wall_damped = 0;
  double omega_max = 0;    // [rad/s] at the most contracted state
  double damping_rate_max = 0;  // c [1/s]
  double coupling = 0;     // 2 / omega of a fluid particle on the wall-fluid repulsion at 0.9 r0 [s]
  double min() const;
};

/// One cell of a system.
struct CellModel {
  Params p;               // this cell's configuration
  Vec3 centre;            // centre of its initial sphere [m]
  // its fluid particles, wall particles, bonds, triangles and wall sites in the system's arrays
  Range fluid, wall, bonds, triangles, sites;
  double h0 = 0;              // smoothing length at this resolution [m]
  double R0 = 0;              // initial wall radius [m]
  double fluid_spacing = 0;   // initial fluid lattice spacing [m]
  double fluid_mass0 = 0;     // initial fluid particle mass [kg]
  double site_area = 0;       // wall area per wall particle 4 pi R0^2 / n_w [m^2]
  double wall_mass = 0;       // mass of one wall particle [kg]
  double r0 = 0, rcut = 0;    // wall-fluid gap and attraction cut-off [m]
  double f0_rep = 0, f0_att = 0;  // wall-fluid repulsion and attraction prefactors [N m]
  // procedure.fluid_packing_iterations > 0: the rms and largest relative deviation of the initial
  // fluid's concentration from its mean (law::pack_fluid) before and after the packing
  double packing_rms_before = 0, packing_max_before = 0, packing_rms_after = 0, packing_max_after = 0;
  int n_fluid() const { return fluid.size(); }
  int n_wall() const { return wall.size(); }
};

/// The forces between the cells of a tissue (docs/model.md 14; empty for cells that do not
/// touch): the contact between wall sites of different cells and the middle-lamella bonds.
struct TissueModel {
  bool contact = false;  // contact forces act (a tissue of more than one cell)
  // per cell: the contact distance d_c [m] and stiffness k_c [N/m]; a pair of sites of cells a
  // and b takes the means of their values (physics/cell_contact.hpp)
  std::vector<double> contact_distance, contact_stiffness;
  double contact_range = 0;  // the largest contact distance [m]
  std::vector<int> site_cell;  // the cell of each wall site
  // middle-lamella bonds: their wall particles (a < b, of different cells), set-up lengths,
  // stiffnesses [N/m] and the lamella's thickness [m] (law::LamellaBond), and their breaking
  // strain; in the order they were formed
  std::vector<std::array<int, 2>> lamella;
  std::vector<double> lamella_l0, lamella_k;
  double lamella_thickness = 0, lamella_breaking_strain = 0;
  // wall particle -> its lamella bonds (CSR, increasing bond order)
  std::vector<int> vertex_lamella_offset, vertex_lamella;
  // wall particle -> the midpoint sites of its wall bonds (CSR, increasing bond order; empty
  // without virtual sites): a midpoint's contact force is shared by its bond's ends
  std::vector<int> vertex_midpoint_offset, vertex_midpoint;
  bool active() const { return contact || !lamella.empty(); }
};

struct Model {
  /// The system's options (numerics, steady state, procedure, analysis, coupling.turgor_load,
  /// coupling.virtual_particles): those of the first cell's configuration. A cell's physical
  /// values are in its own CellModel::p.
  Params p;
  Resolution resolution = Resolution::Paper;
  std::vector<CellModel> cells;
  WallTopology top;                // every cell's wall mesh
  std::vector<double> bond_coeff;  // stiff-bond prefactor c per bond [N]
  std::vector<int> fluid_cell, wall_cell;  // the cell of each fluid and wall particle
  bool virtual_sites = true;       // a site at every bond midpoint (coupling.virtual_particles)
  TissueModel tissue;              // forces between the cells (a tissue)
  TimeStepLimits limits;           // the smallest over the cells
  /// The time step the integrator uses [s]: numerics.time_step_s under steady.method = dynamic,
  /// relaxation.time_step_safety * limits.min() under steady.method = relaxation.
  double dt = 0;
  bool relaxation() const { return p.relaxation(); }
  int n_cells() const { return static_cast<int>(cells.size()); }
  /// The number of wall sites: the wall particles, and a virtual site per bond when they are on.
  int n_sites() const { return top.n_vertices + (virtual_sites ? static_cast<int>(top.bonds.size()) : 0); }
  /// The cell a bond, or a triangle, belongs to.
  int bond_cell(int k) const { return wall_cell[top.bonds[k][0]]; }
  int triangle_cell(int k) const { return wall_cell[top.triangles[k][0]]; }
};

}  // namespace celldry
