// The size of a system, known before anything is built: particle, bond and site counts from the
// configuration, and the memory a running state needs, estimated from those counts. `celldry
// check` prints it and `run`, `series` and `paper` refuse a system that cannot fit.
#pragma once
#include <string>

#include "config/params.hpp"

namespace celldry {

enum class Resolution { Paper, Coarse };
Resolution parse_resolution(const std::string& s);  // "paper" | "coarse", InputError otherwise
std::string to_string(Resolution r);

/// One cell's particle counts and smoothing length at a resolution: the paper's (cell.n_fluid,
/// cell.n_wall, cell.smoothing_length_um), or coarse: numerics.coarse_n_wall wall particles, the
/// fluid count and h scaled like the wall spacing so that h / (fluid spacing) is the paper's.
struct CellCounts {
  int n_fluid = 0, n_wall = 0;
  double h0 = 0;  // [m]
};
CellCounts cell_counts(const Params& p, Resolution res);
/// The counts at `n_wall` wall particles, scaled from the paper's as the coarse resolution is:
/// the fluid count by f^-3 and h by f, f = sqrt(cell.n_wall / n_wall). n_wall = cell.n_wall gives
/// the paper's counts, numerics.coarse_n_wall the coarse ones.
CellCounts scaled_counts(const Params& p, int n_wall);
/// `p` with the paper resolution moved to `n_wall` wall particles (scaled_counts): cell.n_wall,
/// cell.n_fluid and cell.smoothing_length_um replaced, so that the result files record the level;
/// above cell.n_wall numerics.time_step_s is scaled by f^2. Run at Resolution::Paper.
/// InputError below 12 wall particles.
Params at_wall_count(const Params& p, int n_wall);

struct SizeEstimate {
  CellCounts counts;
  long n_bonds = 0, n_triangles = 0;  // a closed triangulated sphere of n vertices: 3n - 6 and 2n - 4
  long n_virtual_sites = 0;           // one per bond with coupling.virtual_particles = edge_midpoints
  double fluid_spacing = 0;           // fluid lattice spacing, estimated from the sphere's volume [m]
  double fluid_pairs = 0;             // fluid-fluid pairs within 2h + skin (half list), estimated
  /// Memory of one running state [bytes]: its particles and the copy kept for crash snapshots,
  /// the neighbour lists and the force workspace. A dried `run` holds two states (the fresh one
  /// and the dried one), `series --jobs N` 1 + N.
  double bytes_per_state = 0;
};

/// Counts and memory from the configuration alone (no geometry is built; it takes microseconds
/// for any size).
SizeEstimate estimate_size(const Params& p, Resolution res);

/// Throws InputError when `states` running states of this size need more memory than the
/// machine has available (core/memory.hpp), with the estimate and what to change. Does nothing
/// where the available memory cannot be read.
void require_memory(const SizeEstimate& size, int states, const std::string& what);

}  // namespace celldry
