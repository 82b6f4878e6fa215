// Time integration, health monitor and steady-state stop for one cell (MODEL section 6).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "physics/forces.hpp"
#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

/// A numerical health problem found by `Simulation::check_health`.
struct HealthReport {
  bool ok = true;
  std::string criterion;  // non_finite | density_out_of_band | fluid_leak | inverted_triangle | degenerate_triangle
                          // | particles_escaped (thrown by the neighbour search)
                          // | wall_oscillation (found by run_to_steady)
  std::string message;
  std::vector<int> particle_ids;  // offending particles or triangles, 0-based, of kind id_kind
  std::string id_kind;            // fluid | wall | triangle | (empty: none)
  int leaked_fluid = 0;
};

/// One sample of the steady-state monitor.
struct MonitorSample {
  std::int64_t step = 0;
  double time = 0, volume = 0, radius = 0, pressure = 0, rms_speed = 0, kinetic_energy = 0, mce = 0;
};

struct Progress {
  std::int64_t step = 0, max_steps = 0;
  double time = 0, steps_per_s = 0, eta_s = 0, volume_drift = 0, radius_drift = 0, rms_speed = 0;
};

struct RunOutcome {
  bool steady = false;
  std::string stop_reason;  // steady_state | step_budget_exhausted | <health criterion>
  std::string message;
  std::int64_t steps = 0;
  double simulated_time = 0, wall_time = 0;
  HealthReport health;
  std::vector<MonitorSample> history;
  PhaseTimes phases;  // wall-clock seconds per phase in this run (since the last (re)start)
  std::int64_t particles = 0;  // fluid + wall particles stepped
  std::int64_t steps_this_run = 0;  // steps since the last (re)start (the phases' denominator)
  int threads = 0;                  // OpenMP threads of this run
  std::string kernel_isa;           // instruction set of the force kernels (core/isa.hpp)
  double time_step = 0;  // dt used [s]
  double damping_off_at = -1;  // steady.method = relaxation: simulated time the damping went off [s] (-1: never)
};

/// One line like LAMMPS's loop summary: steps, loop time, particle-steps/s and the share per phase.
std::string performance_summary(const RunOutcome& o);

/// What run_to_steady has seen so far (for checkpoints: a restarted run decides exactly as the
/// uninterrupted one).
struct RunMonitor {
  std::vector<MonitorSample> history;
  int oscillating_checks = 0;
  double wall_time = 0;  // wall-clock seconds spent before this (re)start
};

/// What the integrator carries from one step to the next besides the State: the Verlet lists'
/// reference (positions and h at their last rebuild) and the accelerations of the last force
/// evaluation. Those were computed with the half-step velocities and the density before its
/// update, so they cannot be recomputed from the State; a restart needs them for bit-for-bit.
struct IntegratorState {
  bool lists_valid = false;
  std::vector<Vec3> xf_ref, xw_ref;
  double h_ref = 0;
  std::vector<Vec3> fluid_acceleration;  // [m/s^2]
  std::vector<Vec3> wall_force;          // [N]
};

class Simulation {
 public:
  Simulation(Model model, State state);

  /// One velocity-Verlet step of all particles, density and mass.
  void step();
  /// Runs until steady state, a health failure or the step budget; `resume` continues the monitor
  /// of an interrupted run (restored with `restore`).
  RunOutcome run_to_steady(const std::function<void(const Progress&)>& progress = {}, const RunMonitor* resume = nullptr);

  /// Moisture state X/X0: turgor P_T0 X, Pi = Pi0 X, contraction target factor 1 - (a/b)(1 - X).
  /// Requires the fresh reference (record_fresh_reference) for X < 1.
  void set_moisture(double x_over_x0);
  /// Records the current bond lengths as L0' (the fully turgid reference).
  void record_fresh_reference();

  HealthReport check_health() const;
  bool all_finite() const;
  MonitorSample sample() const;
  /// rms speed of the wall particles, relative to their mean velocity, at the last half step
  /// (v_{n+1/2}) and at the full step [m/s].
  /// A wall oscillating at the time-step frequency (period-2 instability) has a large half-step
  /// speed while the full-step speed stays small.
  double wall_half_step_rms() const { return wall_half_step_rms_; }
  double wall_rms_speed() const;

  const Model& model() const { return m_; }
  const State& state() const { return s_; }
  State& mutable_state() { return s_; }
  const Workspace& workspace() const { return w_; }
  const PhaseTimes& phase_times() const { return w_.times; }
  /// Recomputes forces for the current state (after external changes to the state).
  void refresh_forces();
  /// Extra uniform pressure on the wall triangles (validation of the membrane law).
  void set_imposed_pressure(double pressure_pa);
  /// Calls `fn` with the monitor at every health check whose step is a multiple of `every`
  /// (and the run goes on); 0 switches it off.
  void set_checkpointer(std::int64_t every, std::function<void(const Simulation&, const RunMonitor&)> fn) {
    checkpoint_every_ = every;
    checkpointer_ = std::move(fn);
  }
  /// Continues from a checkpointed state: the state and the integrator's carried data.
  void restore(const State& state, const IntegratorState& carried);
  IntegratorState integrator_state() const;
  /// The state at the last health check that passed (for crash snapshots).
  const State& last_good_state() const { return last_good_; }
  /// Calls `fn` from run_to_steady every `every` steps (and at the start); 0 switches it off.
  void set_observer(std::int64_t every, std::function<void(const Simulation&)> fn) {
    observe_every_ = every;
    observer_ = std::move(fn);
  }

 private:
  /// s.h from the wall's current size (when it follows the diameter); every thread of the team
  /// calls it.
  void update_smoothing_length(const Team& team);
  void update_drying();
  Model m_;
  State s_;
  Workspace w_;
  ImposedPressure imposed_;
  std::vector<double> tri_area0_;
  double wall_half_step_rms_ = 0;  // rms wall speed at the last half step [m/s]
  struct {
    Vec3 position;         // sum of the wall's positions [m]
    double distance = 0;   // sum of their distances from the centroid [m]
  } smoothing_sums_;       // update_smoothing_length's sums, shared by the team's threads
  std::int64_t observe_every_ = 0;
  std::function<void(const Simulation&)> observer_;
  std::int64_t checkpoint_every_ = 0;
  std::function<void(const Simulation&, const RunMonitor&)> checkpointer_;
  State last_good_;
};

}  // namespace celldry
