#include "run/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <omp.h>

#include "analysis/metrics.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "neighbours/nearest_direction.hpp"

namespace celldry {

namespace {
using Clock = std::chrono::steady_clock;

/// Ray from c along unit u against triangle (a,b,c): distance t along the ray, or -1.
double ray_triangle(const Vec3& o, const Vec3& u, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 p = cross(u, e2);
  const double det = dot(e1, p);
  if (std::abs(det) < 1e-30) return -1;
  const double inv = 1.0 / det;
  const Vec3 tv = o - a;
  const double bu = dot(tv, p) * inv;
  if (bu < -1e-12 || bu > 1 + 1e-12) return -1;
  const Vec3 q = cross(tv, e1);
  const double bv = dot(u, q) * inv;
  if (bv < -1e-12 || bu + bv > 1 + 1e-12) return -1;
  const double t = dot(e2, q) * inv;
  return t > 0 ? t : -1;
}
/// rms of the velocities relative to their mean (equal masses): a drifting cell is not moving.
double rms_relative_to_mean(const std::vector<Vec3>& v) {
  if (v.empty()) return 0.0;
  Vec3 mean{};
  for (const auto& x : v) mean += x;
  mean = mean / static_cast<double>(v.size());
  double v2 = 0;
  for (const auto& x : v) v2 += norm2(x - mean);
  return std::sqrt(v2 / static_cast<double>(v.size()));
}
}  // namespace

Simulation::Simulation(Model model, State state) : m_(std::move(model)), s_(std::move(state)) {
  refresh_forces();
  tri_area0_ = w_.tri_area;  // the force evaluation measured every triangle
}

void Simulation::update_smoothing_length(const Team& team) {
  if (!m_.p.smoothing_follows_diameter) {
    if (team.rank == 0) s_.h = m_.h0;
    return;
  }
  // h0 D/D0, D/D0 the wall's mean distance from its centroid over R0 (D0 the initial diameter
  // 2 R0). Both sums add the vertices in index order, each thread its own block in turn (the
  // block its drift wrote), so h has the same bits for any team size.
  const int nv = s_.n_wall();
  auto& sum = smoothing_sums_;
  team.in_rank_order(nv, [&](int lo, int hi) {
    Vec3 c = team.rank == 0 ? Vec3{} : sum.position;
    for (int i = lo; i < hi; ++i) c += s_.xw[i];
    sum.position = c;
  });
  const Vec3 c = sum.position / nv;
  team.in_rank_order(nv, [&](int lo, int hi) {
    double r = team.rank == 0 ? 0.0 : sum.distance;
    for (int i = lo; i < hi; ++i) r += norm(s_.xw[i] - c);
    sum.distance = r;
  });
  if (team.rank == 0) s_.h = m_.h0 * (sum.distance / nv) / m_.R0;
}

void Simulation::update_drying() {
  const double f = s_.ramp_time > 0 ? std::min(1.0, s_.time / s_.ramp_time) : 1.0;
  s_.turgor = s_.turgor_from + f * (s_.turgor_to - s_.turgor_from);
  s_.osmotic = s_.osmotic_from + f * (s_.osmotic_to - s_.osmotic_from);
  s_.contraction_factor = s_.factor_from + f * (s_.factor_to - s_.factor_from);
}

void Simulation::refresh_forces() {
  TeamBarrier barrier;
  update_smoothing_length(Team{barrier, 1, 0});
  compute_forces(m_, s_, w_, ForceSwitches{}, imposed_);
}

void Simulation::set_imposed_pressure(double pressure_pa) {
  imposed_.active = pressure_pa != 0.0;
  imposed_.pressure = pressure_pa;
  refresh_forces();
}

void Simulation::step() {
  const double dt = m_.dt;
  const int nf = s_.n_fluid(), nv = s_.n_wall();
  const double inv_mw = 1.0 / s_.wall_mass;
  // relaxation stage: dv/dt = -rate v, integrated exactly over the step (operator splitting) after
  // the second half kick
  const bool damped = s_.damped;
  const double f = damped ? std::exp(-m_.p.relaxation_rate * dt) : 1.0;
  const auto second_half_kick = [&] {
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nf; ++i) {
      s_.vf[i] += w_.af[i] * (0.5 * dt);
      if (damped) s_.vf[i] *= f;
      s_.rho[i] += w_.drho[i] * dt;
      s_.mass[i] += w_.dmass[i] * dt;
    }
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nv; ++i) {
      s_.vw[i] += w_.fw[i] * (0.5 * dt * inv_mw);
      if (damped) s_.vw[i] *= f;
    }
  };
  // One parallel region for the whole step (opening one costs 1-3 us on this VM): half kick and
  // drift, the serial updates on one thread, the forces (compute_forces_in_team), the second half
  // kick. Only when the Verlet lists have expired (rarely) does the region end after the list
  // test, and the lists are rebuilt outside it, the forces and the kick following in a second.
  auto t0 = Clock::now();
  TeamBarrier barrier;
  bool forces_done = false;
  Clock::time_point kick_start{};
  // the forces, then (when they are done) the second half kick; forces_done tells the caller
  const auto forces_and_kick = [&](const Team& team) {
    const bool done = compute_forces_in_team(m_, s_, w_, team, ForceSwitches{}, imposed_);
    if (done) {
      if (team.rank == 0) kick_start = Clock::now();
      second_half_kick();
    }
    if (team.rank == 0) forces_done = done;
  };
