// Building a system: each cell's wall and fluid (geometry/), its derived constants and time-step
// limits (physics/), placed at its centre and appended to the system's arrays.
#pragma once
#include <memory>
#include <array>
#include <vector>

#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

/// One cell to build: its configuration, the centre of its initial sphere, and whether its wall
/// and fluid are the mirror images (x -> -x, y -> -y, z -> -z) of the cell it would be alone, so
/// that neighbours of a tissue can face each other as mirror images.
/// A cell's initial shape where it is not the sphere of its radius (the cells of a Voronoi tissue,
/// run/tissue.hpp): its wall mesh (closed, outward-oriented) and its fluid lattice points, both
/// about the cell's centroid, and the lattice's spacing.
struct CellShape {
  std::vector<Vec3> wall;
  std::vector<std::array<int, 3>> triangles;
  std::vector<Vec3> fluid;
  double fluid_spacing = 0;  // [m]
};

struct CellSpec {
  Params p;
  Vec3 centre;
  std::array<bool, 3> mirror{};
  std::shared_ptr<const CellShape> shape = nullptr;  // null: the sphere of p's radius
};

/// Builds the model and the initial particles of a system of cells, cell after cell (docs/model.md,
/// "Initial geometry"). Every cell is built at the origin and then moved to its centre, so it
/// has the topology, masses and constants it would have alone. The system's options (numerics,
/// steady state, procedure, analysis, coupling.turgor_load, coupling.virtual_particles) are the
/// first cell's; every cell must name the same. Throws InputError if numerics.time_step_s (the
/// dynamic method's step) exceeds a cell's stability limit, or the cells' options differ.
void initialise(const std::vector<CellSpec>& cells, Resolution res, Model& model, State& state);

/// A single cell at the origin.
void initialise(const Params& p, Resolution res, Model& model, State& state);

/// Removes every fluid particle from a built system: its walls alone (the membrane validation).
void remove_fluid(Model& model, State& state);

}  // namespace celldry
