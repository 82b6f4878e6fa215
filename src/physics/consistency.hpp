// The model consistency error (docs/model.md, "Model consistency error"): at a steady state the
// wall's tension across a plane through the cell's centre balances the turgor on the plane's
// cross-section (Young-Laplace). The wall's side is the force its terms' evaluators give across
// the cut, the very forces the kernels apply.
#pragma once
#include <vector>

#include "core/vec3.hpp"
#include "state/model.hpp"

namespace celldry {

struct Consistency {
  double model_hoop = 0;        // mean over planes of the wall's force across the plane [N]
  double theory_hoop = 0;       // P pi R^2 [N]
  double radius = 0;            // R used [m]
  double pressure = 0;          // P used [Pa]
  double mce = 0;               // (model - theory) / theory [-]
  double mce_wall_radius = 0;   // the same with R = volume-equivalent wall radius, for reference
};

/// The consistency error of one cell: the bond forces (stiff, contraction, dashpot) and, with
/// analysis.mce_include_bending, the bending forces of the hinges straddling each plane.
Consistency model_consistency(const Model& m, const State& s, int cell);

/// Directions spread over a hemisphere (Fibonacci), the first three the coordinate axes.
std::vector<Vec3> plane_normals(int n);

}  // namespace celldry
