// The relaxation method (steady.method = relaxation) against the paper-faithful dynamic
// method at coarse resolution (label "long"): the same steady state (D/D0 within 0.002, MCE within
// 0.2 percentage points) in fewer steps; its time step, its stages, and the mass-transfer cap.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "run/setup.hpp"
#include "run/procedure.hpp"

using namespace celldry;

namespace {

ProcedureResult run(const std::string& cell, double x, std::vector<std::string> sets) {
  Model m;
  State s;
  initialise(load_params(cell, sets), Resolution::Coarse, m, s);
  return run_procedure(m, s, x);
}

}  // namespace

TEST(Relaxation, TimeStepIsTheSafetyFactorTimesTheSmallestLimit) {
  for (const char* cell : {"apple", "carrot"}) {
    Model m;
    State s;
    initialise(load_params(cell), Resolution::Paper, m, s);
    EXPECT_TRUE(m.relaxation());
    EXPECT_DOUBLE_EQ(m.dt, m.p.relaxation_dt_safety * m.limits.min()) << cell;
    Model d;
    initialise(load_params(cell, {"steady.method=dynamic"}), Resolution::Paper, d, s);
    EXPECT_DOUBLE_EQ(d.dt, d.p.time_step) << cell;
  }
}

// The acceptance test of the relaxation method at coarse resolution: for each cell, the fresh state
// and a dried state reached by both methods agree; the relaxation method needs fewer steps.
// Grape is compared at X/X0 = 0.3, not 0.1: at coarse resolution its X/X0 = 0.1 state buckles
// (R/R0 = 0.96-0.97) and which dent it settles into depends on the path, in the dynamic method
// too: its own ramp of 5, 10 or 20 us gives D/D0 = 0.6539, 0.6538, 0.6483 and MCE = -0.68%,
// -0.46%, -1.18% (docs/model-choices.md, "Reaching the steady state"). At paper resolution the
// two methods agree there as well (docs/performance.md).
TEST(Relaxation, SameSteadyStateAsTheDynamicMethodInFewerSteps) {
  const std::vector<std::pair<const char*, double>> cases = {{"apple", 0.1}, {"potato", 0.1}, {"grape", 0.3}, {"carrot", 0.1}};
  for (const auto& [cell, x] : cases) {
    SCOPED_TRACE(cell);
    const auto dyn = run(cell, x, {"steady.method=dynamic"});
    const auto rel = run(cell, x, {"steady.method=relaxation"});
    ASSERT_TRUE(dyn.fresh.ok() && dyn.dried && dyn.dried->ok()) << dyn.target().outcome.message;
    ASSERT_TRUE(rel.fresh.ok() && rel.dried && rel.dried->ok()) << rel.target().outcome.message;
    const auto d_dyn = dyn.dried->metrics.one_cell().projected.mean.diameter / dyn.fresh.metrics.one_cell().projected.mean.diameter;
    const auto d_rel = rel.dried->metrics.one_cell().projected.mean.diameter / rel.fresh.metrics.one_cell().projected.mean.diameter;
    EXPECT_NEAR(d_rel, d_dyn, 0.002);
    EXPECT_NEAR(rel.fresh.metrics.one_cell().consistency.mce, dyn.fresh.metrics.one_cell().consistency.mce, 0.002);
    EXPECT_NEAR(rel.dried->metrics.one_cell().consistency.mce, dyn.dried->metrics.one_cell().consistency.mce, 0.002);
    EXPECT_LT(rel.fresh.outcome.steps + rel.dried->outcome.steps, dyn.fresh.outcome.steps + dyn.dried->outcome.steps);
  }
}

// The damping is switched off before the end, and the state is declared steady only after a whole
// window of the undamped equations.
TEST(Relaxation, EndsWithAWindowOfTheUndampedEquations) {
  const auto r = run("apple", 0.5, {});
  ASSERT_TRUE(r.dried && r.dried->ok()) << r.target().outcome.message;
  for (const StateResult* st : {&r.fresh, &*r.dried}) {
    const auto& o = st->outcome;
    EXPECT_GT(o.damping_off_at, 0.0);
    EXPECT_GE(o.simulated_time - o.damping_off_at, load_params("apple").relaxation_window * (1 - 1e-9));
    EXPECT_NE(o.message.find("undamped"), std::string::npos) << o.message;
  }
  const auto d = run("apple", 0.5, {"steady.method=dynamic"});
  EXPECT_EQ(d.dried->outcome.damping_off_at, -1.0);
}

// A tenfold permeability would make the explicit mass update unstable for lighter fluid particles
// (procedure.dried_fluid_mass = scaled: grape's masses drop to 0.26 of the fresh ones, and the
// run blew up before the cap). The cap keeps it stable and the result equals the dynamic one.
TEST(Relaxation, FasterMassTransferIsCappedAtItsStabilityMargin) {
  const auto rel = run("grape", 0.1, {"procedure.dried_fluid_mass=scaled"});
  ASSERT_TRUE(rel.dried && rel.dried->ok()) << rel.target().outcome.message;
  const auto dyn = run("grape", 0.1, {"procedure.dried_fluid_mass=scaled", "steady.method=dynamic"});
  ASSERT_TRUE(dyn.dried && dyn.dried->ok()) << dyn.target().outcome.message;
  EXPECT_NEAR(rel.dried->metrics.one_cell().projected.mean.diameter / rel.fresh.metrics.one_cell().projected.mean.diameter,
              dyn.dried->metrics.one_cell().projected.mean.diameter / dyn.fresh.metrics.one_cell().projected.mean.diameter, 0.002);
}
