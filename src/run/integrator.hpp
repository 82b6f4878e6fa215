// Time integration of a system (docs/model.md, "Integration"): velocity Verlet for the particles,
// forward Euler for densities and masses, the smoothing length following each cell's size and the
// drying ramp of each cell's turgor, osmotic potential and contraction target.
#pragma once
#include <vector>

#include "physics/forces.hpp"
#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

/// What the integrator carries from one step to the next besides the State: the Verlet lists'
/// reference (positions and h at their last rebuild) and the accelerations of the last force
/// evaluation. Those were computed with the half-step velocities and the density before its
/// update, so they cannot be recomputed from the State; a restart needs them for bit-for-bit.
struct IntegratorState {
  bool lists_valid = false;
  std::vector<Vec3> xf_ref, xw_ref;
  std::vector<double> h_ref;             // per cell [m]
  std::vector<Vec3> fluid_acceleration;  // [m/s^2]
  std::vector<Vec3> wall_force;          // [N]
};

/// Breaks every intact middle-lamella bond (Model::tissue) strained past the breaking strain at
/// the current positions: its State::lamella_broken_at becomes the current step. Returns how many
/// broke. Called once per step, after the drift (so the forces never see an overstretched bond).
int break_stretched_lamella(const Model& m, State& s);

class Integrator {
 public:
  Integrator(Model model, State state);

  /// One velocity-Verlet step of all particles, densities and masses. With `record_half_step`
  /// the wall's rms speed at the half step is measured (wall_half_step_rms).
  void step(bool record_half_step = false);
  /// Recomputes the forces for the current state (after external changes to the state).
  void refresh_forces();
  /// Extra uniform pressure on the wall triangles (validation of the membrane law).
  void set_imposed_pressure(double pressure_pa);
  /// Each cell's turgor, osmotic potential and contraction factor at the current time of its ramp.
  void update_drying();

  /// Continues from a checkpointed state: the state and the integrator's carried data.
  void restore(const State& state, const IntegratorState& carried);
  IntegratorState carried() const;

  /// The largest over the cells of the wall's rms speed relative to its mean, at the last half
  /// step measured (v_{n+1/2}) [m/s]. A wall oscillating at the time-step frequency (period-2
  /// instability) has a large half-step speed while the full-step speed stays small.
  double wall_half_step_rms() const { return wall_half_step_rms_; }

  /// Forms the middle-lamella bonds at the present positions (form_lamella, run/tissue.hpp): the
  /// model's one change between states, at the fresh steady state under tissue.lamella_formed =
  /// fresh_state. The bonds are at rest, so the forces stay as they were.
  void form_lamella();
  const Model& model() const { return m_; }
  const State& state() const { return s_; }
  State& mutable_state() { return s_; }
  const Workspace& workspace() const { return w_; }
  /// Adds wall-clock seconds spent in health and steady-state checks to the phase times.
  void add_check_time(double seconds) { w_.times.checks += seconds; }

 private:
  /// Each cell's h from its wall's current size (when it follows the diameter); every thread of
  /// the team calls it.
  void update_smoothing_length(const Team& team);
  Model m_;
  State s_;
  Workspace w_;
  ImposedPressure imposed_;
  double wall_half_step_rms_ = 0;
  std::vector<double> wall_kick_;  // per cell: dt / (2 wall particle mass) [s/kg]
  struct Sums {
    Vec3 position;        // sum of the cell's wall positions [m]
    double distance = 0;  // sum of their distances from the centroid [m]
  };
  std::vector<Sums> smoothing_sums_;  // update_smoothing_length's sums, shared by the team's threads
};

}  // namespace celldry
