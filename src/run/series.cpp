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
                        const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  SeriesResult r;
  r.n_fluid = initial.n_fluid();
  r.n_wall = initial.n_wall();
  Simulation base(model, initial);
  base.set_moisture(1.0);
  r.fresh = run_state(base, "fresh state", log, progress);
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
    r.states.push_back(run_dried_state(base, x, log, progress));
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string series_csv(const SeriesResult& r, const std::string& cell) {
  std::string out = fmt::format("# celldry {} moisture series, cell {}; ratios normalised by the fresh state (X/X0 = 1)\n",
                                version_string(), cell);
  out += "x_over_x0,turgor_kpa,area_ratio,diameter_ratio,perimeter_ratio,roundness_ratio,mce,steady,stop_reason,steps,"
         "simulated_time_s,wall_time_s,diameter_um,projected_area_um2,volume_um3,leaked_fluid_particles\n";
  const auto& f = r.fresh.metrics.projected.mean;
  for (const auto& s : r.states) {
    const auto& m = s.metrics.projected.mean;
    const bool have = s.ok() && r.fresh.ok();
    auto num = [&](double v) { return have ? fmt::format("{:.6f}", v) : std::string("nan"); };
    out += fmt::format("{:g},{:g},{},{},{},{},{},{},{},{},{:.6e},{:.2f},{},{},{},{}\n", s.x_over_x0, s.turgor / 1e3,
                       num(m.area / f.area), num(m.diameter / f.diameter), num(m.perimeter / f.perimeter),
                       num(m.roundness / f.roundness), have ? fmt::format("{:.6f}", s.metrics.consistency.mce) : "nan",
                       s.ok() ? "true" : "false", s.outcome.stop_reason, s.outcome.steps, s.outcome.simulated_time,
                       s.outcome.wall_time, have ? fmt::format("{:.4f}", m.diameter * 1e6) : "nan",
                       have ? fmt::format("{:.2f}", m.area * 1e12) : "nan",
                       have ? fmt::format("{:.1f}", s.metrics.wall.volume * 1e18) : "nan", s.metrics.leaked_fluid);
  }
  return out;
}

}  // namespace celldry
