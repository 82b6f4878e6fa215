#include "run/series.hpp"

#include <chrono>

#include <fmt/format.h>

#include "io/summary.hpp"

namespace celldry {

bool SeriesResult::all_ok() const {
  for (const auto& s : states)
    if (!s.ok()) return false;
  return fresh.ok();
}

SeriesResult run_series(const Model& model, const State& initial, const std::vector<double>& xs, const LogFn& log,
                        const ProgressFn& progress, const SeriesHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  SeriesResult r;
  r.n_fluid = initial.n_fluid();
  r.n_wall = initial.n_wall();
  Simulation base(model, initial);
  base.set_moisture(1.0);
  if (hooks.before_state) hooks.before_state(base, 1.0);
  r.fresh = run_state(base, "fresh state", log, progress);
  base.set_observer(0, {});
  if (hooks.after_state) hooks.after_state(base, r.fresh);
  if (r.fresh.ok()) base.record_fresh_reference();
  for (double x : xs) {
    if (x == 1.0) { r.states.push_back(r.fresh); continue; }
    if (!r.fresh.ok()) {
      StateResult failed;
      failed.x_over_x0 = x;
      failed.turgor = model.p.turgor * x;
      failed.outcome.stop_reason = "fresh_state_failed";
      failed.outcome.message = "not run: the fresh state did not reach a steady state (" + r.fresh.outcome.stop_reason + ")";
      r.states.push_back(failed);
      continue;
    }
    Simulation sim = base;
    sim.set_moisture(x);
    if (hooks.before_state) hooks.before_state(sim, x);
    r.states.push_back(run_state(sim, fmt::format("state X/X0={:g}", x), log, progress));
    if (hooks.after_state) hooks.after_state(sim, r.states.back());
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string series_csv(const SeriesResult& r, const std::string& cell) {
  std::string out = fmt::format(
      "# celldry {} moisture series, cell {}; ratios normalised by the fresh state (X/X0 = 1); shape ratios are "
      "the mean over the views along x, y and z, *_spread the (max - min) over the views of the same ratio; "
      "volume and wall area are the true 3-D values of the wall polyhedron\n",
      version_string(), cell);
  out += "x_over_x0,turgor_kpa,area_ratio,diameter_ratio,perimeter_ratio,roundness_ratio,mce,steady,stop_reason,steps,"
         "simulated_time_s,wall_time_s,area_ratio_spread,diameter_ratio_spread,perimeter_ratio_spread,"
         "roundness_ratio_spread,volume_ratio,wall_area_ratio,diameter_um,projected_area_um2,perimeter_um,volume_um3,"
         "wall_area_um2,mean_pressure_kpa,leaked_fluid_particles\n";
  const auto& f = r.fresh.metrics.projected.mean;
  const auto& fw = r.fresh.metrics.wall;
  for (const auto& s : r.states) {
    const auto& m = s.metrics.projected.mean;
    const auto& sp = s.metrics.projected.spread;
    const bool have = s.ok() && r.fresh.ok();
    auto num = [&](double v, int digits = 6) { return have ? fmt::format("{:.{}f}", v, digits) : std::string("nan"); };
    out += fmt::format("{:g},{:g},{},{},{},{},{},{},{},{},{:.6e},{:.2f},", s.x_over_x0, s.turgor / 1e3,
                       num(m.area / f.area), num(m.diameter / f.diameter), num(m.perimeter / f.perimeter),
                       num(m.roundness / f.roundness), num(s.metrics.consistency.mce), s.ok() ? "true" : "false",
                       s.outcome.stop_reason, s.outcome.steps, s.outcome.simulated_time, s.outcome.wall_time);
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", num(sp.area / f.area), num(sp.diameter / f.diameter),
                       num(sp.perimeter / f.perimeter), num(sp.roundness / f.roundness),
                       num(s.metrics.wall.volume / fw.volume), num(s.metrics.wall.area / fw.area),
                       num(m.diameter * 1e6, 4), num(m.area * 1e12, 2), num(m.perimeter * 1e6, 3),
                       num(s.metrics.wall.volume * 1e18, 1), num(s.metrics.wall.area * 1e12, 2),
                       num(s.metrics.fluid.mean_pressure / 1e3, 3), s.metrics.leaked_fluid);
  }
  return out;
}

}  // namespace celldry
