// The time-step limits of a cell (docs/model.md, "Time step"): the SPH fluid's CFL and viscous
// limits, the wall's spring and damped-spring limits from its stiffness and damping operators, and
// the wall-fluid coupling's.
#pragma once
#include "state/model.hpp"

namespace celldry {

/// The limits of cell c of a model whose bond coefficients are set, at the wall positions of s.
TimeStepLimits stability_limits(const Model& m, const State& s, int c);

}  // namespace celldry
