// The procedure for one dryness state (docs/model.md, "The procedure"): fresh state to steady
// state, record L0' and the fresh metrics; for a dried state continue from the fresh steady state.
#pragma once
#include <functional>
#include <optional>
#include <string>

#include "analysis/metrics.hpp"
#include "physics/consistency.hpp"
#include "run/tissue_metrics.hpp"
#include "run/simulation.hpp"

namespace celldry {

/// What is measured of one cell at the end of a state.
struct CellMeasurements {
  Consistency consistency;
  FluidConsistency fluid_consistency;
  FluidSummary fluid;
  WallGeometry wall;
  ProjectedMetrics projected;
  int leaked_fluid = 0;
  /// The fluid's volume sum m/rho over the volume inside the wall [-].
  double fluid_volume_share() const { return wall.volume > 0 ? fluid.volume / wall.volume : 0.0; }
};

struct Measurements {
  std::vector<CellMeasurements> cells;  // in cell order
  TissueMeasurements tissue;            // the tissue as a whole (present for a tissue only)
  /// The cell of a single-cell system (the products of `run`, `series` and `paper`; zeros for a
  /// state that was not run); throws std::logic_error for a system of several cells.
  const CellMeasurements& one_cell() const;
};

Measurements measure(const Simulation& sim);

struct StateResult {
  double x_over_x0 = 1;
  double turgor = 0;   // [Pa]: the drying law's, or (a cell that holds its water) the fluid's
  double osmotic = 0;  // the osmotic potential Pi [Pa]
  /// The water potential Psi = P + Pi [Pa]: the potential of the surroundings the cell would be in
  /// equilibrium with (0 under the paper's drying, where P = -Pi).
  double water_potential() const { return turgor + osmotic; }
  RunOutcome outcome;
  Measurements metrics;
  bool ok() const { return outcome.steady; }
};

struct ProcedureResult {
  StateResult fresh;
  std::optional<StateResult> dried;  // present for X/X0 < 1 (if the fresh state succeeded)
  const StateResult& target() const { return dried ? *dried : fresh; }
  int n_fluid = 0, n_wall = 0;
};

using LogFn = std::function<void(const std::string&)>;
using ProgressFn = std::function<void(const std::string& label, const Progress&)>;

/// Runs `sim` from its current state to steady state and measures it; `label` names it in the log.
StateResult run_state(Simulation& sim, const std::string& label, const LogFn& log = {}, const ProgressFn& progress = {},
                      const RunMonitor* resume = nullptr);

/// Runs the fresh state, then (if x_over_x0 < 1) the dried state from the fresh steady state.
/// Numerical failures are recorded in the outcome, not thrown.
ProcedureResult run_procedure(const Model& model, const State& initial, double x_over_x0,
                              const LogFn& log = {}, const ProgressFn& progress = {});

/// Starting from a fresh steady simulation (reference recorded), runs one dried state.
StateResult run_dried_state(const Simulation& fresh_steady, double x_over_x0, const LogFn& log = {},
                            const ProgressFn& progress = {});

}  // namespace celldry
