// What is measured of a tissue as a whole at the end of a state (docs/model.md 14): the volumes
// of its cells and of its envelope, its porosity, the middle lamella's bonds, the forces between
// the cells and whether any wall has entered another cell.
#pragma once
#include <vector>

#include "core/vec3.hpp"
#include "physics/consistency.hpp"
#include "physics/forces.hpp"
#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

struct TissueMeasurements {
  bool present = false;        // the system is a tissue (Model::tissue active)
  double cells_volume = 0;     // the sum of the cells' wall volumes [m^3]
  double envelope_volume = 0;  // the volume of the convex hull of every wall particle [m^3]
  /// The share of the envelope no cell fills: the intercellular space (and, for a convex hull of a
  /// block of rounded cells, the hollows of its surface).
  double porosity() const { return envelope_volume > 0 ? 1.0 - cells_volume / envelope_volume : 0.0; }
  int lamella_bonds = 0, lamella_broken = 0;  // formed at set-up, broken so far
  int contact_pairs = 0;  // site pairs of different cells nearer than their contact distance
  // per cell, the sum of the forces from other cells on its wall particles (Workspace::ftissue) [N]
  std::vector<Vec3> net_force;
  double largest_net_force = 0;  // the largest |net_force| [N]
  // the sums over every wall particle of the forces between cells and of their torques about the
  // origin: zero by Newton's third law for any configuration [N], [N m]
  Vec3 total_force, total_torque;
  int interpenetrating = 0;  // wall particles inside another cell's wall
  TissueConsistency consistency;  // the tissue's consistency error (physics/consistency.hpp)
};

/// The load a cell's net force is measured against: its fresh turgor on its cross-section,
/// P_T0 pi R0^2 [N].
double net_force_load(const Params& p);

/// Per cell, the sum of the forces from other cells on its wall particles, `ftissue` per wall
/// particle (Workspace::ftissue), in particle order [N]; zeros if ftissue is not sized.
std::vector<Vec3> net_forces_on_cells(const Model& m, const std::vector<Vec3>& ftissue);

/// The tissue's measurements for state s, with the forces of its last evaluation in w; not
/// present (all zero) for a system that is not a tissue.
TissueMeasurements tissue_measurements(const Model& m, const State& s, const Workspace& w);

}  // namespace celldry
