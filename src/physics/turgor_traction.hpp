// The turgor as a traction on the wall (docs/model.md, "How the turgor reaches the wall"): with
// coupling.turgor_load = wall_traction a uniform pressure on every wall triangle, shared equally
// by its three corners; the SPH fluid then carries only the gauge pressure P - P_T.
#pragma once
#include "core/vec3.hpp"

namespace celldry::law {

struct TurgorTraction {
  double pressure;  // [Pa]
  /// The force on each corner of a triangle of outward area vector `area_vector` (normal times
  /// area): P A / 3.
  Vec3 corner_force(const Vec3& area_vector) const { return area_vector * (pressure / 3.0); }
};

}  // namespace celldry::law
