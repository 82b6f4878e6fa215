// A tissue: a block of cells of one type, each with its own fluid and wall, placed on a lattice,
// touching their neighbours through the contact forces and bonded to them by the middle lamella
// (docs/model.md 14), dried through the moisture states like the single cell.
#pragma once
#include <string>
#include <vector>

#include "run/paper.hpp"
#include "run/series.hpp"
#include "run/setup.hpp"

namespace celldry {

/// Cell `index` of a tissue of p: p with its G, t0, a, b and L_p drawn about p's values with the
/// coefficients of variation tissue.*_cv (log-normal: the mean and CV as asked, always positive),
/// from a stream seeded by p.seed and the index. Throws InputError, naming the cell and key, if a
/// drawn value is not allowed (a or b above 1, a > b, a turgor above the drawn wall's limit).
Params varied_cell(const Params& p, int index);

/// The cells of the tissue block p asks for (tissue.geometry, tissue.lattice, tissue.cells_*):
/// spheres of the cell's R0, their centres 2 R0 + d_c apart (d_c the contact distance), cell
/// (0, 0, 0) at the origin. On the cubic lattice a cell with an odd index along an axis is the
/// mirror image of its neighbour along it, so every pair of neighbours faces as mirror images.
/// Each cell's parameters are varied_cell's.
std::vector<CellSpec> tissue_cells(const Params& p, Resolution res);

/// The contact distance d_c of a cell: tissue.contact_distance_over_spacing times the mean
/// bond length of its wall mesh at set-up [m].
double contact_distance(const Params& p, Resolution res);

/// Adds the forces between the cells of a built system (Model::tissue): the contact between
/// the sites of every pair of cells and, with tissue.adhesion, the middle-lamella bonds: each
/// wall particle bonded to at most one wall particle of another cell, the pairs nearer than
/// tissue.lamella_capture_over_contact contact distances taken nearest first. A system of one
/// cell gets none (it is the single cell, bit for bit).
void add_tissue_forces(Model& m, State& s);

/// tissue_cells, initialise and add_tissue_forces.
void initialise_tissue(const Params& p, Resolution res, Model& m, State& s);

struct TissueResult {
  SeriesResult series;
  int n_cells = 0;
};

/// Runs the moisture series of the tissue p describes and writes DIR/tissue.csv (one row per
/// state), DIR/cells.csv (one row per cell and state), DIR/tissue.json (every number, the
/// parameters, version and seed) and DIR/state_<X>/final.{xyz,data,vtp,pvd} with the cell of
/// every particle. `out` as for a series (run/paper.hpp; its hooks run before the tissue's own).
TissueResult write_tissue(const Params& p, Resolution res, const std::vector<double>& states, const SeriesOutput& out);

/// tissue.csv's text; p is the tissue's configuration (its cells' mean values).
std::string tissue_csv(const SeriesResult& r, const Params& p);
/// cells.csv's text, with every cell's own G, t0, a, b and L_p.
std::string tissue_cells_csv(const SeriesResult& r, const Model& m, const Params& p);

}  // namespace celldry
