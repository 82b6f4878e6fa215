// The steady-state stop (docs/model.md, "Steady state"): the criteria that a state has stopped
// changing, measured over a window of simulated time on every cell.
#pragma once
#include <cstdint>
#include <vector>

#include "config/params.hpp"
#include "state/state.hpp"

namespace celldry {

/// One cell at one check.
struct CellSample {
  double volume = 0, radius = 0, pressure = 0, rms_speed = 0, kinetic_energy = 0, mce = 0;
  // in a tissue: the magnitude of the sum of the forces from other cells on the cell, and between
  // plates the plates' pushes too, over the load P_T0 pi R0^2 (0 for a cell alone)
  double net_force = 0;
};

/// One sample of the steady-state monitor: every cell at one check.
struct MonitorSample {
  std::int64_t step = 0;
  double time = 0;
  std::vector<CellSample> cells;
};

/// The relative drifts of the cells over the window, the largest over the cells (1 where no
/// sample is a window old yet).
struct Drifts {
  bool have_window = false;
  double volume = 1, radius = 1, pressure = 1;
};

class SteadyStateDetector {
 public:
  /// The window, minimum time and tolerances of the method of `p` (steady.method) at step dt.
  SteadyStateDetector(const Params& p, double dt);

  /// Drifts of `now` from the newest sample in `history` at least a window older; under the
  /// relaxation method's undamped verification only samples taken after `verify_from` count, and
  /// after a re-packing of the fluid (State::repacked_at) only those taken since.
  /// Volume and radius drift relative to their value now, the mean pressure relative to the
  /// cell's turgor.
  Drifts drifts(const std::vector<MonitorSample>& history, const MonitorSample& now, const State& s) const;

  /// Whether the state is steady: a window old, past the minimum time and the ramp, every drift
  /// and the rms fluid speed of every cell and the wall's half-step speed below tolerance.
  bool criteria_hold(const Drifts& d, const MonitorSample& now, const State& s, double wall_half_step_speed) const;

  /// Whether the net force on every cell is below steady.net_force_tol (a NaN is not). Under the
  /// relaxation method criteria_hold asks it only while the damping is on; the end of the undamped
  /// verification asks it again, so that a steady state is one where every criterion holds at once.
  bool net_forces_hold(const MonitorSample& now) const;

  double window() const { return window_; }

 private:
  const Params& p_;
  double dt_, window_, min_time_;
};

}  // namespace celldry
