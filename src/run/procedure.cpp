#include "run/procedure.hpp"

#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "core/error.hpp"
#include "physics/pressure.hpp"

namespace celldry {

const CellMeasurements& Measurements::one_cell() const {
  static const CellMeasurements not_measured{};
  if (cells.empty()) return not_measured;  // a state that was not run
  if (cells.size() != 1)
    throw std::logic_error(fmt::format("a single-cell result asked of a system of {} cells", cells.size()));
  return cells.front();
}

Measurements measure(const Simulation& sim) {
  Measurements mm;
  const auto& m = sim.model();
  const auto& s = sim.state();
  const auto pressure = fluid_pressures(m, s);
  const HealthReport health = sim.check_health();
  for (int c = 0; c < m.n_cells(); ++c) {
    CellMeasurements cm;
    cm.consistency = model_consistency(m, s, c);
    cm.fluid = fluid_summary(m, s, c, pressure);
    cm.wall = wall_geometry(m, s, c);
    try {
      cm.fluid_consistency = fluid_consistency(m, s, c, cm.wall);
    } catch (const NumericalFailure&) {
      // a state that blew up: its particles are spread too far for a neighbour search, and the
      // state's failure is reported already; the fluid's consistency is not measured (NaN: null)
      const double nan = std::numeric_limits<double>::quiet_NaN();
      cm.fluid_consistency = {0, nan, nan, nan, nan, nan, nan};
    }
    const CellSurface surface = cell_surface(m, s, c);
    cm.projected = projected_metrics(surface.x, surface.triangles, outline_options(m.cells[c].p));
    for (int i : health.particle_ids)
      if (health.criterion == "fluid_leak" && m.cells[c].fluid.contains(i)) ++cm.leaked_fluid;
    mm.cells.push_back(cm);
  }
  mm.tissue = tissue_measurements(m, s, sim.workspace());
  return mm;
}

StateResult run_state(Simulation& sim, const std::string& label, const LogFn& log, const ProgressFn& progress,
                      const RunMonitor* resume) {
  StateResult r;
  r.x_over_x0 = sim.state().cells.front().x_over_x0;
  r.turgor = sim.state().cells.front().turgor_to;
  const CellState& cs = sim.state().cells.front();
  const std::string load = cs.holds_water
                               ? fmt::format("fluid mass {:.4g} of the fresh, the turgor an output", cs.mass_factor_to)
                               : fmt::format("turgor {:g} kPa", r.turgor / 1e3);
  if (log) log(fmt::format("{}: X/X0 = {:g}, {}, {} fluid + {} wall particles, dt = {:g} s", label, r.x_over_x0, load,
                           sim.state().n_fluid(), sim.state().n_wall(), sim.model().dt));
  r.outcome = sim.run_to_steady([&](const Progress& p) { if (progress) progress(label, p); }, resume);
  r.turgor = sim.state().cells.front().state_turgor();
  r.osmotic = sim.state().cells.front().osmotic;
  r.metrics = measure(sim);
  if (log) log(fmt::format("{}: {} after {} steps ({:.3g} s simulated, {:.1f} s wall): {}", label, r.outcome.stop_reason,
                           r.outcome.steps, r.outcome.simulated_time, r.outcome.wall_time, r.outcome.message));
  if (log) log(fmt::format("{}: {}", label, performance_summary(r.outcome)));
  return r;
}

StateResult run_dried_state(const Simulation& fresh_steady, double x, const LogFn& log, const ProgressFn& progress) {
  Simulation sim = fresh_steady;
  sim.set_moisture(x);
  return run_state(sim, fmt::format("state X/X0={:g}", x), log, progress);
}

ProcedureResult run_procedure(const Model& model, const State& initial, double x, const LogFn& log,
                              const ProgressFn& progress) {
  ProcedureResult pr;
  pr.n_fluid = initial.n_fluid();
  pr.n_wall = initial.n_wall();
  Simulation sim(model, initial);
  sim.set_moisture(1.0);
  pr.fresh = run_state(sim, "fresh state", log, progress);
  if (x < 1.0 && pr.fresh.ok()) {
    sim.record_fresh_reference();
    sim.form_fresh_lamella();
    pr.dried = run_dried_state(sim, x, log, progress);
  }
  return pr;
}

}  // namespace celldry