#pragma omp parallel
  {
    const Team team = Team::current(barrier);
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nf; ++i) {
      s_.vf[i] += w_.af[i] * (0.5 * dt);
      s_.xf[i] += s_.vf[i] * dt;
    }
    {
      const auto [lo, hi] = team.block(nv);  // the blocks update_smoothing_length reads
      for (int i = lo; i < hi; ++i) {
        s_.vw[i] += w_.fw[i] * (0.5 * dt * inv_mw);
        s_.xw[i] += s_.vw[i] * dt;
      }
    }
    team.sync();
    if (team.rank == 0) {
      // needed only by the health check that follows this step (run_to_steady checks at
      // multiples of check_interval and at the budget)
      const std::int64_t next = s_.step + 1;
      if (next % m_.p.check_interval == 0 || next == m_.p.max_steps) wall_half_step_rms_ = rms_relative_to_mean(s_.vw);
      s_.time += dt;
      ++s_.step;
      update_drying();
      w_.times.integrate += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    update_smoothing_length(team);
    team.sync();
    forces_and_kick(team);
  }
  if (!forces_done) {
    rebuild_expired_lists(m_, s_, w_);
    TeamBarrier barrier2;
#pragma omp parallel
    forces_and_kick(Team::current(barrier2));
    // nothing has moved since the rebuild, so the test cannot fail again
    if (!forces_done) throw std::logic_error("the Verlet lists expired right after their rebuild");
  }
  w_.times.integrate += std::chrono::duration<double>(Clock::now() - kick_start).count();
}

void Simulation::record_fresh_reference() {
  s_.bond_ref.resize(m_.top.bonds.size());
  for (std::size_t k = 0; k < m_.top.bonds.size(); ++k)
    s_.bond_ref[k] = norm(s_.xw[m_.top.bonds[k][1]] - s_.xw[m_.top.bonds[k][0]]);
}

void Simulation::set_moisture(double X) {
  check_moisture(X, "X/X0");
  if (X < 1 && s_.bond_ref.empty())
    throw std::logic_error("a dried state needs the fresh steady state's bond lengths (record_fresh_reference)");
  const double old_factor = s_.contraction_factor;
  s_.x_over_x0 = X;
  s_.turgor_from = s_.turgor_to = m_.p.turgor * X;
  s_.osmotic_from = s_.osmotic_to = m_.p.osmotic_potential * X;
  s_.factor_from = s_.factor_to = 1.0 - (m_.p.contraction_a / m_.p.contraction_b) * (1.0 - X);
  s_.ramp_time = 0;
  const double ramp = m_.relaxation() ? m_.p.relaxation_ramp_time : m_.p.ramp_time;
  if (X < 1.0 && ramp > 0) {
    // start from the current (fresh) values and move to the state's values over the ramp
    s_.turgor_from = s_.turgor;
    s_.osmotic_from = s_.osmotic;
    s_.factor_from = s_.contraction_factor;
    s_.ramp_time = ramp;
  }
  if (m_.p.dried_fluid_mass == DriedFluidMass::scaled) {
    const double r = s_.factor_to / old_factor;
    for (auto& mass : s_.mass) mass *= r * r * r;
  }
  s_.time = 0;
  s_.step = 0;
  update_drying();
  refresh_forces();
}

MonitorSample Simulation::sample() const {
  MonitorSample ms;
  const auto g = wall_geometry(m_, s_);
  const auto f = fluid_summary(m_, s_);
  ms.step = s_.step;
  ms.time = s_.time;
  ms.volume = g.volume;
  ms.radius = g.mean_radius;
  ms.pressure = f.mean_pressure;
  ms.rms_speed = f.rms_speed;
  ms.kinetic_energy = f.kinetic_energy;
  ms.mce = model_consistency(m_, s_).mce;
  return ms;
}

