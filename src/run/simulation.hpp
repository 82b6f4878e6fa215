// One state of a system run to its steady state (docs/model.md, "The procedure"): the
// integrator, the health monitor and the steady-state stop together, and the drying state.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "physics/forces.hpp"
#include "run/health.hpp"
#include "run/integrator.hpp"
#include "run/steady.hpp"
#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

struct Progress {
  std::int64_t step = 0, max_steps = 0;
  double time = 0, steps_per_s = 0, eta_s = 0, volume_drift = 0, radius_drift = 0, rms_speed = 0;
  // a tissue: the largest net force from other cells on a cell, over P_T0 pi R0^2 (0 otherwise),
  // and the wall's rms half-step speed relative to the tissue's mean velocity [m/s]
  double net_force = 0, wall_speed = 0;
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
  double repacked_at = -1;     // procedure.fluid_repack_iterations: simulated time the fluid was packed again [s] (-1: never)
  // steady.method = relaxation: verifications that ended with a cell's net force above
  // steady.net_force_tol, the damping then going back on (in this run, since the last (re)start)
  int reverifications = 0;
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

class Simulation {
 public:
  Simulation(Model model, State state);

  /// One step (Integrator::step).
  void step() { integrator_.step(); }
  /// Runs until steady state, a health failure or the step budget; `resume` continues the monitor
  /// of an interrupted run (restored with `restore`).
  RunOutcome run_to_steady(const std::function<void(const Progress&)>& progress = {}, const RunMonitor* resume = nullptr);

  /// Moisture state X/X0 of every cell (law::DryingLaw): turgor P_T0 X, Pi = Pi0 X, contraction
  /// target factor 1 - (a/b)(1 - X), reached over the method's ramp. Requires the fresh reference
  /// (record_fresh_reference) for X < 1.
  void set_moisture(double x_over_x0);
  /// Records the current bond lengths as L0' (the fully turgid reference).
  void record_fresh_reference();
  /// Under tissue.lamella_formed = fresh_state (with tissue.adhesion, in a tissue): forms the
  /// middle-lamella bonds at the present positions, the fresh steady state (Integrator::form_lamella);
  /// returns how many. Otherwise does nothing and returns -1.
  int form_fresh_lamella();
  /// The compression test's plates (State::plates): moves them to target.lower and
  /// target.upper, from where they are over the relaxation ramp (relaxation.ramp_time_s, or
  /// procedure.ramp_time_s), or puts them there at once if they were not active. Every cell's
  /// drying state stays where it is (its ramp is over); the state's clock restarts.
  void set_plates(const Plates& target);
  /// From now on every cell's content is sealed (the undrained compression test): the wall's
  /// traction is the pressure of the content it holds now (sealed_pressure, bulk modulus
  /// `modulus` [Pa]), the present turgor at the present volume. The SPH particles go on as before,
  /// their gauge pressure measured from gauge_reference (docs/model.md 15 says why). A cell that
  /// holds its water under water-loss drying is left as it is: it exchanges no mass already, and
  /// its traction is its held fluid's.
  void seal(double modulus);
  /// The sealed content's mass of every sealed cell (mass[c], kg; a cell not sealed is left as it
  /// is), changed at once: the water that left, or entered, a sealed cell in the compression test's
  /// time (docs/model.md 15). The plates stay where they are; the state's clock restarts.
  void set_sealed_mass(const std::vector<double>& mass);

  HealthReport check_health() const { return celldry::check_health(model(), state(), triangle_area0_); }
  bool all_finite() const { return celldry::all_finite(state()); }
  MonitorSample sample() const;
  /// See Integrator::wall_half_step_rms; wall_rms_speed is the same at the full step [m/s].
  double wall_half_step_rms() const { return integrator_.wall_half_step_rms(); }
  double wall_rms_speed() const {
    return largest_cell_rms_speed(model(), state().vw, state().plates.active ? &state().xw : nullptr);
  }

  const Model& model() const { return integrator_.model(); }
  const State& state() const { return integrator_.state(); }
  State& mutable_state() { return integrator_.mutable_state(); }
  const Workspace& workspace() const { return integrator_.workspace(); }
  const PhaseTimes& phase_times() const { return integrator_.workspace().times; }
  /// Recomputes forces for the current state (after external changes to the state).
  void refresh_forces() { integrator_.refresh_forces(); }
  /// Extra uniform pressure on the wall triangles (validation of the membrane law).
  void set_imposed_pressure(double pressure_pa) { integrator_.set_imposed_pressure(pressure_pa); }
  /// Calls `fn` with the monitor at every health check whose step is a multiple of `every`
  /// (and the run goes on); 0 switches it off.
  void set_checkpointer(std::int64_t every, std::function<void(const Simulation&, const RunMonitor&)> fn) {
    checkpoint_every_ = every;
    checkpointer_ = std::move(fn);
  }
  /// Continues from a checkpointed state: the state and the integrator's carried data.
  void restore(const State& state, const IntegratorState& carried) { integrator_.restore(state, carried); }
  IntegratorState integrator_state() const { return integrator_.carried(); }
  /// The state at the last health check that passed (for crash snapshots).
  const State& last_good_state() const { return last_good_; }
  /// Calls `fn` from run_to_steady every `every` steps (and at the start); 0 switches it off.
  void set_observer(std::int64_t every, std::function<void(const Simulation&)> fn) {
    observe_every_ = every;
    observer_ = std::move(fn);
  }
  /// Whether run_to_steady packs the fluid again at the end of its damped stage
  /// (procedure.fluid_repack_iterations > 0; on by default). The compression test's steps switch it off.
  void set_fluid_repacking(bool on) { repack_ = on; }

 private:
  Integrator integrator_;
  std::vector<double> triangle_area0_;
  std::int64_t observe_every_ = 0;
  std::function<void(const Simulation&)> observer_;
  bool repack_ = true;
  std::int64_t checkpoint_every_ = 0;
  std::function<void(const Simulation&, const RunMonitor&)> checkpointer_;
  State last_good_;
};

}  // namespace celldry
