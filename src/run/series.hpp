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

/// Called with the simulation of each dried state after its moisture is set and before it runs
/// (observers, dumps, fault injection in tests).
using StateHook = std::function<void(Simulation& sim, double x_over_x0)>;

SeriesResult run_series(const Model& model, const State& initial, const std::vector<double>& states,
                        const LogFn& log = {}, const ProgressFn& progress = {}, const StateHook& before_state = {});

/// series.csv text: one row per state, ratios normalised by the fresh state; units in the header.
std::string series_csv(const SeriesResult& r, const std::string& cell);

}  // namespace celldry
