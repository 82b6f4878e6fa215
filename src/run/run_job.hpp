// The `run` job: one dryness state of one cell to its steady state (a dried state after its fresh
// state), with its files: the same for the command line and the Python module.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "run/procedure.hpp"
#include "state/model.hpp"

namespace celldry {

struct RunJob {
  Params params;
  Resolution resolution = Resolution::Paper;
  double x_over_x0 = 1.0;
  /// The state's files: DIR/summary.json, history.csv (and history_fresh.csv), final.*, the
  /// checkpoints; a dried state's fresh state in DIR/fresh.
  std::string dir;
  std::int64_t dump_every = 0;           // trajectory frame every N steps of the target state (0: none)
  std::int64_t checkpoint_every = 50000;  // steps between checkpoints of a running state (0: none)
  bool resume = true;  // load a finished state and continue an interrupted one found in DIR
  LogFn log;
  ProgressFn progress;
  std::function<void(const Model&)> on_built;  // called with the model once it is built, before it runs
};

struct RunJobResult {
  Model model;
  ProcedureResult result;
  nlohmann::json summary;  // what DIR/summary.json holds
  std::string summary_path;
  double wall_time = 0;  // [s]
};

/// The states a run holds in memory at once (the memory check's count): a dried run keeps its
/// fresh state.
inline int run_states_held(double x_over_x0) { return x_over_x0 < 1.0 ? 2 : 1; }

/// Runs the job and writes its files (numerical failures are recorded in the result and its
/// files, not thrown). Throws InputError for a refused configuration, IoError for a file that
/// cannot be written.
RunJobResult run_job(const RunJob& job);

}  // namespace celldry
