// Verlet neighbour lists with a skin: the fluid-fluid pairs and the fluid-site pairs of every
// cell, rebuilt when particles have moved far enough. Particles interact only with particles of
// their own cell, so each cell's pairs are found in a cell list of its own: a cell's lists, and
// their order, are those it would have alone.
#pragma once
#include <vector>

#include "core/vec3.hpp"
#include "neighbours/cell_list.hpp"
#include "state/model.hpp"

namespace celldry {

/// One cell as the lists see it.
struct ListCell {
  Range fluid;            // its fluid particles
  Range sites;            // its wall sites (NeighbourLists::fs indexes the system's sites)
  Range wall;             // its wall particles (NeighbourLists::fk indexes the system's)
  double h = 0;           // its smoothing length now [m]
  double site_range = 0;  // the range of its wall-fluid force [m]: r0, or r_cut with attraction
};

/// Each pair's force is computed once, into a per-pair buffer, and every particle then gathers its
/// pairs in a fixed order: the sums do not depend on the number of threads.
struct NeighbourLists {
  // fluid-fluid half list: row i holds the j > i of its cell within 2h + skin; pair p is ff[p]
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
  // fluid -> wall particle within 2h + skin, only when built `with_kernel_walls` (the summation
  // density's distance to the wall); pair p is fk[p]
  std::vector<int> fk_offset, fk;
  std::vector<int> kf_offset, kf;  // wall particle -> its pairs p in fk (transpose), in increasing fluid order
  std::vector<int> fk_row;         // pair p in fk -> its fluid particle
  bool kernel_walls = false;
  // site -> the sites of other cells within the contact range + skin (a tissue's contact forces,
  // law::WallContact), in increasing order: each site's list, both directions of every pair. The
  // skin is skin_over_h times the smallest h at the build; empty without contact.
  std::vector<int> ss_offset, ss;
  std::vector<int> ss_rows;  // the sites with at least one contact pair, in increasing order
  double contact_skin = 0;  // 0: no contact lists
  // the positions and each cell's h at the last build
  std::vector<Vec3> xf_ref, xw_ref;
  std::vector<double> h_ref, site_range_ref;
  double skin_over_h = 0;  // the skin as a fraction of h at the build
  bool valid = false;
  long builds = 0;
  CellList fluid_cells, site_cells, contact_cells;  // scratch of the build
};

/// Builds the lists of every cell from the current positions (opens its own parallel loops). The
/// skin is skin_over_h times each cell's h: a dried cell's h (and its lattice spacing) shrink with
/// its diameter, and a skin fixed to h0 would make it check ever more distant pairs. With
/// `with_sites` false the fluid-site lists are left empty, with `with_kernel_walls` false the
/// fluid-wall particle lists (NeighbourLists::fk). With contact_range > 0 the sites' contact lists
/// between cells are built too (NeighbourLists::ss).
void build_lists(const std::vector<Vec3>& xf, const std::vector<Vec3>& xw, const std::vector<Vec3>& sites,
                 const std::vector<ListCell>& cells, double skin_over_h, int lanes, bool with_sites,
                 bool with_kernel_walls, NeighbourLists& L, double contact_range = 0);

/// Whether a particle may have entered an interaction range since the last build, given the
/// largest fluid and wall displacements since then [m] and each cell's h now.
bool lists_expired(const NeighbourLists& L, const std::vector<ListCell>& cells, double fluid_moved, double wall_moved);

/// Whether the lists were built for particles of these counts (and can be tested for expiry).
bool lists_comparable(const NeighbourLists& L, int n_fluid, int n_wall);

}  // namespace celldry
