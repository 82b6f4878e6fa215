#include "run/paper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include <omp.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.hpp"
#include "io/dump.hpp"
#include "physics/membrane_balance.hpp"
#include "physics/pressure.hpp"
#include "run/setup.hpp"
#include "run/summary.hpp"
#include "run/concurrent.hpp"
#include "run/tissue.hpp"

namespace celldry {
namespace fs = std::filesystem;

std::string state_dir_name(double x) { return fmt::format("state_{:g}", x); }

SeriesResult run_series_with_files(const Model& model, const State& initial, const std::vector<double>& xs,
                                   const SeriesOutput& out, const StateFolders& folders) {
  // the final state of every state always, a crash snapshot after a failure, a trajectory on request;
  // one trajectory writer per running state (with out.jobs > 1, several states run at once)
  std::mutex traj_mutex;
  std::map<double, std::unique_ptr<TrajectoryWriter>> trajs;
  SeriesHooks hooks;
  hooks.before_state = [&](Simulation& sim, double x) {
    if (out.hooks.before_state) out.hooks.before_state(sim, x);
    if (out.dump_every > 0 && (!folders.with_trajectory || folders.with_trajectory(x))) {
      TrajectoryWriter* traj = nullptr;
      {
        const std::lock_guard<std::mutex> lock(traj_mutex);
        traj = (trajs[x] = std::make_unique<TrajectoryWriter>(folders.dir_for(x))).get();
      }
      sim.set_observer(out.dump_every,
                       [traj](const Simulation& s) { traj->write(s.model(), s.state(), fluid_pressures(s.model(), s.state())); });
    }
  };
  hooks.after_state = [&](const Simulation& sim, const StateResult& st) {
    if (out.hooks.after_state) out.hooks.after_state(sim, st);
    {
      const std::lock_guard<std::mutex> lock(traj_mutex);
      trajs.erase(st.x_over_x0);
    }
    const std::string dir = folders.dir_for(st.x_over_x0);
    write_snapshot(sim.model(), sim.state(), fluid_pressures(sim.model(), sim.state()), dir, "final");
    if (!st.outcome.health.ok)
      write_crash_snapshot(sim.model(), sim.last_good_state(), fluid_pressures(sim.model(), sim.last_good_state()),
                           sim.state(), fluid_pressures(sim.model(), sim.state()), st.outcome.health.id_kind,
                           st.outcome.health.particle_ids, dir);
  };
  CheckpointOptions ck;
  ck.dir_for = folders.dir_for;
  ck.every = out.checkpoint_every;
  ck.resume = out.resume;
  return run_series(model, initial, xs, out.log, out.progress, hooks, &ck, out.jobs, out.pool, out.pool_priority);
}

SeriesResult write_series(const Params& p, Resolution res, const std::vector<double>& xs, const SeriesOutput& out) {
  Model model;
  State init;
  initialise(p, res, model, init);
  auto state_dir = [&](double x) { return fs::path(out.dir) / state_dir_name(x); };
  SeriesOutput with_history = out;
  with_history.hooks.after_state = [&](const Simulation& sim, const StateResult& st) {
    if (out.hooks.after_state) out.hooks.after_state(sim, st);
    write_file_atomic((state_dir(st.x_over_x0) / "history.csv").string(), history_csv(st, model.p));
  };
  const SeriesResult r = run_series_with_files(model, init, xs, with_history,
                                               StateFolders{[&](double x) { return state_dir(x).string(); }, {}});
  for (const auto& st : r.states) {
    ProcedureResult pr;
    pr.fresh = r.fresh;
    if (st.x_over_x0 < 1.0) pr.dried = st;
    pr.n_fluid = r.n_fluid;
    pr.n_wall = r.n_wall;
    write_file_atomic((state_dir(st.x_over_x0) / "summary.json").string(),
                      summary_json(model, pr, st.outcome.wall_time).dump(2) + "\n");
  }
  write_file_atomic((fs::path(out.dir) / "series.csv").string(), series_csv(r, p));
  return r;
}

const std::vector<Table3Row>& paper_table3() {
  static const std::vector<Table3Row> rows = {{"apple", 0.81, 0.90, 0.90, 1.0},
                                              {"potato", 0.86, 0.93, 0.93, 1.0},
                                              {"grape", 0.77, 0.88, 0.88, 1.0},
                                              {"carrot", 0.45, 0.67, 0.67, 1.0}};
  return rows;
}

const std::vector<Alternative>& paper_alternatives() {
  static const std::vector<Alternative> alts = {
      {"default", {}},
      {"two-sided contraction (wall.contraction_mode=two_sided)", {"wall.contraction_mode=two_sided"}},
      {"dried fluid mass scaled with the contraction (procedure.dried_fluid_mass=scaled)",
       {"procedure.dried_fluid_mass=scaled"}},
      // Without the mass transfer nothing relaxes the particles' pressures to -Pi, and the SPH fluid
      // at the gauge pressure P - P_T becomes unstable at the relaxation method's coarse step
      // (apple: 5.05e-9 s; the dynamic method at 5e-9 s fails the same way, density out of band
      // after 24,500 steps). Half the limit is stable (docs/model-choices.md).
      {"no mass transfer (fluid.mass_transfer=false, relaxation.time_step_safety=0.5)",
       {"fluid.mass_transfer=false", "relaxation.time_step_safety=0.5"}},
  };
  return alts;
}

const std::vector<std::string>& water_loss_sets() {
  // the mirror boundary passes the fluid's local tension to the wall once the turgor is lost (without
  // it the wall's buckling tears it from the fluid: docs/model-choices.md, "Drying by water loss")
  static const std::vector<std::string> sets = {"fluid.density_method=summation", "procedure.fluid_packing_iterations=300",
                                                "procedure.drying=water_loss", "coupling.pressure_boundary=mirror",
                                                "fluid.renormalised_pressure_gradient=true"};
  return sets;
}

Ratios ratios(const StateResult& fresh, const StateResult& st) {
  Ratios q;
  q.ok = fresh.ok() && st.ok();
  if (!q.ok) return q;
  const auto& f = fresh.metrics.one_cell().projected.mean;
  const auto& m = st.metrics.one_cell().projected.mean;
  const auto& s = st.metrics.one_cell().projected.spread;
  q.A = m.area / f.area;
  q.D = m.diameter / f.diameter;
  q.P = m.perimeter / f.perimeter;
  q.R = m.roundness / f.roundness;
  q.dA = s.area / f.area;
  q.dD = s.diameter / f.diameter;
  q.dP = s.perimeter / f.perimeter;
  q.dR = s.roundness / f.roundness;
  q.V = st.metrics.one_cell().wall.volume / fresh.metrics.one_cell().wall.volume;
  q.S = st.metrics.one_cell().wall.area / fresh.metrics.one_cell().wall.area;
  q.mce = st.metrics.one_cell().consistency.mce;
  return q;
}

namespace {

/// The log and progress calls of one work item: with several items running at once, every line
/// starts with the item's name, so that the interleaved lines can be told apart.
struct ItemOutput {
  LogFn log;
  ProgressFn progress;
};
ItemOutput item_output(const PaperOptions& opt, bool concurrent, const std::string& name) {
  if (!concurrent) return {opt.log, opt.progress};
  ItemOutput o;
  if (opt.log) o.log = [log = opt.log, name](const std::string& line) { log("[" + name + "] " + line); };
  if (opt.progress)
    o.progress = [progress = opt.progress, name](const std::string& label, const Progress& p) { progress(name + " " + label, p); };
  return o;
}

const StateResult* find_state(const SeriesResult& r, double x) {
  for (const auto& st : r.states)
    if (std::abs(st.x_over_x0 - x) < 1e-12) return &st;
  return nullptr;
}

/// report.md: the one-bond balance's D/D0 (physics/membrane_balance.hpp) beside the simulated one.
std::string predicted_section(const PaperResult& res, const std::vector<std::string>& sets) {
  std::string out =
      "\n## What the model predicts, and what it restates (docs/model.md, section 11)\n\n"
      "Under the paper's contraction law a dried cell's size is set by a and b: a balance of the wall alone, "
      "without any fluid (the turgor's membrane tension P R / 2 against the neo-Hookean tension G t0 (1 - lambda^-6) "
      "and the contraction's sqrt(3) k_wc (s - f) / s, s = R / R_fresh, f = 1 - (a/b)(1 - X/X0)), gives D/D0 "
      "from the parameters alone. The fluid, the turgor and the mass transfer add the difference. Under drying by "
      "water loss (`celldry paper --water-loss`: its section below) no target is set and the shape is an output.\n\n"
      "| cell | X/X0 | target factor f | wall-alone balance D/D0 | simulated D/D0 | simulated - balance |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& [cell, r] : res.cells) {
    const law::MembraneBalance balance = law::MembraneBalance::from(load_params(cell, sets));
    for (const auto& st : r.states) {
      if (st.x_over_x0 >= 1.0) continue;
      const Ratios q = ratios(r.fresh, st);
      const double predicted = balance.diameter_ratio(st.x_over_x0);
      out += q.ok ? fmt::format("| {} | {:g} | {:.4f} | {:.4f} | {:.4f} | {:+.4f} |\n", cell, st.x_over_x0,
                                balance.drying.target_factor(st.x_over_x0), predicted, q.D, q.D - predicted)
                  : fmt::format("| {} | {:g} | {:.4f} | {:.4f} | failed | - |\n", cell, st.x_over_x0,
                                balance.drying.target_factor(st.x_over_x0), predicted);
    }
  }
  return out;
}

/// report.md: the fluid's bookkeeping against its particles in every state.
std::string fluid_section(const PaperResult& res) {
  std::string out =
      "\n## The fluid's bookkeeping (docs/model.md, section 10)\n\n"
      "The fluid's volume sum m/rho as a share of the volume inside the wall; in the bulk (the fluid particles "
      "within half the wall's radius of its centre) the mean density the model carries (the continuity density by "
      "default, the summed one under fluid.density_method = summation) and the mean kernel summation sum_j m_j W over "
      "the particle positions; and the fluid's mass against the fresh state's. "
      "A consistent fluid keeps the share near its fresh value and the two densities together (the checks: the share "
      "within 2% of the fresh state's in every state, the densities within 1%; `--consistent-fluid` is the fluid that "
      "passes them, docs/model.md 4.7); X/X0 is the drying law's input, not the water the fluid holds.\n\n"
      "| cell | X/X0 | fluid volume / wall volume | share / fresh share - 1 | bulk particles | model density [kg/m^3] | "
      "summation density [kg/m^3] | summation / model | fluid mass / fresh |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  double worst_share = 0, worst_density = 0;
  bool all_measured = true;
  for (const auto& [cell, r] : res.cells) {
    const double fresh_mass = r.fresh.ok() ? r.fresh.metrics.one_cell().fluid.total_mass : 0.0;
    const double fresh_share = r.fresh.ok() ? r.fresh.metrics.one_cell().fluid_volume_share() : 0.0;
    for (const auto& st : r.states) {
      if (!st.ok() || !(fresh_share > 0)) {
        out += fmt::format("| {} | {:g} | failed | - | - | - | - | - | - |\n", cell, st.x_over_x0);
        all_measured = false;
        continue;
      }
      const CellMeasurements& mm = st.metrics.one_cell();
      const FluidConsistency& fc = mm.fluid_consistency;
      const double share_change = mm.fluid_volume_share() / fresh_share - 1.0;
      const double density_ratio = fc.bulk_density > 0 ? fc.bulk_summation_density / fc.bulk_density : 0.0;
      worst_share = std::max(worst_share, std::abs(share_change));
      worst_density = std::max(worst_density, std::abs(density_ratio - 1.0));
      out += fmt::format("| {} | {:g} | {:.4f} | {:+.2f}% | {} | {:.2f} | {:.2f} | {:.4f} | {:.4f} |\n", cell, st.x_over_x0,
                         mm.fluid_volume_share(), 100 * share_change, fc.bulk_particles, fc.bulk_density,
                         fc.bulk_summation_density, density_ratio, fresh_mass > 0 ? mm.fluid.total_mass / fresh_mass : 0.0);
    }
  }
  out += fmt::format("\nLargest change of the share from the fresh state's: {:.2f}% ({} the 2% check); largest difference of "
                     "the bulk's summed density from the model's: {:.2f}% ({} the 1% check){}.\n",
                     100 * worst_share, worst_share <= 0.02 ? "passes" : "fails", 100 * worst_density,
                     worst_density <= 0.01 ? "passes" : "fails", all_measured ? "" : "; a state that failed is not counted");
  return out;
}

/// report.md: the water-loss series (PaperOptions::water_loss) beside the paper model's D/D0.
std::string water_loss_section(const PaperResult& res, Resolution resolution) {
  std::string out = fmt::format(
      "\n## Drying by water loss (docs/model.md 4.9), {} resolution\n\n"
      "The same cells with `procedure.drying = water_loss` (with the summed, packed fluid and the mirror boundary): a "
      "state X/X0 holds X/X0 of "
      "the fresh water and all the dry matter, no contraction force acts and no mass crosses the wall, so the turgor "
      "is an output. Ratios against the water-loss run's fresh state; P/P0 the perimeter, R/R0 the roundness; the "
      "water potential Psi = P + Pi0 / X; the last column the paper model's D/D0 at the same X/X0 (main run). A "
      "state that ends in a numerical failure is named, and its numbers are not reported "
      "(docs/model-choices.md, \"Drying by water loss\").\n\n"
      "| cell | X/X0 | stop reason | turgor [kPa] | A/A0 | D/D0 | P/P0 | R/R0 | V/V0 | fluid mass / fresh | "
      "water potential [kPa] | MCE [%] | paper model's D/D0 |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      to_string(resolution));
  for (const auto& [cell, r] : res.water_loss) {
    const SeriesResult* paper = nullptr;
    for (const auto& [name, sr] : res.cells)
      if (name == cell) paper = &sr;
    const double fresh_mass = r.fresh.ok() ? r.fresh.metrics.one_cell().fluid.total_mass : 0.0;
    for (const auto& st : r.states) {
      const StateResult* main = paper ? find_state(*paper, st.x_over_x0) : nullptr;
      const Ratios pq = main ? ratios(paper->fresh, *main) : Ratios{};
      const std::string paper_d = pq.ok ? fmt::format("{:.4f}", pq.D) : "-";
      if (!st.ok() || !r.fresh.ok()) {
        out += fmt::format("| {} | {:g} | {} | - | - | - | - | - | - | - | - | - | {} |\n", cell, st.x_over_x0,
                           st.outcome.stop_reason, paper_d);
        continue;
      }
      const Ratios q = ratios(r.fresh, st);
      out += fmt::format("| {} | {:g} | {} | {:.1f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.1f} | {:+.3f} | {} |\n",
                         cell, st.x_over_x0, st.outcome.stop_reason, st.turgor / 1e3, q.A, q.D, q.P, q.R, q.V,
                         fresh_mass > 0 ? st.metrics.one_cell().fluid.total_mass / fresh_mass : 0.0,
                         st.water_potential() / 1e3, 100 * q.mce, paper_d);
    }
  }
  return out;
}

/// report.md: the tissue blocks (PaperOptions::tissue) beside the single cell of the main run.
std::string tissue_section(const PaperResult& res, const PaperOptions& opt) {
  const Params p0 = load_params(opt.tissue_cells.front(), opt.sets);
  std::string out = fmt::format(
      "\n## Tissue (docs/model.md 14), {} resolution\n\n"
      "A block of {}x{}x{} cells of one type ({}), each with its own fluid and wall, in contact and bonded by the middle "
      "lamella, dried through the same states. Ratios against the tissue's fresh state: the cells' total wall volume, "
      "the envelope (the convex hull of every wall particle), the porosity against the envelope, each cell's projected "
      "D/D0 over the cells (mean, sd, range), the middle-lamella bonds broken so far, and the tissue's consistency error "
      "over its cut planes. The single cell's D/D0 and V/V0 are the main run's ({} resolution).\n\n"
      "| cell | X/X0 | stop reason | cells V/V0 | envelope V/V0 | porosity | cell D/D0 mean | sd | min-max | "
      "single cell D/D0 | single cell V/V0 | bonds broken | tissue MCE [%] | steps | wall time [s] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      to_string(opt.alternatives_resolution), opt.tissue_blocks[0], opt.tissue_blocks[1], opt.tissue_blocks[2],
      geometry_description(p0),
      to_string(opt.resolution));
  for (const auto& [cell, r] : res.tissue) {
    const SeriesResult* single = nullptr;
    for (const auto& [name, sr] : res.cells)
      if (name == cell) single = &sr;
    for (const auto& st : r.states) {
      const StateResult* main = single ? find_state(*single, st.x_over_x0) : nullptr;
      const Ratios q = main ? ratios(single->fresh, *main) : Ratios{};
      const std::string single_d = q.ok ? fmt::format("{:.4f}", q.D) : "-", single_v = q.ok ? fmt::format("{:.4f}", q.V) : "-";
      if (!st.ok() || !r.fresh.ok()) {
        out += fmt::format("| {} | {:g} | {} | - | - | - | - | - | - | {} | {} | - | - | {} | {:.1f} |\n", cell,
                           st.x_over_x0, st.outcome.stop_reason, single_d, single_v, st.outcome.steps, st.outcome.wall_time);
        continue;
      }
      const TissueMeasurements &t = st.metrics.tissue, &t0 = r.fresh.metrics.tissue;
      const Spread d = cell_diameter_spread(r.fresh, st);
      out += fmt::format("| {} | {:g} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f}-{:.4f} | {} | {} | {}/{} | "
                         "{:+.3f} | {} | {:.1f} |\n",
                         cell, st.x_over_x0, st.outcome.stop_reason, t.cells_volume / t0.cells_volume,
                         t.envelope_volume / t0.envelope_volume, t.porosity(), d.mean, d.sd, d.min, d.max, single_d, single_v,
                         t.lamella_broken, t.lamella_bonds, 100 * t.consistency.error, st.outcome.steps,
                         st.outcome.wall_time);
    }
  }
  return out;
}

/// The parameters of a tissue block of `cell` in the paper run: the tissue.* keys of opt.sets, in
/// a block of opt.tissue_blocks cells.
Params tissue_params(const PaperOptions& opt, const std::string& cell) {
  auto sets = opt.sets;
  sets.push_back(fmt::format("tissue.cells_x={}", opt.tissue_blocks[0]));
  sets.push_back(fmt::format("tissue.cells_y={}", opt.tissue_blocks[1]));
  sets.push_back(fmt::format("tissue.cells_z={}", opt.tissue_blocks[2]));
  return load_params(cell, sets);
}

/// The folder under DIR/compression of a compression test of the paper run: the cell, "tissue" and
/// the block for a tissue, and the state it starts from.
std::string compression_name(const std::string& cell, const std::array<int, 3>* block, double x) {
  return block ? fmt::format("{}_tissue_{}x{}x{}_state_{:g}", cell, (*block)[0], (*block)[1], (*block)[2], x)
               : fmt::format("{}_state_{:g}", cell, x);
}

/// report.md: the compression tests (PaperOptions::compress), one row per step.
std::string compression_section(const PaperResult& res, const PaperOptions& opt) {
  const Params p = load_params(opt.compress_cell, opt.sets);
  std::string out = fmt::format(
      "\n## Compression between two plates (docs/model.md 15), {} resolution\n\n"
      "The {} cell{}, pressed between two rigid, flat, frictionless plates "
      "in {} displacement steps to a nominal strain of {:g}, each step run to its steady state ({} limit). The force is "
      "the plates' mean; the contact area the projected vertex areas of the wall particles a plate pushes; F/(P A) - 1 "
      "the force against the wall pressure times that area (exact for a membrane without bending between "
      "frictionless plates), split into bending's share and the bonds' tension's share, and of the latter the compressed bonds' part "
      "(positive: onto the plates; a wall compressed along the contact line does not leave the plate tangentially, "
      "docs/model.md 15); the stretches the largest and smallest principal stretches of any wall triangle against "
      "its unstressed shape (the wall-failure indicator is compression.failure_stretch = {:g}). In a tissue the pressure is the cells' volume-weighted mean, and the load "
      "also passes through the walls between cells, so F = P A is not expected there. Files: "
      "compression/<test>/compression.csv and .json, step_<k>/final.*.\n\n"
      "| test | X/X0 | strain | steady | force [mN] | contact area [um^2] | pressure [kPa] | F/(P A) - 1 | bending share | "
      "bonds' share | of which compressed bonds | largest stretch | smallest stretch | time steps | wall time [s] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      to_string(opt.alternatives_resolution), opt.compress_cell,
      opt.compress_tissue ? fmt::format(", and a fresh {}x{}x{} tissue block of it ({})", opt.tissue_blocks[0],
                                        opt.tissue_blocks[1], opt.tissue_blocks[2], geometry_description(p))
                          : std::string(),
      p.compression_steps, p.compression_strain,
      option_name(p.compression_drainage), p.failure_stretch);
  std::string failures;
  for (const auto& [name, r] : res.compression) {
    if (!r.fresh.ok() || (r.dried && !r.dried->ok())) {
      out += fmt::format("| {} | {:g} | - | **no**: {} | - | - | - | - | - | - | - | - | - | - | {:.1f} |\n", name, r.x_over_x0,
                         r.start().outcome.stop_reason, r.wall_time);
      failures += fmt::format("- {}: not pressed (the state it starts from is not steady)\n", name);
      continue;
    }
    for (const CompressionStep& st : r.steps) {
      const CompressionMeasurements& c = st.measured;
      // the plates only touch at the start: no force to compare with P A yet
      if (st.ok() && st.phase == "start") {
        out += fmt::format("| {} | {:g} | {:.3f} | yes | {:.3g} | {:.0f} | {:.1f} | - | - | - | - | {:.4f} | {:.4f} | {} | {:.1f} |\n",
                           name, r.x_over_x0, st.strain, 1e3 * c.force(), 1e12 * c.area(), c.pressure / 1e3,
                           c.max_stretch, c.min_stretch, st.outcome.steps, st.outcome.wall_time);
        continue;
      }
      out += st.ok() ? fmt::format("| {} | {:g} | {:.3f} | yes | {:.4g} | {:.0f} | {:.1f} | {:+.4f} | {:+.4f} | {:+.4f} | {:+.4f} | "
                                   "{:.4f} | {:.4f} | {} | {:.1f} |\n",
                                   name, r.x_over_x0, st.strain, 1e3 * c.force(), 1e12 * c.area(), c.pressure / 1e3,
                                   c.pressure_area_error(), c.bending_share(), c.membrane_share(),
                                   c.membrane_compression_share(), c.max_stretch, c.min_stretch, st.outcome.steps,
                                   st.outcome.wall_time)
                     : fmt::format("| {} | {:g} | {:.3f} | **no**: {} | - | - | - | - | - | - | - | - | - | {} | {:.1f} |\n", name,
                                   r.x_over_x0, st.strain, st.outcome.stop_reason, st.outcome.steps, st.outcome.wall_time);
    }
    failures += fmt::format("- {}: {}\n", name, wall_failure_text(r, p));
  }
  out += "\nThe wall-failure indicator (the wall does not break; docs/model.md 15):\n\n" + failures;
  return out;
}

}  // namespace

PaperResult run_paper(const PaperOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  PaperResult res;
  const auto& t3 = paper_table3();
  // validate every cell's configuration before the long run starts
  for (const auto& row : t3) {
    Model m;
    State s;
    initialise(load_params(row.cell, opt.sets), opt.resolution, m, s);
  }
  // and the compression tests' (the compression.* keys, before any state runs)
  if (opt.compress) {
    const Params p = load_params(opt.compress_cell, opt.sets);
    Model m;
    State s;
    initialise(p, opt.alternatives_resolution, m, s);
    for (const double x : opt.compress_states) check_compression(m, p, x);
    if (opt.compress_tissue) {
      const Params pt = tissue_params(opt, opt.compress_cell);
      Model mt;
      State st;
      initialise_tissue(pt, opt.alternatives_resolution, mt, st);
      check_compression(mt, pt, 1.0);
    }
  }
  // The four series and the alternative readings are items of one pool of opt.jobs workers, each
  // on its share of the threads (the results are the same for any split: run/concurrent.hpp). A
  // cell's item runs its fresh state and then adds its dried states to the pool, so that the
  // second worker does not idle while the longest cell finishes. Items start in the order: the
  // cells' fresh states, the dried states, the alternatives (short coarse runs that fill the end).
  // With jobs = 1 everything runs one after the other on all threads: the cells, then the
  // alternatives. The cells are stored and reported in Table 3's order.
  constexpr int kCellPriority = 2, kDriedPriority = 1, kAlternativePriority = 0;
  const int jobs = std::max(1, opt.jobs);
  const int threads = omp_get_max_threads();
  const bool concurrent = jobs > 1;
  if (opt.log && concurrent)
    opt.log(fmt::format("paper: up to {} states at a time, {} OpenMP threads shared as {} per state; every line is "
                        "marked with its cell",
                        jobs, threads, fmt::join(team_sizes(jobs, threads), "/")));
  const std::unique_ptr<TaskPool> pool = concurrent ? std::make_unique<TaskPool>(jobs, threads) : nullptr;

  // alternative readings: fresh + X/X0 = 0.1 of every cell
  struct AltRow { std::string cell, label; Ratios q; double wall_time = 0; std::string stop; };
  struct AltItem { const Alternative* alt; const char* cell; };
  std::vector<AltItem> alt_items;
  if (opt.alternatives)
    for (const auto& alt : paper_alternatives())
      for (const auto& row : t3)
        if (opt.alternative_cells.empty() ||
            std::find(opt.alternative_cells.begin(), opt.alternative_cells.end(), row.cell) != opt.alternative_cells.end())
          alt_items.push_back({&alt, row.cell});
  std::vector<AltRow> alt_rows(alt_items.size());

  const int n_cells = static_cast<int>(t3.size());
  const int n_water = opt.water_loss ? n_cells : 0;
  const int n_tissue = opt.tissue ? static_cast<int>(opt.tissue_cells.size()) : 0;
  std::vector<SeriesResult> series(t3.size()), water(static_cast<std::size_t>(n_water)),
      tissues(static_cast<std::size_t>(n_tissue));
  std::vector<double> series_done(t3.size(), 0.0);  // when each cell's last state finished [s]
  const auto run_cell = [&](int c) {
    const auto& row = t3[static_cast<std::size_t>(c)];
    const ItemOutput io = item_output(opt, concurrent, row.cell);
    SeriesOutput so{(fs::path(opt.out_dir) / row.cell).string(), io.log, io.progress, {}, opt.dump_every,
                    opt.checkpoint_every, opt.resume};
    so.pool = pool.get();
    so.pool_priority = kDriedPriority;
    series[static_cast<std::size_t>(c)] = write_series(load_params(row.cell, opt.sets), opt.resolution, opt.states, so);
    series_done[static_cast<std::size_t>(c)] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const auto run_alternative = [&](int k) {
    const auto& [alt, cell] = alt_items[static_cast<std::size_t>(k)];
    // marked with the cell and the reading's short name (its label before the --set values)
    const ItemOutput io = item_output(opt, concurrent, fmt::format("{}, {}", cell, alt->label.substr(0, alt->label.find(" ("))));
    auto sets = opt.sets;
    sets.insert(sets.end(), alt->sets.begin(), alt->sets.end());
    Model m;
    State s;
    initialise(load_params(cell, sets), opt.alternatives_resolution, m, s);
    const auto ta = std::chrono::steady_clock::now();
    if (io.log) io.log(fmt::format("alternative reading '{}', {}:", alt->label, cell));
    const auto pr = run_procedure(m, s, 0.1, io.log, io.progress);
    AltRow ar{cell, alt->label, {}, 0, pr.target().outcome.stop_reason};
    if (pr.dried) ar.q = ratios(pr.fresh, *pr.dried);
    ar.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count();
    alt_rows[static_cast<std::size_t>(k)] = ar;
  };
  const auto run_water_loss = [&](int c) {
    const auto& row = t3[static_cast<std::size_t>(c)];
    const ItemOutput io = item_output(opt, concurrent, fmt::format("{}, water loss", row.cell));
    auto sets = opt.sets;
    sets.insert(sets.end(), water_loss_sets().begin(), water_loss_sets().end());
    SeriesOutput so{(fs::path(opt.out_dir) / "water_loss" / row.cell).string(), io.log, io.progress, {}, opt.dump_every,
                    opt.checkpoint_every, opt.resume};
    so.pool = pool.get();
    so.pool_priority = kAlternativePriority;
    if (io.log) io.log(fmt::format("drying by water loss, {}:", row.cell));
    water[static_cast<std::size_t>(c)] =
        write_series(load_params(row.cell, sets), opt.alternatives_resolution, opt.water_loss_states, so);
  };
  const auto run_tissue = [&](int c) {
    const std::string& cell = opt.tissue_cells[static_cast<std::size_t>(c)];
    const ItemOutput io = item_output(opt, concurrent, fmt::format("{}, tissue", cell));
    SeriesOutput so{(fs::path(opt.out_dir) / "tissue" / cell).string(), io.log, io.progress, {}, opt.dump_every,
                    opt.checkpoint_every, opt.resume};
    so.pool = pool.get();
    so.pool_priority = kDriedPriority;
    if (io.log) io.log(fmt::format("tissue of {} cells:", cell));
    tissues[static_cast<std::size_t>(c)] =
        write_tissue(tissue_params(opt, cell), opt.alternatives_resolution, opt.states, so).series;
  };
  // the compression tests: the cell from each of compress_states, then the fresh tissue block
  const int n_compress_cell = opt.compress ? static_cast<int>(opt.compress_states.size()) : 0;
  const int n_compress = n_compress_cell + (opt.compress && opt.compress_tissue ? 1 : 0);
  std::vector<std::pair<std::string, CompressionResult>> compressions(static_cast<std::size_t>(n_compress));
  const auto run_compress = [&](int k) {
    const bool block = k == n_compress_cell;
    const double x = block ? 1.0 : opt.compress_states[static_cast<std::size_t>(k)];
    const std::string name = compression_name(opt.compress_cell, block ? &opt.tissue_blocks : nullptr, x);
    const ItemOutput io = item_output(opt, concurrent, fmt::format("{}, compression", name));
    const Params p = block ? tissue_params(opt, opt.compress_cell) : load_params(opt.compress_cell, opt.sets);
    Model m;
    State s;
    if (block) initialise_tissue(p, opt.alternatives_resolution, m, s);
    else initialise(p, opt.alternatives_resolution, m, s);
    if (io.log) io.log(fmt::format("compression test {}:", name));
    compressions[static_cast<std::size_t>(k)] = {
        name, run_compression(m, s, p, x, {(fs::path(opt.out_dir) / "compression" / name).string(), io.log, io.progress})};
  };
  // the items: the cells, the tissues, the water-loss series and the compression tests (each as
  // long as a cell or more), the alternatives
  const int n_long = n_cells + n_tissue + n_water + n_compress;
  const int n_items = n_long + static_cast<int>(alt_items.size());
  const auto run_item = [&](int i) {
    if (i < n_cells) run_cell(i);
    else if (i < n_cells + n_tissue) run_tissue(i - n_cells);
    else if (i < n_cells + n_tissue + n_water) run_water_loss(i - n_cells - n_tissue);
    else if (i < n_long) run_compress(i - n_cells - n_tissue - n_water);
    else run_alternative(i - n_long);
  };
  if (pool) {
    pool->for_each(n_items, run_item, [&](int i) {
      return i < n_cells + n_tissue ? kCellPriority : i < n_long ? kDriedPriority : kAlternativePriority;
    });
  } else {
    for (int i = 0; i < n_items; ++i) run_item(i);
  }
  for (std::size_t c = 0; c < t3.size(); ++c) {
    res.cells.emplace_back(t3[c].cell, std::move(series[c]));
    res.all_ok = res.all_ok && res.cells.back().second.all_ok();
  }
  for (int c = 0; c < n_water; ++c) res.water_loss.emplace_back(t3[static_cast<std::size_t>(c)].cell, std::move(water[static_cast<std::size_t>(c)]));
  for (int c = 0; c < n_tissue; ++c) {
    res.tissue.emplace_back(opt.tissue_cells[static_cast<std::size_t>(c)], std::move(tissues[static_cast<std::size_t>(c)]));
    res.all_ok = res.all_ok && res.tissue.back().second.all_ok();
  }
  for (auto& c : compressions) {
    res.all_ok = res.all_ok && c.second.all_ok();
    res.compression.push_back(std::move(c));
  }
  const double series_time = *std::max_element(series_done.begin(), series_done.end());
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // table3.csv
  const double x_end = 0.1;
  std::string csv = "cell,quantity,model,paper,difference,spread_over_views\n";
  std::string table =
      "| cell | A/A0 model | paper | D/D0 model | paper | P/P0 model | paper | R/R0 model | paper | max abs difference |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<double> d_end;
  for (std::size_t c = 0; c < res.cells.size(); ++c) {
    const auto& [cell, r] = res.cells[c];
    const StateResult* last = find_state(r, x_end);
    const Ratios q = last ? ratios(r.fresh, *last) : Ratios{};
    const double model[4] = {q.A, q.D, q.P, q.R};
    const double spread[4] = {q.dA, q.dD, q.dP, q.dR};
    const double paper[4] = {t3[c].A, t3[c].D, t3[c].P, t3[c].R};
    const char* names[4] = {"A/A0", "D/D0", "P/P0", "R/R0"};
    table += "| " + cell;
    double worst = 0;
    for (int k = 0; k < 4; ++k) {
      csv += q.ok ? fmt::format("{},{},{:.4f},{:.2f},{:+.4f},{:.4f}\n", cell, names[k], model[k], paper[k],
                                model[k] - paper[k], spread[k])
                  : fmt::format("{},{},nan,{:.2f},nan,nan\n", cell, names[k], paper[k]);
      table += q.ok ? fmt::format(" | {:.3f} ± {:.3f} | {:.2f}", model[k], 0.5 * spread[k], paper[k])
                    : fmt::format(" | failed | {:.2f}", paper[k]);
      if (q.ok) worst = std::max(worst, std::abs(model[k] - paper[k]));
    }
    table += q.ok ? fmt::format(" | {:.3f} |\n", worst) : " | - |\n";
    d_end.push_back(q.D);
  }
  {
    std::string head = fmt::format("# celldry {} replication of Rathnayaka et al. 2018, Table 3 at X/X0 = 0.1, {} "
                                   "resolution; one line per cell with its full resolved configuration\n",
                                   version_string(), to_string(opt.resolution));
    for (const auto& row : t3) head += fmt::format("# {}: ", row.cell) + provenance_comment(load_params(row.cell, opt.sets)).substr(2);
    csv = head + csv;
  }
  const std::string table3_path = (fs::path(opt.out_dir) / "table3.csv").string();
  if (find_state(res.cells.front().second, x_end)) write_file_atomic(table3_path, csv);

  // report.md
  std::string rep = fmt::format("# celldry {}: replication of Rathnayaka et al., Soft Matter 2018\n\n", version_string());
  {
    const Params apple = load_params("apple", opt.sets);
    const auto oo = outline_options(apple);
    rep += fmt::format(
        "Resolution: {}. Wall time: {:.1f} s in all (the four series done after {:.1f} s). Ratios are normalised by the "
        "fresh state. Shape metrics: the cell's orthographic projection along x, y and z ({} outline, pixel = R0/{:g}, "
        "{:.3g} um for apple), averaged over the three views; ± is half the spread (max - min) over the views.\n\n",
        to_string(opt.resolution), res.wall_time, series_time, option_name(oo.method), apple.pixels_per_radius, oo.pixel * 1e6);
  }
  rep += "## Table 3 (X/X0 = 0.1)\n\n" + table;
  rep += "\n## Every state\n\nV/V0 and S/S0 are the true 3-D volume and wall area of the wall polyhedron.\n\n"
         "| cell | X/X0 | steady | stop reason | MCE [%] | A/A0 | D/D0 | P/P0 | R/R0 | V/V0 | S/S0 | steps | wall time [s] |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  bool monotone = true, round = true, stable = true, mce_ok = true;
  for (const auto& [cell, r] : res.cells) {
    double prev = 2.0;
    for (const auto& st : r.states) {
      const Ratios q = ratios(r.fresh, st);
      rep += q.ok ? fmt::format("| {} | {:g} | yes | {} | {:+.3f} | {:.4f} | {:.4f} ± {:.4f} | {:.4f} | {:.4f} | {:.4f} | "
                                "{:.4f} | {} | {:.1f} |\n",
                                cell, st.x_over_x0, st.outcome.stop_reason, 100 * q.mce, q.A, q.D, 0.5 * q.dD, q.P, q.R,
                                q.V, q.S, st.outcome.steps, st.outcome.wall_time)
                  : fmt::format("| {} | {:g} | **no** | {} | - | - | - | - | - | - | - | {} | {:.1f} |\n", cell,
                                st.x_over_x0, st.outcome.stop_reason, st.outcome.steps, st.outcome.wall_time);
      stable = stable && st.ok();
      if (q.ok) {
        monotone = monotone && q.D <= prev + 1e-9;
        prev = q.D;
        round = round && st.metrics.one_cell().projected.mean.roundness > 0.98;
        mce_ok = mce_ok && std::abs(q.mce) < 0.01;
      }
    }
  }
  auto mark = [](bool b) { return b ? "met" : "**NOT met**"; };
  auto finite_all = [&]() { return std::all_of(d_end.begin(), d_end.end(), [](double d) { return std::isfinite(d); }); };
  const bool have_end = d_end.size() == 4 && finite_all();
  const bool carrot_most = have_end && d_end[3] < std::min({d_end[0], d_end[1], d_end[2]});
  const bool potato_least = have_end && d_end[1] > std::max({d_end[0], d_end[2], d_end[3]});
  rep += fmt::format("\n## Qualitative checks (the paper's headline results, docs/model.md section 11)\n\n- monotone shrinkage with drying: {}\n"
                     "- carrot shrinks most (smallest D/D0 at X/X0 = 0.1): {}\n"
                     "- potato shrinks least: {}\n- cells stay round (roundness > 0.98 in every state): {}\n"
                     "- every state steady down to X/X0 = 0.1: {}\n- |MCE| < 1% in every state: {}\n",
                     mark(monotone), mark(carrot_most), mark(potato_least), mark(round), mark(stable), mark(mce_ok));
  rep += predicted_section(res, opt.sets);
  rep += fluid_section(res);
  if (!res.tissue.empty()) rep += tissue_section(res, opt);
  if (!res.water_loss.empty()) rep += water_loss_section(res, opt.alternatives_resolution);
  if (!res.compression.empty()) rep += compression_section(res, opt);
  if (!alt_rows.empty()) {
    rep += fmt::format(
        "\n## Alternative readings (docs/model.md, section 12), {} resolution, X/X0 = 0.1\n\n"
        "How the result moves when one open choice is read differently; the default row is the same model at this "
        "resolution. The literal reading of how the turgor reaches the wall (coupling.turgor_load = fluid_particles: "
        "the fluid pushes the wall, with the mirror boundary and the renormalised gradient that pass its pressure) is "
        "not among them: its fluid does not come to rest in the fresh state, so no dried state follows from "
        "it (measured in docs/model-choices.md, \"How the turgor reaches the wall\").\n\n| reading | cell | stop reason | A/A0 | D/D0 | V/V0 | MCE [%] | wall time [s] |\n"
        "|---|---|---|---|---|---|---|---|\n",
        to_string(opt.alternatives_resolution));
    for (const auto& a : alt_rows)
      rep += a.q.ok ? fmt::format("| {} | {} | {} | {:.4f} | {:.4f} | {:.4f} | {:+.3f} | {:.1f} |\n", a.label, a.cell,
                                  a.stop, a.q.A, a.q.D, a.q.V, 100 * a.q.mce, a.wall_time)
                    : fmt::format("| {} | {} | {} | - | - | - | - | {:.1f} |\n", a.label, a.cell, a.stop, a.wall_time);
  }
  if (opt.link_figures) {
    rep += "\n## Figures\n\nDrawn by `celldry plot` (python/celldry_plot.py) from the files in this folder.\n\n"
           "- D/D0 of all cells: ![D/D0](figures/diameter_all_cells.png)\n";
    for (const auto& [cell, r] : res.cells)
      rep += fmt::format("- {0}: [ratios](figures/{0}_ratios.png), [3-D views](figures/{0}_states_3d.png), "
                         "[sections](figures/{0}_states_section.png), [convergence](figures/{0}_convergence.png)\n",
                         cell);
    if (!res.compression.empty()) {
      const std::string& c = opt.compress_cell;
      if (!opt.compress_states.empty())
        rep += fmt::format("- compression of the {0} cell: [force against strain](figures/{0}_compression_force.png), "
                           "[pressure and contact area](figures/{0}_compression_pressure_area.png), "
                           "[sections](figures/{0}_compression_sections.png)\n",
                           c);
      if (opt.compress_tissue)
        rep += fmt::format("- compression of the {0} tissue: [force against strain](figures/{0}_tissue_compression_force.png), "
                           "[pressure and contact area](figures/{0}_tissue_compression_pressure_area.png), "
                           "[sections](figures/{0}_tissue_compression_sections.png)\n",
                           c);
    }
    rep += "\nParticle files of every state's final steady state: `<cell>/state_<X>/final.xyz` (OVITO), `final.data` "
           "(LAMMPS data with the wall bonds), `final.vtp`/`final.pvd` (ParaView).\n";
  }
  rep += "\nSee docs/model-choices.md for every modelling choice behind these numbers.\n";
  write_file_atomic((fs::path(opt.out_dir) / "report.md").string(), rep);
  return res;
}

}  // namespace celldry