double Simulation::wall_rms_speed() const { return rms_relative_to_mean(s_.vw); }

bool Simulation::all_finite() const {
  bool ok = true;  // a logical AND: the same answer for any thread count
  const int nf = s_.n_fluid(), nv = s_.n_wall();
#pragma omp parallel for schedule(static) reduction(&& : ok)
  for (int i = 0; i < nf; ++i) ok = ok && finite(s_.vf[i]) && std::isfinite(s_.rho[i]);
#pragma omp parallel for schedule(static) reduction(&& : ok)
  for (int i = 0; i < nv; ++i) ok = ok && finite(s_.vw[i]);
  return ok;
}

HealthReport Simulation::check_health() const {
  HealthReport h;
  auto fail = [&](std::string crit, std::string msg) {
    h.ok = false;
    h.criterion = std::move(crit);
    h.message = std::move(msg);
  };
  auto ids_text = [](const std::vector<int>& ids) {
    std::string t;
    for (std::size_t i = 0; i < std::min<std::size_t>(ids.size(), 10); ++i) t += (i ? ", " : "") + std::to_string(ids[i]);
    if (ids.size() > 10) t += fmt::format(" ... ({} in all)", ids.size());
    return t;
  };
  const int nf = s_.n_fluid(), nv = s_.n_wall();
  for (int i = 0; i < nf; ++i)
    if (!finite(s_.xf[i]) || !finite(s_.vf[i]) || !std::isfinite(s_.rho[i]) || !std::isfinite(s_.mass[i]))
      h.particle_ids.push_back(i);
  if (!h.particle_ids.empty()) {
    h.id_kind = "fluid";
    fail("non_finite", fmt::format("non-finite position, velocity, density or mass of fluid particles {}", ids_text(h.particle_ids)));
    return h;
  }
  for (int i = 0; i < nv; ++i)
    if (!finite(s_.xw[i]) || !finite(s_.vw[i])) h.particle_ids.push_back(i);
  if (!h.particle_ids.empty()) {
    h.id_kind = "wall";
    fail("non_finite", fmt::format("non-finite position or velocity of wall particles {}", ids_text(h.particle_ids)));
    return h;
  }
  const double rho0 = m_.p.density, band = m_.p.density_band;
  for (int i = 0; i < nf; ++i)
    if (std::abs(s_.rho[i] / rho0 - 1.0) > band) h.particle_ids.push_back(i);
  if (!h.particle_ids.empty()) {
    h.id_kind = "fluid";
    fail("density_out_of_band", fmt::format("fluid density outside rho0 (1 +- {}) for particles {}", band, ids_text(h.particle_ids)));
    return h;
  }
  // wall triangles: inverted (normal pointing at the centre) or degenerate (area collapsed)
  Vec3 c{};
  for (const auto& x : s_.xw) c += x;
  c = c / nv;
  std::vector<int> inverted, degenerate;
  for (std::size_t k = 0; k < m_.top.triangles.size(); ++k) {
    const auto& t = m_.top.triangles[k];
    const Vec3 N = cross(s_.xw[t[1]] - s_.xw[t[0]], s_.xw[t[2]] - s_.xw[t[0]]);
    const Vec3 ctr = (s_.xw[t[0]] + s_.xw[t[1]] + s_.xw[t[2]]) / 3.0;
    if (dot(N, ctr - c) <= 0) inverted.push_back(static_cast<int>(k));
    else if (0.5 * norm(N) < 1e-3 * tri_area0_[k]) degenerate.push_back(static_cast<int>(k));
  }
  if (!inverted.empty()) {
    h.particle_ids = inverted;
    h.id_kind = "triangle";
    fail("inverted_triangle", fmt::format("wall triangles turned inside out: {}", ids_text(inverted)));
    return h;
  }
  if (!degenerate.empty()) {
    h.particle_ids = degenerate;
    h.id_kind = "triangle";
    fail("degenerate_triangle", fmt::format("wall triangles collapsed below 1e-3 of their initial area: {}", ids_text(degenerate)));
    return h;
  }
  // leak: a fluid particle beyond the wall along the ray from the wall centroid (star-shaped wall)
  std::vector<char> out(static_cast<std::size_t>(nf), 0);
  const NearestDirection nearest(s_.xw, c);
#pragma omp parallel
  {
    std::vector<int> candidates;
#pragma omp for schedule(static)
    for (int i = 0; i < nf; ++i) {
      const Vec3 d = s_.xf[i] - c;
      const double r = norm(d);
      if (r == 0) continue;
      const Vec3 u = d / r;
      // the triangles around the vertex nearest in direction first, then all of them
      const int best = nearest.best(u, candidates);
      double t = -1;
      for (int e = m_.top.vertex_tri_offset[best]; e < m_.top.vertex_tri_offset[best + 1] && t < 0; ++e) {
        const auto& tri = m_.top.triangles[m_.top.vertex_tri[e]];
        t = ray_triangle(c, u, s_.xw[tri[0]], s_.xw[tri[1]], s_.xw[tri[2]]);
      }
      for (std::size_t k = 0; k < m_.top.triangles.size() && t < 0; ++k) {
        const auto& tri = m_.top.triangles[k];
        t = ray_triangle(c, u, s_.xw[tri[0]], s_.xw[tri[1]], s_.xw[tri[2]]);
      }
      if (t < 0 || r > t) out[i] = 1;
    }
  }
  for (int i = 0; i < nf; ++i)
    if (out[i]) h.particle_ids.push_back(i);
  h.leaked_fluid = static_cast<int>(h.particle_ids.size());
  if (!h.particle_ids.empty()) {
    h.id_kind = "fluid";
    fail("fluid_leak", fmt::format("fluid particles outside the wall: {}", ids_text(h.particle_ids)));
    return h;
  }
  return h;
}

