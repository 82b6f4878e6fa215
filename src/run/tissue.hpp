// A tissue: a block of cells of one type, each with its own fluid and wall, placed on a lattice,
// touching their neighbours through the contact forces and bonded to them by the middle lamella
// (docs/model.md 14), dried through the moisture states like the single cell.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "geometry/packing.hpp"
#include "geometry/voronoi.hpp"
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

/// The set-up of a Voronoi tissue (tissue.geometry = voronoi, docs/model.md 14.1): the seeds on the
/// cubic lattice of spacing a, a^3 (1 - porosity) = (4/3) pi R0^3, each moved by up to
/// tissue.jitter a along each axis; every cell the seed's Voronoi cell in the block's box, its
/// faces d_c/2 inside the bisector planes (outer faces on the box), rounded with the softness
/// that gives the block tissue.porosity (bisection); its wall meshed with as many particles as its
/// area holds at the single cell's density (geometry/voronoi.hpp) and its fluid the single cell's
/// lattice wherever it lies at least the gap inside the rounded surface.
struct VoronoiTissue {
  std::vector<CellSpec> cells;
  double lattice_spacing = 0;  // a [m]
  Vec3 lo, hi;                 // the block's box [m]
  double softness = 0;         // the rounding's softness l [m]
  double porosity = 0;         // 1 - the cells' volume / the box's, as meshed
  double gap_porosity = 0;     // the same with sharp edges (l = 0): the least porosity possible
  std::vector<double> volume;  // each cell's volume as meshed [m^3]
  MeshQuality worst;           // the worst of every cell's mesh quality
  SpherePacking packing;       // tissue.seeds = random_packing: the spheres, in cell order (else empty)
};

/// Throws InputError, naming tissue.porosity, if the porosity asked for is below the gaps' share
/// or cannot be reached with the cells still holding their fluid.
VoronoiTissue voronoi_tissue(const Params& p, Resolution res);

/// The contact distance d_c of a cell whose wall mesh has `bonds` bonds of total length
/// bond_length_sum [m]: tissue.contact_distance_um where it is set, else
/// tissue.contact_distance_over_spacing times their mean.
double contact_distance(const Params& p, double bond_length_sum, double bonds);
/// The same at set-up, for the single cell's wall mesh at resolution res [m]. (In the running
/// tissue, Model::tissue, each cell takes its own mesh's mean.)
double contact_distance(const Params& p, Resolution res);

/// Adds the forces between the cells of a built system (Model::tissue): the contact between
/// the sites of every pair of cells and, with tissue.adhesion and tissue.lamella_formed = set_up,
/// the middle-lamella bonds (form_lamella): each
/// wall particle bonded to at most one wall particle of another cell, the pairs nearer than
/// tissue.lamella_capture_over_contact contact distances taken nearest first. A system of one
/// cell gets none (it is the single cell, bit for bit).
void add_tissue_forces(Model& m, State& s);

/// (Re)forms the middle-lamella bonds of a built tissue at the present positions (with `bonds`;
/// without, none): each wall particle bonded to at most one wall particle of another cell, the
/// pairs nearer than tissue.lamella_capture_over_contact contact distances taken nearest first, at
/// rest at their present lengths; every bond intact (State::lamella_broken_at). Called by
/// add_tissue_forces under tissue.lamella_formed = set_up, and by Simulation::form_fresh_lamella
/// at the fresh steady state under fresh_state.
void form_lamella(Model& m, State& s, bool bonds);

/// tissue_cells, initialise and add_tissue_forces; a Voronoi tissue's set-up goes to `voronoi`
/// where it is given.
void initialise_tissue(const Params& p, Resolution res, Model& m, State& s, VoronoiTissue* voronoi = nullptr);

/// One line on a Voronoi tissue's set-up: spacing, porosity, softness, cell sizes, particle
/// counts and mesh quality.
std::string voronoi_summary(const VoronoiTissue& t, const Model& m);

struct TissueResult {
  SeriesResult series;
  int n_cells = 0;
};

/// Runs the moisture series of the tissue p describes and writes DIR/tissue.csv (one row per
/// state), DIR/cells.csv (one row per cell and state), DIR/tissue.json (every number, the
/// parameters, version and seed) and DIR/state_<X>/final.{xyz,data,vtp,pvd} with the cell of
/// every particle. `out` as for a series (run/paper.hpp; its hooks run before the tissue's own).
TissueResult write_tissue(const Params& p, Resolution res, const std::vector<double>& states, const SeriesOutput& out);

/// The block's geometry in words, as every file and report names it: "spheres on a cubic
/// lattice" or "Voronoi cells of porosity 0.2 at set-up".
std::string geometry_description(const Params& p);

/// The spread of a value over the cells: mean, sample standard deviation (0 for one cell), least
/// and greatest; all NaN for none.
struct Spread {
  double mean = NAN, sd = NAN, min = NAN, max = NAN;
};
Spread spread_of(const std::vector<double>& v);
/// The spread over the cells of each cell's projected D/D0 at state st against its fresh state.
Spread cell_diameter_spread(const StateResult& fresh, const StateResult& st);

/// tissue.csv's text; p is the tissue's configuration (its cells' mean values).
std::string tissue_csv(const SeriesResult& r, const Params& p);
/// cells.csv's text, with every cell's own G, t0, a, b and L_p.
std::string tissue_cells_csv(const SeriesResult& r, const Model& m, const Params& p);

}  // namespace celldry
