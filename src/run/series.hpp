// The moisture-domain series (docs/model.md, section 5.4): the fresh state once, then every dried state from
// the fresh steady state. A failed state is recorded with its reason; the others go on.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "run/concurrent.hpp"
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

/// Checkpoints of a series: every state's folder holds checkpoint.ckpt (+ .prev) while it runs and
/// final.ckpt once it has finished (steady or failed). With `resume`, finished states found there
/// are loaded instead of run, and an interrupted state continues from its last checkpoint, bit
/// for bit as if it had not been interrupted.
struct CheckpointOptions {
  std::function<std::string(double x_over_x0)> dir_for;
  std::int64_t every = 0;  // steps between checkpoints while a state runs (0: finished states only)
  bool resume = true;
};

/// Runs the fresh state on the caller's threads, then the dried states, up to `jobs` at a time
/// (run/concurrent.hpp), sharing omp_get_max_threads() threads: they are independent, each
/// starting from the fresh steady state. With a `pool`, the dried states are instead items of
/// pool->for_each with priority `pool_priority` (`jobs` is not used), run by the pool's workers
/// alongside its other work. The results are the same for any `jobs` or pool. With jobs > 1 or a
/// pool the hooks, `log` and `progress` are called from worker threads, for different states at
/// once.
SeriesResult run_series(const Model& model, const State& initial, const std::vector<double>& states,
                        const LogFn& log = {}, const ProgressFn& progress = {}, const SeriesHooks& hooks = {},
                        const CheckpointOptions* checkpoints = nullptr, int jobs = 1, TaskPool* pool = nullptr,
                        int pool_priority = 0);

/// The states a series holds in memory at once (the memory check's count): the fresh state and
/// up to `jobs` dried states running from it.
inline int series_states_held(int jobs) { return 1 + jobs; }

/// series.csv text: one row per state, ratios normalised by the fresh state; units in the header.
std::string series_csv(const SeriesResult& r, const Params& p);

}  // namespace celldry
