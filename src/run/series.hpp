// The moisture-domain series (MODEL section 6): the fresh state once, then every dried state from
// the fresh steady state. A failed state is recorded with its reason; the others go on.
#pragma once
#include <vector>

#include "run/procedure.hpp"

namespace celldry {

struct SeriesResult {
  StateResult fresh;
  std::vector<StateResult> states;  // in the order asked, X/X0 = 1 included (= the fresh state)
  int n_fluid = 0, n_wall = 0;
  double wall_time = 0;
  bool all_ok() const;
};

/// Optional calls around every state (the fresh one included): observers and dumps, fault
/// injection in tests.
struct SeriesHooks {
  /// after the state's moisture is set, before it runs
  std::function<void(Simulation& sim, double x_over_x0)> before_state;
  /// after it ran (steady or not), with its result
  std::function<void(const Simulation& sim, const StateResult& result)> after_state;
};

SeriesResult run_series(const Model& model, const State& initial, const std::vector<double>& states,
                        const LogFn& log = {}, const ProgressFn& progress = {}, const SeriesHooks& hooks = {});

/// series.csv text: one row per state, ratios normalised by the fresh state; units in the header.
std::string series_csv(const SeriesResult& r, const std::string& cell);

}  // namespace celldry
