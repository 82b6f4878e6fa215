#include "run/series.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>

#include <omp.h>

#include <fmt/format.h>

#include "core/error.hpp"

#include "run/checkpoint.hpp"
#include "run/summary.hpp"
#include "run/concurrent.hpp"

namespace celldry {

bool SeriesResult::all_ok() const {
  for (const auto& s : states)
    if (!s.ok()) return false;
  return fresh.ok();
}

namespace {

/// Runs one state with its checkpoints: loads it if finished, resumes it if interrupted.
StateResult run_checkpointed(Simulation& sim, double x, const std::string& label, const LogFn& log,
                             const ProgressFn& progress, const CheckpointOptions* ck) {
  if (!ck) return run_state(sim, label, log, progress);
  namespace fs = std::filesystem;
  const fs::path dir = ck->dir_for(x);
  const std::string final_path = (dir / "final.ckpt").string(), part_path = (dir / "checkpoint.ckpt").string();
  std::error_code ec;
  if (!ck->resume) {
    for (const auto& f : {final_path, part_path, part_path + ".prev"}) fs::remove(f, ec);
  }
  if (ck->resume && fs::exists(final_path)) {
    const Checkpoint c = read_checkpoint(final_path);
    require_same_configuration(c, sim.model(), final_path);
    sim.restore(c.state, c.lists);
    StateResult r;
    r.x_over_x0 = x;
    r.turgor = sim.state().cells.front().state_turgor();
    r.osmotic = sim.state().cells.front().osmotic;
    r.outcome = c.outcome;
    r.metrics = measure(sim);
    if (log) log(fmt::format("{}: finished earlier ({}), loaded from {}", label, r.outcome.stop_reason, final_path));
    return r;
  }
  RunMonitor monitor;
  bool resumed = false;
  if (ck->resume && fs::exists(part_path)) {
    Checkpoint c;
    try {
      c = read_checkpoint(part_path);
    } catch (const IoError& e) {
      // the newest checkpoint is damaged (killed while renaming?): fall back to the previous one
      if (!fs::exists(part_path + ".prev")) throw;
      if (log) log(fmt::format("{}: {}; using {}.prev", label, e.what(), part_path));
      c = read_checkpoint(part_path + ".prev");
    }
    require_same_configuration(c, sim.model(), part_path);
    sim.restore(c.state, c.lists);
    monitor = c.monitor;
    resumed = true;
    if (log) log(fmt::format("{}: resuming from step {} ({})", label, sim.state().step, part_path));
  }
  sim.set_checkpointer(ck->every, [&](const Simulation& s, const RunMonitor& m) {
    write_checkpoint(part_path, make_checkpoint(s, m));
  });
  StateResult r = run_state(sim, label, log, progress, resumed ? &monitor : nullptr);
  sim.set_checkpointer(0, {});
  Checkpoint done = make_checkpoint(sim, RunMonitor{r.outcome.history, 0, r.outcome.wall_time});
  done.finished = true;
  done.outcome = r.outcome;
  write_checkpoint(final_path, done);
  for (const auto& f : {part_path, part_path + ".prev", final_path + ".prev"}) fs::remove(f, ec);
  return r;
}

}  // namespace

SeriesResult run_series(const Model& model, const State& initial, const std::vector<double>& xs, const LogFn& log,
                        const ProgressFn& progress, const SeriesHooks& hooks, const CheckpointOptions* ck, int jobs,
                        TaskPool* pool, int pool_priority) {
  const auto t0 = std::chrono::steady_clock::now();
  SeriesResult r;
  r.n_fluid = initial.n_fluid();
  r.n_wall = initial.n_wall();
  Simulation base(model, initial);
  base.set_moisture(1.0);
  if (hooks.before_state) hooks.before_state(base, 1.0);
  r.fresh = run_checkpointed(base, 1.0, "fresh state", log, progress, ck);
  base.set_observer(0, {});
  if (hooks.after_state) hooks.after_state(base, r.fresh);
  if (r.fresh.ok()) {
    base.record_fresh_reference();
    const int formed = base.form_fresh_lamella();
    if (formed >= 0 && log) log(fmt::format("fresh state: {} middle-lamella bonds formed at the steady state", formed));
  }
  r.states.resize(xs.size());
  std::vector<std::size_t> dried;  // the entries of xs that run from the fresh steady state
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double x = xs[k];
    if (x == 1.0) {
      r.states[k] = r.fresh;
    } else if (!r.fresh.ok()) {
      StateResult& failed = r.states[k];
      failed.x_over_x0 = x;
      failed.turgor = std::numeric_limits<double>::quiet_NaN();
      failed.osmotic = std::numeric_limits<double>::quiet_NaN();
      failed.outcome.stop_reason = "fresh_state_failed";
      failed.outcome.message = "not run: the fresh state did not reach a steady state (" + r.fresh.outcome.stop_reason + ")";
    } else {
      dried.push_back(k);
    }
  }
  const int n_dried = static_cast<int>(dried.size());
  const auto run_dried = [&](int item) {
    const std::size_t k = dried[static_cast<std::size_t>(item)];
    const double x = xs[k];
    Simulation sim = base;
    sim.set_moisture(x);
    if (hooks.before_state) hooks.before_state(sim, x);
    r.states[k] = run_checkpointed(sim, x, fmt::format("state X/X0={:g}", x), log, progress, ck);
    if (hooks.after_state) hooks.after_state(sim, r.states[k]);
  };
  if (pool) {
    pool->for_each(n_dried, run_dried, [pool_priority](int) { return pool_priority; });
  } else {
    for_each_concurrently(n_dried, jobs, omp_get_max_threads(), run_dried);
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string series_csv(const SeriesResult& r, const Params& p) {
  const std::string& cell = p.cell_name;
  std::string out = fmt::format(
      "# celldry {} moisture series, cell {}; ratios normalised by the fresh state (X/X0 = 1); shape ratios are "
      "the mean over the views along x, y and z, *_spread the (max - min) over the views of the same ratio; "
      "volume and wall area are the true 3-D values of the wall polyhedron\n",
      version_string(), cell);
  out += provenance_comment(p);
  out += "x_over_x0,turgor_kpa,area_ratio,diameter_ratio,perimeter_ratio,roundness_ratio,mce,steady,stop_reason,steps,"
         "simulated_time_s,wall_time_s,area_ratio_spread,diameter_ratio_spread,perimeter_ratio_spread,"
         "roundness_ratio_spread,volume_ratio,wall_area_ratio,diameter_um,projected_area_um2,perimeter_um,volume_um3,"
         "wall_area_um2,mean_pressure_kpa,leaked_fluid_particles,fluid_mass_ratio,osmotic_potential_kpa,"
         "water_potential_kpa,fluid_volume_share\n";
  const auto& f = r.fresh.metrics.one_cell().projected.mean;
  const auto& fw = r.fresh.metrics.one_cell().wall;
  for (const auto& s : r.states) {
    const auto& m = s.metrics.one_cell().projected.mean;
    const auto& sp = s.metrics.one_cell().projected.spread;
    const bool have = s.ok() && r.fresh.ok();
    auto num = [&](double v, int digits = 6) { return have ? fmt::format("{:.{}f}", v, digits) : std::string("nan"); };
    out += fmt::format("{:g},{:g},{},{},{},{},{},{},{},{},{:.6e},{:.2f},", s.x_over_x0, s.turgor / 1e3,
                       num(m.area / f.area), num(m.diameter / f.diameter), num(m.perimeter / f.perimeter),
                       num(m.roundness / f.roundness), num(s.metrics.one_cell().consistency.mce), s.ok() ? "true" : "false",
                       s.outcome.stop_reason, s.outcome.steps, s.outcome.simulated_time, s.outcome.wall_time);
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},", num(sp.area / f.area), num(sp.diameter / f.diameter),
                       num(sp.perimeter / f.perimeter), num(sp.roundness / f.roundness),
                       num(s.metrics.one_cell().wall.volume / fw.volume), num(s.metrics.one_cell().wall.area / fw.area),
                       num(m.diameter * 1e6, 4), num(m.area * 1e12, 2), num(m.perimeter * 1e6, 3),
                       num(s.metrics.one_cell().wall.volume * 1e18, 1), num(s.metrics.one_cell().wall.area * 1e12, 2),
                       num(s.metrics.one_cell().fluid.mean_pressure / 1e3, 3), s.metrics.one_cell().leaked_fluid);
    out += fmt::format("{},{},{},{}\n", num(s.metrics.one_cell().fluid.total_mass / r.fresh.metrics.one_cell().fluid.total_mass),
                       num(s.osmotic / 1e3, 3), num(s.water_potential() / 1e3, 3),
                       num(s.metrics.one_cell().fluid_volume_share()));
  }
  return out;
}

}  // namespace celldry
