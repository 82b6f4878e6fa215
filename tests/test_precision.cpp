// numerics.sph_precision = single (the SPH pair forces in float, docs/model-choices.md) against the
// default double: the same steady states to the tolerances set for an acceleration (D/D0 within
// 0.002, MCE within 0.2 percentage points), at coarse resolution, for every cell's fresh state and
// a dried one (grape at X/X0 = 0.3, not 0.1: at coarse resolution its 0.1 state buckles into a
// path-dependent dent, test_relaxation.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "run/setup.hpp"
#include "run/procedure.hpp"

using namespace celldry;

namespace {
ProcedureResult run(const std::string& cell, double x, const std::string& precision) {
  Model m;
  State s;
  initialise(load_params(cell, {"numerics.sph_precision=" + precision}), Resolution::Coarse, m, s);
  return run_procedure(m, s, x);
}
}  // namespace

TEST(Precision, SingleSphReachesTheSteadyStatesOfDouble) {
  const std::vector<std::pair<const char*, double>> cases = {{"apple", 0.1}, {"potato", 0.1}, {"grape", 0.3}, {"carrot", 0.1}};
  for (const auto& [cell, x] : cases) {
    SCOPED_TRACE(cell);
    const auto d = run(cell, x, "double");
    const auto f = run(cell, x, "single");
    ASSERT_TRUE(d.fresh.ok() && d.dried && d.dried->ok()) << d.target().outcome.message;
    ASSERT_TRUE(f.fresh.ok() && f.dried && f.dried->ok()) << f.target().outcome.message;
    const double D0_d = d.fresh.metrics.one_cell().projected.mean.diameter, D0_f = f.fresh.metrics.one_cell().projected.mean.diameter;
    EXPECT_NEAR(D0_f / D0_d, 1.0, 0.002);  // the fresh diameter itself
    EXPECT_NEAR(f.dried->metrics.one_cell().projected.mean.diameter / D0_f, d.dried->metrics.one_cell().projected.mean.diameter / D0_d, 0.002);
    EXPECT_NEAR(f.fresh.metrics.one_cell().consistency.mce, d.fresh.metrics.one_cell().consistency.mce, 0.002);
    EXPECT_NEAR(f.dried->metrics.one_cell().consistency.mce, d.dried->metrics.one_cell().consistency.mce, 0.002);
    // and the two are not the same run: single precision changes the bits
    EXPECT_NE(f.dried->metrics.one_cell().wall.volume, d.dried->metrics.one_cell().wall.volume);
  }
}