void Simulation::restore(const State& state, const IntegratorState& carried) {
  if (state.n_fluid() != s_.n_fluid() || state.n_wall() != s_.n_wall())
    throw std::invalid_argument("restore: the checkpoint has other particle counts than the model");
  s_ = state;
  if (carried.lists_valid) {
    State at_ref = s_;
    at_ref.xf = carried.xf_ref;
    at_ref.xw = carried.xw_ref;
    at_ref.h = carried.h_ref;
    rebuild_neighbour_lists(m_, at_ref, w_);
  } else {
    w_.lists.valid = false;
  }
  refresh_forces();
  if (carried.fluid_acceleration.size() == s_.xf.size() && carried.wall_force.size() == s_.xw.size()) {
    w_.af = carried.fluid_acceleration;
    w_.fw = carried.wall_force;
  }
}

IntegratorState Simulation::integrator_state() const {
  return IntegratorState{w_.lists.valid, w_.lists.xf_ref, w_.lists.xw_ref, w_.lists.h_ref, w_.af, w_.fw};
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
  const auto& p = m_.p;
  const auto t_start = Clock::now();
  auto last_report = t_start;
  const double wall_before = resume ? resume->wall_time : 0.0;
  const std::int64_t step0 = s_.step;
  const PhaseTimes times0 = w_.times;
  if (resume) {
    out.history = resume->history;
  } else {
    s_.damped = m_.relaxation();  // the relaxation method starts every run with its damped stage
    s_.verify_from = -1;
    out.history.push_back(sample());
  }
  const double window = m_.relaxation() ? p.relaxation_window : p.steady_window;
  const double min_time = m_.relaxation() ? 0.0 : p.min_time;
  last_good_ = s_;
  const std::int64_t budget = p.max_steps;
  const bool start_ok = check_health().ok;  // a broken initial state fails at the first check below
  int oscillating_checks = resume ? resume->oscillating_checks : 0;
  const bool observe = observe_every_ > 0 && observer_;
  auto record_failure = [&](const HealthReport& h) {
    out.steady = false;
    out.stop_reason = h.criterion;
    out.message = fmt::format("numerical failure at step {} (t = {:.6g} s): {}", s_.step, s_.time, h.message);
    out.health = h;
  };
  if (observe && !resume) observer_(*this);
  while (s_.step < budget) {
    if (start_ok) {
      try {
        step();
      } catch (const NumericalFailure& e) {  // the particles spread so far that no neighbour search is possible
        HealthReport h;
        h.ok = false;
        h.criterion = e.criterion;
        h.message = e.what();
        record_failure(h);
        break;
      }
    }
    if (observe && s_.step % observe_every_ == 0) observer_(*this);
    // cheap every-step test for NaN/Inf so the first offending particles are the ones named
    const bool blown = !start_ok || !all_finite();
    if (!blown && s_.step % p.check_interval != 0 && s_.step != budget) continue;
    auto tc = Clock::now();
    HealthReport h = check_health();
    MonitorSample ms = sample();
    out.history.push_back(ms);
    w_.times.checks += std::chrono::duration<double>(Clock::now() - tc).count();
    // period-2 instability of the wall: large half-step speed, small full-step speed, at two
    // successive checks (a single check can catch the start of a state, when v = 0 but a != 0)
    const double v_half = wall_half_step_rms_, v_full = wall_rms_speed();
    if (h.ok && v_half > 10.0 * v_full && v_half > 10.0 * p.steady_speed_tol) {
      if (++oscillating_checks >= 2) {
        h.ok = false;
        h.criterion = "wall_oscillation";
        h.message = fmt::format(
            "the wall oscillates at the time-step frequency (rms wall speed {:.3g} m/s at the half step, {:.3g} m/s "
            "at the full step): the time step {:.3g} s is above the wall's stability limit in this state; "
            "allowed: a smaller {} ('celldry check' prints the limits)",
            v_half, v_full, m_.dt,
            m_.relaxation() ? "relaxation.time_step_safety (steady.method = relaxation)" : "numerics.time_step_s");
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
    const MonitorSample* old = nullptr;
    for (auto it = out.history.rbegin(); it != out.history.rend(); ++it)
      if (it->time <= ms.time - window + 0.5 * m_.dt) {
        if (it->time >= s_.verify_from - 0.5 * m_.dt) old = &*it;
        break;
      }
    double dv = 1, dr = 1, dp = 1;
    if (old) {
      dv = std::abs(ms.volume - old->volume) / ms.volume;
      dr = std::abs(ms.radius - old->radius) / ms.radius;
      dp = std::abs(ms.pressure - old->pressure) / s_.turgor;
    }
    const double now_s = std::chrono::duration<double>(Clock::now() - t_start).count();
    if (progress && (std::chrono::duration<double>(Clock::now() - last_report).count() > 2.0 || s_.step == budget)) {
      last_report = Clock::now();
      Progress pr;
      pr.step = s_.step;
      pr.max_steps = budget;
      pr.time = s_.time;
      pr.steps_per_s = static_cast<double>(s_.step - step0) / std::max(now_s, 1e-9);
      pr.eta_s = static_cast<double>(budget - s_.step) / std::max(pr.steps_per_s, 1e-9);
      pr.volume_drift = dv;
      pr.radius_drift = dr;
      pr.rms_speed = ms.rms_speed;
      progress(pr);
    }
    const bool criteria = old && s_.time >= std::max(min_time, s_.ramp_time + window) && dv < p.steady_volume_tol &&
                          dr < p.steady_radius_tol && dp < p.steady_pressure_tol && ms.rms_speed < p.steady_speed_tol &&
                          v_half < p.steady_speed_tol;
    if (criteria && s_.damped) {
      // relaxation method: the damped stage has settled; verify with the undamped equations
      s_.damped = false;
      s_.verify_from = s_.time;
    } else if (criteria) {
      out.steady = true;
      out.stop_reason = "steady_state";
      last_good_ = s_;
      out.message = fmt::format("steady at step {}: volume drift {:.2e}, radius drift {:.2e}, pressure drift {:.2e} "
                                "over {:.3g} s, rms fluid speed {:.2e} m/s, rms wall half-step speed {:.2e} m/s",
                                s_.step, dv, dr, dp, window, ms.rms_speed, v_half);
      if (m_.relaxation())
        out.message += fmt::format(" (relaxation method, dt = {:.3g} s: damping switched off at t = {:.3g} s, then "
                                   "steady over {:.3g} s of the undamped equations)",
                                   m_.dt, s_.verify_from, s_.time - s_.verify_from);
      break;
    }
    last_good_ = s_;
    if (checkpoint_every_ > 0 && checkpointer_ && s_.step % checkpoint_every_ == 0 && s_.step < budget) {
      const double spent = wall_before + std::chrono::duration<double>(Clock::now() - t_start).count();
      checkpointer_(*this, RunMonitor{out.history, oscillating_checks, spent});
    }
  }
  if (out.stop_reason.empty()) {
    out.stop_reason = "step_budget_exhausted";
    out.message = fmt::format("no steady state within the step budget of {} steps (numerics.max_steps)", budget);
  }
  out.steps = s_.step;
  out.simulated_time = s_.time;
  out.damping_off_at = s_.verify_from;
  out.time_step = m_.dt;
  out.particles = s_.n_fluid() + s_.n_wall();
  out.phases = w_.times - times0;
  out.steps_this_run = s_.step - step0;
  out.threads = omp_get_max_threads();
  out.kernel_isa = isa_name(kernel_isa());
  out.wall_time = wall_before + std::chrono::duration<double>(Clock::now() - t_start).count();
  return out;
}

}  // namespace celldry
