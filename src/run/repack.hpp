// Re-packing the fluid into the wall as it stands (procedure.fluid_repack_iterations): the
// initial packing (law::pack_fluid) fills the wall the cell starts with, but the wall then moves
// (a fresh wall inflates under the turgor, a dried one contracts onto its fluid) and, at zero
// gauge pressure, nothing moves the fluid after it: the share of the cell it fills depends on
// the path the wall took. Packing again once the wall has settled makes that share a property of
// the state instead of its history.
#pragma once
#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

/// Moves every cell's fluid, `iterations` steps of law::pack_fluid against its wall's current
/// positions, normals and curvatures at the cell's current h, stops it, and sets its masses so
/// that its summation density is rho0 everywhere (law::masses_for_density) and its densities to
/// the summed ones. Serial and deterministic.
void repack_fluid(const Model& m, State& s, int iterations);

}  // namespace celldry
