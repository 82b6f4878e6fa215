// The fluid's bookkeeping through a drying series at coarse resolution (label "long"):
// fluid.density_method = summation with the packed initial fluid keeps the fluid's volume share
// of the cell and its density consistent with the particle positions, where the continuity
// density drifts from them (issue 24; docs/model-choices.md, "The fluid's density").
#include <gtest/gtest.h>

#include <cmath>

#include "config/params.hpp"
#include "run/series.hpp"
#include "run/setup.hpp"

using namespace celldry;

namespace {
SeriesResult series(const std::vector<std::string>& sets) {
  Model m;
  State s;
  initialise(load_params("apple", sets), Resolution::Coarse, m, s);
  return run_series(m, s, {1.0, 0.5, 0.1});
}
}  // namespace

TEST(FluidDensity, SummationKeepsTheFluidsShareOfTheCellAndAgreesWithThePositions) {
  const SeriesResult r = series({"fluid.density_method=summation", "procedure.fluid_packing_iterations=300"});
  ASSERT_TRUE(r.all_ok());
  const double fresh = r.states.front().metrics.one_cell().fluid_volume_share();
  EXPECT_GT(fresh, 0.9);  // the packed fluid fills the cell up to the gap
  for (const StateResult& st : r.states) {
    const CellMeasurements& c = st.metrics.one_cell();
    EXPECT_NEAR(c.fluid_volume_share() / fresh, 1.0, 0.02) << "X/X0 = " << st.x_over_x0;
    EXPECT_NEAR(c.fluid_consistency.bulk_summation_density / c.fluid_consistency.bulk_density, 1.0, 1e-6)
        << "X/X0 = " << st.x_over_x0;
  }
}

TEST(FluidDensity, TheContinuityDensityDriftsFromThePositions) {
  // the default, for comparison: its fluid claims ever more of the cell and its particles are
  // packed ever tighter than its density says (coarse: share 0.712 -> 0.990, summation 998 ->
  // 1065 kg/m^3 at X/X0 = 0.1, docs/model-choices.md)
  const SeriesResult r = series({});
  ASSERT_TRUE(r.all_ok());
  const CellMeasurements& fresh = r.states.front().metrics.one_cell();
  const CellMeasurements& dried = r.states.back().metrics.one_cell();
  EXPECT_GT(dried.fluid_volume_share() / fresh.fluid_volume_share(), 1.2);
  EXPECT_GT(dried.fluid_consistency.bulk_summation_density / dried.fluid_consistency.bulk_density, 1.05);
}
