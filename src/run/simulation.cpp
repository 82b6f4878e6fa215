#include "run/simulation.hpp"
#include "physics/plates.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <omp.h>

#include "analysis/metrics.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "physics/consistency.hpp"
#include "physics/pressure.hpp"
#include "physics/terms.hpp"
#include "run/repack.hpp"
#include "run/tissue_metrics.hpp"

namespace celldry {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

Simulation::Simulation(Model model, State state)
    : integrator_(std::move(model), std::move(state)), triangle_area0_(integrator_.workspace().tri_area) {}

void Simulation::record_fresh_reference() {
  const auto& top = model().top;
  State& s = mutable_state();
  s.bond_ref.resize(top.bonds.size());
  for (std::size_t k = 0; k < top.bonds.size(); ++k) s.bond_ref[k] = norm(s.xw[top.bonds[k][1]] - s.xw[top.bonds[k][0]]);
  // the fluid-free layer at the wall, which a cell that holds its water keeps (law::HeldWater)
  for (int c = 0; c < model().n_cells(); ++c) {
    double fluid = 0;
    for (int i = model().cells[c].fluid.begin; i < model().cells[c].fluid.end; ++i) fluid += s.mass[i] / s.rho[i];
    s.cells[c].fluid_free_volume = wall_geometry(model(), s, c).volume - fluid;
  }
}

int Simulation::form_fresh_lamella() {
  const Model& m = model();
  if (!m.tissue.contact || !m.p.adhesion || m.p.lamella_formed != LamellaFormed::fresh_state) return -1;
  integrator_.form_lamella();
  return static_cast<int>(model().tissue.lamella.size());
}

void Simulation::set_moisture(double X) {
  check_moisture(X, "X/X0");
  State& s = mutable_state();
  const Model& m = model();
  if (X < 1 && s.bond_ref.empty())
    throw std::logic_error("a dried state needs the fresh steady state's bond lengths (record_fresh_reference)");
  const double ramp = m.relaxation() ? m.p.relaxation_ramp_time : m.p.ramp_time;
  s.ramp_time = X < 1.0 && ramp > 0 ? ramp : 0.0;
  for (int c = 0; c < m.n_cells(); ++c) {
    const Params& p = m.cells[c].p;
    const law::DryingLaw drying = law::DryingLaw::from(p);
    CellState& cs = s.cells[c];
    const double old_factor = cs.contraction_factor;
    cs.x_over_x0 = X;
    // water-loss drying's dried state holds its water; its fresh state is the paper's
    cs.holds_water = p.drying == Drying::water_loss && X < 1.0;
    if (cs.holds_water) {
      const law::WaterLoss loss = law::WaterLoss::from(p);
      cs.turgor_to = drying.turgor(1.0);  // the equation of state stays the fresh one
      cs.osmotic_to = loss.osmotic(X);
      cs.factor_to = 1.0;  // no contraction force
      cs.mass_factor_to = loss.fluid_mass_factor(X);
      cs.rest_factor_to = 1.0 - p.hygro_shrinkage * (1.0 - X);
    } else {
      cs.turgor_to = drying.turgor(X);
      cs.osmotic_to = drying.osmotic(X);
      cs.factor_to = drying.target_factor(X);
      cs.mass_factor_to = 1.0;
      cs.rest_factor_to = 1.0;
    }
    cs.turgor_from = cs.turgor_to;
    cs.osmotic_from = cs.osmotic_to;
    cs.factor_from = cs.factor_to;
    cs.mass_factor_from = cs.mass_factor_to;
    cs.rest_factor_from = cs.rest_factor_to;
    if (s.ramp_time > 0) {
      // start from the current (fresh) values and move to the state's values over the ramp
      cs.turgor_from = cs.turgor;
      cs.osmotic_from = cs.osmotic;
      cs.factor_from = cs.contraction_factor;
      cs.mass_factor_from = cs.mass_factor;
      cs.rest_factor_from = cs.rest_factor;
    }
    if (p.dried_fluid_mass == DriedFluidMass::scaled && !cs.holds_water) {
      const double r = cs.factor_to / old_factor;
      for (int i = m.cells[c].fluid.begin; i < m.cells[c].fluid.end; ++i) s.mass[i] *= r * r * r;
    }
  }
  s.time = 0;
  s.step = 0;
  integrator_.update_drying();
  refresh_forces();
}

void Simulation::set_plates(const Plates& target) {
  State& s = mutable_state();
  const Model& m = model();
  Plates p = target;
  p.active = true;
  p.lower_to = target.lower;
  p.upper_to = target.upper;
  p.lower_from = s.plates.active ? s.plates.lower : target.lower;
  p.upper_from = s.plates.active ? s.plates.upper : target.upper;
  p.lower = p.lower_from;
  p.upper = p.upper_from;
  s.plates = p;
  const double ramp = m.relaxation() ? m.p.relaxation_ramp_time : m.p.ramp_time;
  s.ramp_time = p.lower_from != p.lower_to || p.upper_from != p.upper_to ? ramp : 0.0;
  for (CellState& cs : s.cells) {  // the drying ramp is over: nothing of it moves again
    cs.turgor_from = cs.turgor_to;
    cs.osmotic_from = cs.osmotic_to;
    cs.factor_from = cs.factor_to;
    cs.mass_factor_from = cs.mass_factor_to;
    cs.rest_factor_from = cs.rest_factor_to;
  }
  s.time = 0;
  s.step = 0;
  integrator_.update_drying();
  refresh_forces();
}

void Simulation::seal(double modulus) {
  State& s = mutable_state();
  const Model& m = model();
  for (int c = 0; c < m.n_cells(); ++c) {
    CellState& cs = s.cells[c];
    if (cs.holds_water) continue;
    double mass = 0;
    for (int i = m.cells[c].fluid.begin; i < m.cells[c].fluid.end; ++i) mass += s.mass[i];
    // the content's density M / (V - V_layer) is rho0 now, so its pressure is the turgor now
    cs.fluid_free_volume = wall_geometry(m, s, c).volume - mass / m.cells[c].p.density;
    cs.sealed = true;
    cs.sealed_mass = mass;
    cs.sealed_modulus = modulus;
  }
  integrator_.update_drying();
  refresh_forces();
}

void Simulation::set_sealed_mass(const std::vector<double>& mass) {
  State& s = mutable_state();
  for (int c = 0; c < model().n_cells(); ++c)
    if (s.cells[c].sealed) s.cells[c].sealed_mass = mass.at(static_cast<std::size_t>(c));
  s.ramp_time = 0;  // nothing ramps: the plates are where they were moved to
  s.time = 0;
  s.step = 0;
  integrator_.update_drying();
  refresh_forces();
}

MonitorSample Simulation::sample() const {
  const Model& m = model();
  const State& s = state();
  MonitorSample ms;
  ms.step = s.step;
  ms.time = s.time;
  const auto pressure = fluid_pressures(m, s);
  std::vector<Vec3> net = m.tissue.active() ? net_forces_on_cells(m, workspace().ftissue) : std::vector<Vec3>{};
  if (s.plates.active) {  // the plates' elastic pushes on each cell
    net.resize(static_cast<std::size_t>(m.n_cells()));
    for (int i = 0; i < s.n_wall(); ++i) net[m.wall_cell[i]].z += plate_force(s.plates, s.xw[i].z, 0.0);
  }
  for (int c = 0; c < m.n_cells(); ++c) {
    const auto g = wall_geometry(m, s, c);
    const auto f = fluid_summary(m, s, c, pressure);
    ms.cells.push_back({g.volume, g.mean_radius, f.mean_pressure, f.rms_speed, f.kinetic_energy,
                        model_consistency(m, s, c).mce});
    if (!net.empty()) ms.cells.back().net_force = norm(net[c]) / net_force_load(m.cells[c].p);
  }
  return ms;
}

std::string performance_summary(const RunOutcome& o) {
  const auto& t = o.phases;
  const double loop = t.total();
  if (o.steps_this_run <= 0 || loop <= 0) return "performance: no steps";
  auto pct = [&](double x) { return 100.0 * x / loop; };
  return fmt::format(
      "performance: {} steps of {} particles in {:.2f} s loop time: {:.3g} particle-steps/s, {:.0f} steps/s; "
      "neighbours {:.1f}%, SPH {:.1f}%, wall {:.1f}%, coupling {:.1f}%, mass transfer {:.1f}%, integration {:.1f}%, "
      "checks {:.1f}%; {} thread{}, {} kernels",
      o.steps_this_run, o.particles, loop, static_cast<double>(o.steps_this_run) * static_cast<double>(o.particles) / loop,
      static_cast<double>(o.steps_this_run) / loop, pct(t.neighbours), pct(t.sph), pct(t.wall), pct(t.coupling),
      pct(t.transfer), pct(t.integrate), pct(t.checks), o.threads, o.threads == 1 ? "" : "s", o.kernel_isa);
}

RunOutcome Simulation::run_to_steady(const std::function<void(const Progress&)>& progress, const RunMonitor* resume) {
  RunOutcome out;
  const Model& m = model();
  State& s = mutable_state();
  const auto& p = m.p;
  const SteadyStateDetector steady(p, m.dt);
  const auto t_start = Clock::now();
  auto last_report = t_start;
  const double wall_before = resume ? resume->wall_time : 0.0;
  const std::int64_t step0 = s.step;
  const PhaseTimes times0 = phase_times();
  if (resume) {
    out.history = resume->history;
  } else {
    s.damped = m.relaxation();  // the relaxation method starts every run with its damped stage
    s.verify_from = -1;
    s.repacked_at = -1;
    out.history.push_back(sample());
  }
  last_good_ = s;
  const std::int64_t budget = p.max_steps;
  const bool start_ok = check_health().ok;  // a broken initial state fails at the first check below
  int oscillating_checks = resume ? resume->oscillating_checks : 0;
  const bool observe = observe_every_ > 0 && observer_;
  auto record_failure = [&](const HealthReport& h) {
    out.steady = false;
    out.stop_reason = h.criterion;
    out.message = fmt::format("numerical failure at step {} (t = {:.6g} s): {}", s.step, s.time, h.message);
    out.health = h;
  };
  if (observe && !resume) observer_(*this);
  while (s.step < budget) {
    if (start_ok) {
      try {
        // the wall's half-step speed is needed only by the health check that follows this step
        const std::int64_t next = s.step + 1;
        integrator_.step(next % p.check_interval == 0 || next == budget);
      } catch (const NumericalFailure& e) {  // the particles spread so far that no neighbour search is possible
        HealthReport h;
        h.ok = false;
        h.criterion = e.criterion;
        h.message = e.what();
        record_failure(h);
        break;
      }
    }
    if (observe && s.step % observe_every_ == 0) observer_(*this);
    // cheap every-step test for NaN/Inf so the first offending particles are the ones named
    const bool blown = !start_ok || !all_finite();
    if (!blown && s.step % p.check_interval != 0 && s.step != budget) continue;
    auto tc = Clock::now();
    HealthReport h = check_health();
    MonitorSample ms = sample();
    out.history.push_back(ms);
    integrator_.add_check_time(std::chrono::duration<double>(Clock::now() - tc).count());
    // period-2 instability of the wall: large half-step speed, small full-step speed, at two
    // successive checks (a single check can catch the start of a state, when v = 0 but a != 0)
    const double v_half = wall_half_step_rms(), v_full = wall_rms_speed();
    if (h.ok && v_half > 10.0 * v_full && v_half > 10.0 * p.steady_speed_tol) {
      if (++oscillating_checks >= 2) {
        h.ok = false;
        h.criterion = "wall_oscillation";
        h.message = fmt::format(
            "the wall oscillates at the time-step frequency (rms wall speed {:.3g} m/s at the half step, {:.3g} m/s "
            "at the full step): the time step {:.3g} s is above the wall's stability limit in this state; "
            "allowed: a smaller {} ('celldry check' prints the limits)",
            v_half, v_full, m.dt,
            m.relaxation() ? "relaxation.time_step_safety (steady.method = relaxation)" : "numerics.time_step_s");
      }
    } else {
      oscillating_checks = 0;
    }
    if (!h.ok) {
      record_failure(h);
      break;
    }
    // steady state: drifts over the window since the last sample at least `window` old (in the
    // relaxation method's verification, a sample taken after the damping was switched off)
    const Drifts d = steady.drifts(out.history, ms, s);
    const double now_s = std::chrono::duration<double>(Clock::now() - t_start).count();
    const bool criteria = steady.criteria_hold(d, ms, s, v_half);
    // the end of the relaxation method's verification: the net forces too (criteria_hold asks for
    // them only while damped); a cell pushed again sends the state back to the damped stage
    const bool verified = criteria && !s.damped;
    const bool forces_hold = !verified || !m.relaxation() || steady.net_forces_hold(ms);
    // a report every 2 s of wall time, and one at the end of the state (steady or out of budget)
    const bool last = s.step == budget || (verified && forces_hold);
    if (progress && (std::chrono::duration<double>(Clock::now() - last_report).count() > 2.0 || last)) {
      last_report = Clock::now();
      Progress pr;
      pr.step = s.step;
      pr.max_steps = budget;
      pr.time = s.time;
      pr.steps_per_s = static_cast<double>(s.step - step0) / std::max(now_s, 1e-9);
      pr.eta_s = static_cast<double>(budget - s.step) / std::max(pr.steps_per_s, 1e-9);
      pr.volume_drift = d.volume;
      pr.radius_drift = d.radius;
      for (const auto& c : ms.cells) pr.rms_speed = std::max(pr.rms_speed, c.rms_speed);
      for (const auto& c : ms.cells) pr.net_force = std::max(pr.net_force, c.net_force);
      pr.wall_speed = v_half;
      progress(pr);
    }
    if (criteria && s.damped && repack_ && p.fluid_repack > 0 && s.repacked_at < 0) {
      // the damped stage has settled with the wall where this state puts it: pack the fluid into
      // it again, and let the damped stage settle once more, over a window of its own, before the
      // verification
      repack_fluid(m, s, p.fluid_repack);
      s.repacked_at = s.time;
      integrator_.refresh_forces();
    } else if (criteria && s.damped) {
      // relaxation method: the damped stage has settled; verify with the undamped equations
      s.damped = false;
      s.verify_from = s.time;
    } else if (verified && !forces_hold) {
      // the undamped window left a cell with a net force above the tolerance: damp again, and
      // verify again once the damped stage has settled
      s.damped = true;
      s.verify_from = -1;
      ++out.reverifications;
    } else if (criteria) {
      out.steady = true;
      out.stop_reason = "steady_state";
      last_good_ = s;
      double rms = 0;
      for (const auto& c : ms.cells) rms = std::max(rms, c.rms_speed);
      out.message = fmt::format("steady at step {}: volume drift {:.2e}, radius drift {:.2e}, pressure drift {:.2e} "
                                "over {:.3g} s, rms fluid speed {:.2e} m/s, rms wall half-step speed {:.2e} m/s",
                                s.step, d.volume, d.radius, d.pressure, steady.window(), rms, v_half);
      if (m.relaxation())
        out.message += fmt::format(" (relaxation method, dt = {:.3g} s: damping switched off at t = {:.3g} s, then "
                                   "steady over {:.3g} s of the undamped equations)",
                                   m.dt, s.verify_from, s.time - s.verify_from);
      if (out.reverifications > 0)
        out.message += fmt::format("; {} earlier verification{} left a cell's net force above steady.net_force_tol "
                                   "and the damping went back on",
                                   out.reverifications, out.reverifications == 1 ? "" : "s");
      break;
    }
    last_good_ = s;
    if (checkpoint_every_ > 0 && checkpointer_ && s.step % checkpoint_every_ == 0 && s.step < budget) {
      const double spent = wall_before + std::chrono::duration<double>(Clock::now() - t_start).count();
      checkpointer_(*this, RunMonitor{out.history, oscillating_checks, spent});
    }
  }
  if (out.stop_reason.empty()) {
    out.stop_reason = "step_budget_exhausted";
    out.message = fmt::format("no steady state within the step budget of {} steps (numerics.max_steps)", budget);
  }
  out.steps = s.step;
  out.simulated_time = s.time;
  out.damping_off_at = s.verify_from;
  out.repacked_at = s.repacked_at;
  out.time_step = m.dt;
  out.particles = s.n_fluid() + s.n_wall();
  out.phases = phase_times() - times0;
  out.steps_this_run = s.step - step0;
  out.threads = omp_get_max_threads();
  out.kernel_isa = isa_name(kernel_isa());
  out.wall_time = wall_before + std::chrono::duration<double>(Clock::now() - t_start).count();
  return out;
}

}  // namespace celldry
