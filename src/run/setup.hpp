// Building a system: each cell's wall and fluid (geometry/), its derived constants and time-step
// limits (physics/), placed at its centre and appended to the system's arrays.
#pragma once
#include <array>
#include <vector>

#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

/// One cell to build: its configuration, the centre of its initial sphere, and whether its wall
/// and fluid are the mirror images (x -> -x, y -> -y, z -> -z) of the cell it would be alone, so
/// that neighbours of a tissue can face each other as mirror images.
struct CellSpec {
  Params p;
  Vec3 centre;
  std::array<bool, 3> mirror{};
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
