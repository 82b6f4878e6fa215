// celldry command-line program: the only place that knows about argv, the terminal and files.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "config/params.hpp"
#include "core/cpus.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "core/memory.hpp"
#include "run/checkpoint.hpp"
#include "run/summary.hpp"
#include "run/procedure.hpp"
#include "run/run_job.hpp"
#include "run/paper.hpp"
#include "run/calibrate.hpp"
#include "run/study.hpp"
#include "run/series.hpp"
#include "run/setup.hpp"
#include "run/compress.hpp"
#include "run/tissue.hpp"
#include "state/model.hpp"

using namespace celldry;

namespace {

/// Trajectories, checkpoints and resuming (run, series, paper).
struct OutputOptions {
  std::int64_t dump_every = 0;
  std::int64_t checkpoint_every = 50000;
  bool no_resume = false;
  bool no_memory_check = false;
};

struct CommonOptions {
  std::string cell;
  std::string resolution = "paper";
  std::vector<std::string> sets;
  bool paper_faithful = false;
  bool consistent_fluid = false;
  int threads = 0;
  OutputOptions out;
};

constexpr const char* kPaperFaithfulHelp =
    "the paper-faithful steady-state method: the model's equations at the fixed numerics.time_step_s until the "
    "steady criteria hold (same as --set steady.method=dynamic; about 4 times slower than the default relaxation "
    "method, which reaches the same steady states: docs/model-choices.md)";

/// --paper-faithful is steady.method=dynamic, given before the --set values (which can override it).
void apply_paper_faithful(bool on, std::vector<std::string>& sets) {
  if (on) sets.insert(sets.begin(), "steady.method=dynamic");
}

std::string consistent_fluid_help() {
  std::string sets;
  for (const auto& s : consistent_fluid_sets()) sets += " --set " + s;
  return "the consistent fluid: its density summed over the particle positions, packed into the wall at the start "
         "and again once each state's damped stage has settled, so that it fills the same share of the cell in every "
         "state (same as" + sets + "; a step about 5 times slower than the default's: docs/model.md 4.7, docs/model-choices.md)";
}

/// --consistent-fluid is consistent_fluid_sets(), given before the --set values (which can override them).
void apply_consistent_fluid(bool on, std::vector<std::string>& sets) {
  if (on) sets.insert(sets.begin(), consistent_fluid_sets().begin(), consistent_fluid_sets().end());
}

void add_output_options(CLI::App* sub, OutputOptions& o) {
  sub->add_option("--checkpoint-every", o.checkpoint_every,
                  "steps between checkpoints of a running state (DIR/.../checkpoint.ckpt, the last two kept; a "
                  "multiple of numerics.check_interval; 0: none; default 50000). A finished state always leaves "
                  "final.ckpt")
      ->check(CLI::Range(static_cast<std::int64_t>(0), static_cast<std::int64_t>(1) << 40));
  sub->add_flag("--no-resume", o.no_resume,
                "start from scratch even if the output folder holds checkpoints of an earlier run (by default finished "
                "states are loaded and an interrupted state continues, bit for bit)");
  sub->add_flag("--no-memory-check", o.no_memory_check,
                "run even when the estimated memory ('celldry check' prints it) exceeds what this machine has available");
  sub->add_option("--dump-every", o.dump_every,
                  "also write a trajectory frame every N steps (trajectory.xyz, trajectory.pvd + trajectory/*.vtp); "
                  "the final state of every state is always written as final.xyz, final.data, final.vtp")
      ->check(CLI::Range(static_cast<std::int64_t>(1), static_cast<std::int64_t>(1) << 40));
}

/// --checkpoint-every must hit health checks, where the run's monitor is complete.
void check_checkpoint_interval(const OutputOptions& o, const Params& p) {
  check_checkpoint_every(o.checkpoint_every, p, "--checkpoint-every");
}

void add_common(CLI::App* sub, CommonOptions& o, bool with_dump = true) {
  sub->add_option("cell", o.cell, "preset (apple, potato, grape, carrot) or a TOML file")->required();
  sub->add_option("--resolution", o.resolution,
                  "paper: the paper's particle counts (default); coarse: ~600 wall particles, fluid count and h "
                  "scaled to keep the paper's h/spacing (numerics.coarse_n_wall)")
      ->check(CLI::IsMember({"paper", "coarse"}));
  sub->add_option("--set", o.sets, "override a configuration value, key=value (see 'celldry schema'); repeatable")
      ->allow_extra_args(false);
  sub->add_flag("--paper-faithful", o.paper_faithful, kPaperFaithfulHelp);
  sub->add_flag("--consistent-fluid", o.consistent_fluid, consistent_fluid_help());
  sub->add_option("--threads", o.threads, "OpenMP threads (default: OMP_NUM_THREADS or the CPUs this process may use)")
      ->check(CLI::Range(1, 4096));
  if (with_dump) add_output_options(sub, o.out);
}

/// Sets the OpenMP threads (0: OMP_NUM_THREADS or the CPUs the process may use) and warns when
/// they exceed the CPUs the process may use.
void set_threads(int n) {
  if (n > 0) omp_set_num_threads(n);
  const std::string warning = oversubscription_warning(omp_get_max_threads());
  if (!warning.empty()) std::fprintf(stderr, "celldry: warning: %s\n", warning.c_str());
}

std::string hms(double s) {
  if (s < 0 || !std::isfinite(s)) return "?";
  int t = static_cast<int>(s + 0.5);
  return fmt::format("{}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60);
}

void print_progress(const std::string& label, const Progress& p) {
  // a tissue's net force on its cells, one of its steady criteria
  const std::string tissue = p.net_force > 0 ? fmt::format("  net force {:.1e}", p.net_force) : "";
  std::fprintf(stderr, "  [%s] step %lld/%lld  t = %.4g s  %.0f steps/s  at most %s left (step budget)  dV/V %.1e  dR/R %.1e  v_rms %.2e m/s%s\n",
               label.c_str(), static_cast<long long>(p.step), static_cast<long long>(p.max_steps), p.time,
               p.steps_per_s, hms(p.eta_s).c_str(), p.volume_drift, p.radius_drift, p.rms_speed, tissue.c_str());
}

/// The time step, where it comes from, and every stability limit (the run log and `check`).
std::string time_step_line(const Model& m) {
  const auto& L = m.limits;
  const std::string origin = m.relaxation() ? fmt::format("steady.method = relaxation: {:g} x the smallest limit",
                                                          m.p.relaxation_dt_safety)
                                            : "numerics.time_step_s, steady.method = dynamic";
  return fmt::format("time step {:.3g} s ({}); limits: CFL 0.25 h/c0 {:.3g} s (c0 = {:.4g} m/s), viscous {:.3g} s, "
                     "wall spring {:.3g} s, damped contracted wall {:.3g} s (omega_max {:.3g} rad/s, damping rate "
                     "{:.3g} 1/s), wall-fluid {:.3g} s",
                     m.dt, origin, L.cfl, L.sound_speed, L.viscous, L.wall_spring, L.wall_damped, L.omega_max,
                     L.damping_rate_max, L.coupling);
}

void print_derived(const Model& m) {
  for (const auto& c : m.cells)
    fmt::print(stderr,
               "celldry {}: {} at {} resolution: {} fluid + {} wall particles ({} bonds), h0 = {:.4g} um, "
               "r0 = {:.4g} um, fluid spacing {:.4g} um\n",
               version_string(), c.p.cell_name, to_string(m.resolution), c.n_fluid(), c.n_wall(), c.bonds.size(),
               c.h0 * 1e6, c.r0 * 1e6, c.fluid_spacing * 1e6);
  fmt::print(stderr, "  {}\n", time_step_line(m));
}

/// "7.31 MB", "24.9 GB"
std::string bytes_text(double b) { return b < 1e9 ? fmt::format("{:.3g} MB", b / 1e6) : fmt::format("{:.3g} GB", b / 1e9); }

/// `check`, first part: what the configuration alone gives (no geometry is built).
void print_size(const Params& p, Resolution res, const SizeEstimate& e) {
  fmt::print("cell {} at {} resolution (celldry {})\n", p.cell_name, to_string(res), version_string());
  fmt::print("  particles: {} fluid + {} wall ({} bonds, {} triangles, {} virtual sites)\n", e.counts.n_fluid,
             e.counts.n_wall, e.n_bonds, e.n_triangles, e.n_virtual_sites);
  const auto available = available_memory_bytes();
  fmt::print("  estimated memory {} per running state (about {:.3g} fluid pairs; a dried run holds 2 states, "
             "series --jobs N 1 + N){}\n",
             bytes_text(e.bytes_per_state), e.fluid_pairs,
             available ? fmt::format("; {} available", bytes_text(*available)) : std::string());
}

/// `check`, second part: the derived quantities of the built model, to stdout.
void print_check(const Model& m) {
  const auto& L = m.limits;
  for (const auto& c : m.cells) {
    fmt::print("  lengths: R0 = {:.4g} um, h0 = {:.4g} um, fluid spacing = {:.4g} um, wall-fluid gap r0 = {:.4g} um, "
               "r_cut = {:.4g} um\n",
               c.R0 * 1e6, c.h0 * 1e6, c.fluid_spacing * 1e6, c.r0 * 1e6, c.rcut * 1e6);
    fmt::print("  masses: fluid particle {:.4g} kg, wall particle {:.4g} kg; f0_rep = {:.4g} N m, f0_att = {:.4g} N m\n",
               c.fluid_mass0, c.wall_mass, c.f0_rep, c.f0_att);
    fmt::print("  limit pressure (12/7) 7^(-1/6) G t0 / R0 = {:.4g} kPa (turgor {:.4g} kPa)\n", limit_pressure(c.p) / 1e3,
               c.p.turgor / 1e3);
  }
  fmt::print("  sound speed c0 = {:.4g} m/s\n", L.sound_speed);
  fmt::print("  {}\n", time_step_line(m));
  fmt::print("  step budget {} steps ({:.3g} s simulated) per state\n", m.p.max_steps,
             static_cast<double>(m.p.max_steps) * m.dt);
  fmt::print("  force kernels: {} instructions (CELLDRY_ISA: auto, baseline, avx2 or avx512; the same results with each)\n",
             isa_name(kernel_isa()));
}

/// Refuses a command whose states cannot fit in memory (unless --no-memory-check).
void require_memory_unless(const OutputOptions& o, const Params& p, Resolution res, int states, const std::string& what) {
  if (!o.no_memory_check) require_memory(estimate_size(p, res), states, what);
}

void log_line(const std::string& s) { fmt::print(stderr, "{}\n", s); }

int cmd_run(const CommonOptions& o, double moisture, std::string out_dir, const std::string& restart) {
  set_threads(o.threads);
  check_moisture(moisture);
  Params p = load_params(o.cell, o.sets);
  check_checkpoint_interval(o.out, p);
  namespace fs = std::filesystem;
  if (!restart.empty()) {
    // --restart FILE: the run's folder is the checkpoint's (fresh/ holds a dried run's fresh state)
    if (!fs::is_regular_file(restart))
      throw InputError(fmt::format("--restart {}: no such checkpoint file; allowed: a checkpoint.ckpt written by "
                                   "'celldry run'", restart));
    const Checkpoint c = read_checkpoint(restart);
    const fs::path folder = fs::absolute(restart).parent_path();
    const fs::path run_dir = folder.filename() == "fresh" ? folder.parent_path() : folder;
    const double x = c.state.cells.front().x_over_x0;
    if (x != moisture && !(folder.filename() == "fresh" && x == 1.0))
      throw InputError(fmt::format("--restart {}: the checkpoint is of X/X0 = {:g}, this run asks --moisture = {:g}; "
                                   "allowed: the same --moisture as the interrupted run",
                                   restart, x, moisture));
    if (o.out.no_resume) throw InputError("--restart and --no-resume contradict each other; allowed: one of them");
    out_dir = run_dir.string();
  }
  require_memory_unless(o.out, p, parse_resolution(o.resolution), run_states_held(moisture), "this run");
  RunJob job;
  job.params = p;
  job.resolution = parse_resolution(o.resolution);
  job.x_over_x0 = moisture;
  job.dir = out_dir;
  job.dump_every = o.out.dump_every;
  job.checkpoint_every = o.out.checkpoint_every;
  job.resume = !o.out.no_resume;
  job.log = log_line;
  job.progress = print_progress;
  job.on_built = print_derived;
  const RunJobResult done = run_job(job);
  const Model& model = done.model;
  const ProcedureResult& r = done.result;
  const nlohmann::json& j = done.summary;
  const std::string& path = done.summary_path;
  const double wall = done.wall_time;
  const auto& t = r.target();
  fmt::print("cell {}  X/X0 = {:g}  steady = {}  ({})\n", model.p.cell_name, moisture, t.outcome.steady ? "yes" : "no",
             t.outcome.stop_reason);
  const CellMeasurements& mm = t.metrics.one_cell();
  fmt::print("  MCE = {:+.3f} %   mean pressure = {:.4g} kPa   radius = {:.4g} um   volume = {:.4g} um^3\n",
             100 * mm.consistency.mce, mm.fluid.mean_pressure / 1e3, mm.wall.mean_radius * 1e6, mm.wall.volume * 1e18);
  fmt::print("  projected: A = {:.5g} um^2  P = {:.5g} um  D = {:.5g} um  roundness = {:.4f}  leaked = {}\n",
             mm.projected.mean.area * 1e12, mm.projected.mean.perimeter * 1e6, mm.projected.mean.diameter * 1e6,
             mm.projected.mean.roundness, mm.leaked_fluid);
  if (r.dried)
    fmt::print("  ratios to fresh: A/A0 = {:.4f}  D/D0 = {:.4f}  P/P0 = {:.4f}  R/R0 = {:.4f}\n", j["area_ratio"].get<double>(),
               j["diameter_ratio"].get<double>(), j["perimeter_ratio"].get<double>(), j["roundness_ratio"].get<double>());
  fmt::print("  wrote {}  ({:.1f} s wall time)\n", path, wall);
  if (!r.fresh.ok() || !t.ok()) {
    const auto& bad = r.fresh.ok() ? t : r.fresh;
    fmt::print(stderr, "error: {}\n", bad.outcome.message);
    return kExitNumericalFailure;
  }
  return kExitOk;
}

SeriesResult series_with_log(const Params& p, Resolution res, const std::vector<double>& xs, const std::string& dir,
                             const OutputOptions& oo, int jobs) {
  check_checkpoint_interval(oo, p);
  require_memory_unless(oo, p, res, series_states_held(jobs), "this series");
  {
    Model model;
    State init;
    initialise(p, res, model, init);
    print_derived(model);
  }
  SeriesResult r = write_series(
      p, res, xs,
      SeriesOutput{dir, log_line, print_progress, {}, oo.dump_every, oo.checkpoint_every, !oo.no_resume, jobs});
  fmt::print("{}: series of {} states in {:.1f} s -> {}/series.csv\n", p.cell_name, r.states.size(), r.wall_time, dir);
  for (const auto& st : r.states)
    fmt::print("  X/X0 = {:<4g} {:<22} MCE {:+.3f} %  D = {:.4g} um\n", st.x_over_x0, st.outcome.stop_reason,
               100 * st.metrics.one_cell().consistency.mce, st.metrics.one_cell().projected.mean.diameter * 1e6);
  return r;
}

int cmd_series(const CommonOptions& o, const std::string& states, int jobs, const std::string& out_dir) {
  set_threads(o.threads);
  const auto xs = parse_states(states);
  Params p = load_params(o.cell, o.sets);
  SeriesResult r = series_with_log(p, parse_resolution(o.resolution), xs, out_dir, o.out, jobs);
  return r.all_ok() ? kExitOk : kExitNumericalFailure;
}

std::vector<std::string> split_list(const std::string& text);

/// --cells NX,NY,NZ as the --set values of tissue.cells_x, _y and _z.
void add_cells_sets(const std::string& cells, std::vector<std::string>& sets) {
  if (cells.empty()) return;
  const std::vector<std::string> parts = split_list(cells);
  const auto bad = [&] {
    return InputError(fmt::format("--cells = '{}' is not allowed; allowed: three whole numbers NX,NY,NZ from 1 to 100, "
                                  "e.g. 2,2,2",
                                  cells));
  };
  if (parts.size() != 3) throw bad();
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (parts[a].empty() || parts[a].find_first_not_of("0123456789") != std::string::npos) throw bad();
    sets.push_back(fmt::format("tissue.cells_{}={}", axes[a], parts[a]));
  }
}

int cmd_tissue(CommonOptions o, const std::string& cells, const std::string& geometry, const std::string& lattice,
               const std::string& states, int jobs, const std::string& out_dir) {
  set_threads(o.threads);
  const auto xs = parse_states(states);
  add_cells_sets(cells, o.sets);
  if (!geometry.empty()) o.sets.push_back("tissue.geometry=" + geometry);
  if (!lattice.empty()) o.sets.push_back("tissue.lattice=" + lattice);
  const Params p = load_params(o.cell, o.sets);
  const Resolution res = parse_resolution(o.resolution);
  check_checkpoint_interval(o.out, p);
  const int n_cells = p.tissue_cells_x * p.tissue_cells_y * p.tissue_cells_z;
  require_memory_unless(o.out, p, res, n_cells * series_states_held(jobs), fmt::format("this tissue of {} cells", n_cells));
  const SeriesOutput to{out_dir, log_line, print_progress, {}, o.out.dump_every, o.out.checkpoint_every, !o.out.no_resume, jobs};
  const TissueResult r = write_tissue(p, res, xs, to);
  fmt::print("{} tissue of {} cells: series of {} states in {:.1f} s -> {}/tissue.csv\n", p.cell_name, r.n_cells,
             r.series.states.size(), r.series.wall_time, out_dir);
  for (const auto& st : r.series.states) {
    const TissueMeasurements& t = st.metrics.tissue;
    fmt::print("  X/X0 = {:<4g} {:<22} porosity {:.4f}  lamella broken {}/{}  interpenetrating {}\n", st.x_over_x0,
               st.outcome.stop_reason, t.porosity(), t.lamella_broken, t.lamella_bonds, t.interpenetrating);
  }
  return r.series.all_ok() ? kExitOk : kExitNumericalFailure;
}

struct CompressOptions {
  double moisture = 1.0;
  std::string strain, steps, drainage, speed, hold, cells, geometry, lattice, out = "celldry-compress";
  bool unload = false;
};

int cmd_compress(CommonOptions o, const CompressOptions& c) {
  set_threads(o.threads);
  check_moisture(c.moisture);
  // the options are the compression.* keys, given after the --set values so that they win
  if (!c.strain.empty()) o.sets.push_back("compression.strain=" + c.strain);
  if (!c.steps.empty()) o.sets.push_back("compression.steps=" + c.steps);
  // a speed or a hold gives the test a time: timed drainage, unless --drainage says otherwise
  if (!c.drainage.empty()) o.sets.push_back("compression.drainage=" + c.drainage);
  else if (!c.speed.empty() || !c.hold.empty()) o.sets.push_back("compression.drainage=timed");
  if (!c.speed.empty()) o.sets.push_back("compression.speed_m_per_s=" + c.speed);
  if (!c.hold.empty()) o.sets.push_back("compression.hold_s=" + c.hold);
  if (c.unload) o.sets.push_back("compression.unload=true");
  const bool tissue = !c.cells.empty();
  add_cells_sets(c.cells, o.sets);
  if (!c.geometry.empty()) {
    if (!tissue) throw InputError("--geometry needs --cells (a tissue block); allowed: --cells NX,NY,NZ with it");
    o.sets.push_back("tissue.geometry=" + c.geometry);
  }
  if (!c.lattice.empty()) {
    if (!tissue) throw InputError("--lattice needs --cells (a tissue block); allowed: --cells NX,NY,NZ with it");
    o.sets.push_back("tissue.lattice=" + c.lattice);
  }
  const Params p = load_params(o.cell, o.sets);
  const Resolution res = parse_resolution(o.resolution);
  const int n_cells = tissue ? p.tissue_cells_x * p.tissue_cells_y * p.tissue_cells_z : 1;
  require_memory_unless(o.out, p, res, n_cells * 2, tissue ? fmt::format("this tissue of {} cells", n_cells) : "this test");
  Model model;
  State init;
  if (tissue) initialise_tissue(p, res, model, init);
  else initialise(p, res, model, init);
  const CompressionResult r = run_compression(model, init, p, c.moisture, {c.out, log_line, print_progress});
  fmt::print("{} compression test of {} {} cell(s) at X/X0 = {:g}: {} steps in {:.1f} s -> {}/compression.csv\n",
             option_name(r.drainage), r.n_cells, p.cell_name, r.x_over_x0, r.steps.size(), r.wall_time, c.out);
  for (const auto& st : r.steps)
    fmt::print("  {:<7} strain {:.4f}  force {:.4e} N  contact area {:9.2f} um^2  pressure {:8.2f} kPa  F/(P A) - 1 = {:+.4f}  "
               "stretch {:.4f}  {}\n",
               st.phase, st.strain, st.measured.force(), st.measured.area() * 1e12, st.measured.pressure / 1e3,
               st.measured.pressure_area_error(), st.measured.max_stretch, st.outcome.stop_reason);
  fmt::print("  wall-failure indicator: {}\n", wall_failure_text(r, p));
  // F = P A holds for a membrane in tension; say where the wall's compressed bonds push the plates
  // enough to break it (docs/model.md 15)
  const CompressionStep* pushed = nullptr;
  for (const auto& st : r.steps)
    if (st.ok() && (!pushed || st.measured.membrane_compression_share() > pushed->measured.membrane_compression_share()))
      pushed = &st;
  if (pushed && pushed->measured.membrane_compression_share() > 0.05)
    fmt::print("  note: the wall is compressed along the contact line (smallest principal stretch {:.4f} at strain {:.4f}), "
               "and its compressed bonds push the plates by up to {:.1f}% of P A there: F = P A holds only for a wall in "
               "tension (compression.csv: membrane_compression_share, min_stretch; docs/model.md 15)\n",
               pushed->measured.min_stretch, pushed->strain, 100 * pushed->measured.membrane_compression_share());
  return r.all_ok() ? kExitOk : kExitNumericalFailure;
}

/// Runs python/celldry_plot.py on an output folder with Debian's python3 (matplotlib), with `jobs`
/// worker processes (0: the CPUs the process may use).
int cmd_plot(const std::string& dir, const std::string& out, const std::string& formats, int jobs) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir))
    throw InputError(fmt::format("plot: folder '{}' does not exist; allowed: an output folder of run, series, paper, "
                                 "tissue, compress or a study", dir));
  const char* env_script = std::getenv("CELLDRY_PLOT_SCRIPT");
  const std::string script = env_script ? env_script : std::string(CELLDRY_PYTHON_DIR) + "/celldry_plot.py";
  if (!fs::is_regular_file(script))
    throw IoError(fmt::format("plot: the figure script '{}' is missing (set CELLDRY_PLOT_SCRIPT)", script));
  const char* env_python = std::getenv("CELLDRY_PYTHON");
  const std::string python = env_python ? env_python : (fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3");
  std::vector<std::string> args = {python, script, dir, "--formats", formats, "--jobs", std::to_string(jobs)};
  if (!out.empty()) { args.push_back("--out"); args.push_back(out); }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw IoError("plot: cannot start the figure script (fork failed)");
  if (pid == 0) {
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "plot: cannot run '%s' (needs Debian's python3 with python3-matplotlib)\n", argv[0]);
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) throw IoError("plot: the figure script did not finish");
  const int rc = WEXITSTATUS(status);
  if (rc == 0) return kExitOk;
  return rc == 2 ? kExitInputError : kExitIoError;
}

int cmd_paper(const std::string& resolution, const std::vector<std::string>& sets, int threads, int jobs,
              const std::string& states, bool alternatives, bool water_loss, bool tissue, bool compress,
              const OutputOptions& oo, const std::string& out_dir) {
  set_threads(threads);
  PaperOptions opt;
  opt.jobs = jobs > 0 ? jobs : std::min(4, omp_get_max_threads());
  opt.resolution = parse_resolution(resolution);
  opt.sets = sets;
  opt.states = parse_states(states);
  opt.out_dir = out_dir;
  opt.alternatives = alternatives;
  opt.water_loss = water_loss;
  opt.tissue = tissue;
  opt.compress = compress;
  opt.dump_every = oo.dump_every;
  opt.checkpoint_every = oo.checkpoint_every;
  opt.resume = !oo.no_resume;
  for (const auto& row : paper_table3()) {
    const Params p = load_params(row.cell, sets);
    check_checkpoint_interval(oo, p);
    require_memory_unless(oo, p, opt.resolution, paper_states_held(opt.jobs), "the paper run");
  }
  opt.log = log_line;
  opt.progress = print_progress;
  const PaperResult r = run_paper(opt);
  fmt::print("\ncell     X/X0  stop reason             MCE [%]   D/D0\n");
  for (const auto& [cell, sr] : r.cells)
    for (const auto& st : sr.states)
      fmt::print("{:<8} {:<5g} {:<22} {:+8.3f}  {:.4f}\n", cell, st.x_over_x0, st.outcome.stop_reason,
                 100 * st.metrics.one_cell().consistency.mce,
                 st.ok() && sr.fresh.ok() ? st.metrics.one_cell().projected.mean.diameter / sr.fresh.metrics.one_cell().projected.mean.diameter
                                          : std::nan(""));
  fmt::print("wrote {}/table3.csv and {}/report.md ({:.1f} s)\n", out_dir, out_dir, r.wall_time);
  const int plot_rc = cmd_plot(out_dir, "", "png,svg", omp_get_max_threads());  // as many as the run's threads
  if (plot_rc != kExitOk) fmt::print(stderr, "error: the figures were not drawn (celldry plot {} exited {})\n", out_dir, plot_rc);
  if (!r.all_ok) return kExitNumericalFailure;
  return plot_rc;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream is(text);
  while (std::getline(is, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

int cmd_convergence(const CommonOptions& o, const std::string& levels, const std::string& states, int jobs,
                    const std::string& out_dir) {
  set_threads(o.threads);
  const Params p = load_params(o.cell, o.sets);
  ConvergenceOptions opt;
  opt.levels = parse_levels(split_list(levels), p);
  opt.states = parse_states(states);
  opt.out_dir = out_dir;
  opt.jobs = jobs;
  opt.resume = !o.out.no_resume;
  opt.log = log_line;
  opt.progress = print_progress;
  for (const int l : opt.levels)
    require_memory_unless(o.out, at_wall_count(p, l), Resolution::Paper, series_states_held(jobs),
                          fmt::format("the level of {} wall particles", l));
  const ConvergenceResult r = run_convergence(p, opt);
  fmt::print("{}: convergence over {} levels in {:.1f} s -> {}/convergence.csv, richardson.csv\n", p.cell_name,
             r.levels.size(), r.wall_time, out_dir);
  fmt::print("  n_wall  n_fluid  X/X0  steady  D/D0      V/V0      MCE [%]\n");
  for (const auto& l : r.levels)
    for (std::size_t k = 0; k < l.series.states.size(); ++k)
      fmt::print("  {:<7} {:<8} {:<5g} {:<7} {:.5f}  {:.5f}  {:+.3f}\n", l.n_wall, l.n_fluid, l.series.states[k].x_over_x0,
                 l.series.states[k].ok() ? "yes" : "no", quantity_at(l.series, k, Quantity::diameter_ratio),
                 quantity_at(l.series, k, Quantity::volume_ratio), 100 * quantity_at(l.series, k, Quantity::mce));
  return r.all_ok() ? kExitOk : kExitNumericalFailure;
}

int cmd_sensitivity(const CommonOptions& o, const std::string& keys, double step, const std::string& states, int jobs,
                    const std::string& out_dir) {
  set_threads(o.threads);
  const Params p = load_params(o.cell, o.sets);
  SensitivityOptions opt;
  opt.resolution = parse_resolution(o.resolution);
  opt.keys = split_list(keys);
  opt.step = step;
  opt.states = parse_states(states);
  opt.out_dir = out_dir;
  opt.jobs = jobs > 0 ? jobs : omp_get_max_threads();
  opt.log = log_line;
  opt.progress = print_progress;
  // opt.jobs series at once, each holding its fresh state and one dried state
  require_memory_unless(o.out, p, opt.resolution, opt.jobs * series_states_held(1), "the sensitivity's series");
  const SensitivityResult r = run_sensitivity(p, opt);
  fmt::print("{}: sensitivity of {} keys ({} series run) in {:.1f} s -> {}/sensitivity.csv\n", p.cell_name,
             r.entries.size(), r.series_run, r.wall_time, out_dir);
  fmt::print("  elasticity: relative change of the ratio per relative change of the key\n");
  fmt::print("  {:<36} {:<6} {:>12} {:>12}\n", "key", "X/X0", "D/D0", "V/V0");
  bool ok = r.base_ok;
  for (const auto& e : r.entries) {
    ok = ok && e.ok;
    for (std::size_t i = 0; i + 1 < e.at.size(); i += 2)
      fmt::print("  {:<36} {:<6g} {:>+12.4f} {:>+12.4f}{}\n", e.key, e.at[i].x_over_x0, e.at[i].elasticity,
                 e.at[i + 1].elasticity, e.ok ? "" : "  (a state failed)");
  }
  return ok ? kExitOk : kExitNumericalFailure;
}

int cmd_calibrate(const CommonOptions& o, const std::string& data_path, const std::string& fit,
                  const std::vector<std::string>& bounds, const std::string& name, int max_iterations, int jobs,
                  const std::string& out_dir) {
  set_threads(o.threads);
  const Params p = load_params(o.cell, o.sets);
  const CalibrationData data = read_calibration_data(data_path);
  CalibrationOptions opt;
  opt.resolution = parse_resolution(o.resolution);
  opt.fit = parse_fit_keys(p, split_list(fit), bounds);
  opt.out_dir = out_dir;
  opt.preset_name = name;
  opt.max_iterations = max_iterations;
  opt.jobs = jobs > 0 ? jobs : omp_get_max_threads();
  opt.log = log_line;
  opt.progress = print_progress;
  // opt.jobs series at once, each holding its fresh state and one dried state
  require_memory_unless(o.out, p, opt.resolution, opt.jobs * series_states_held(1), "the calibration's series");
  const CalibrationResult r = run_calibration(p, data, opt);
  fmt::print("{}: calibrated to {} ({} values) in {:.1f} s: {} iterations, {} evaluations ({} series run), {} ({})\n",
             p.cell_name, data.path, data.values.size(), r.wall_time, r.iterations, r.evaluations, r.series_run,
             r.stop_reason, r.solver_message);
  for (std::size_t i = 0; i < opt.fit.size(); ++i)
    fmt::print("  {} = {:.6g} +- {:.3g}{} (start {:g}, bounds [{:g}, {:g}])\n", opt.fit[i].key, r.best[i], r.sd[i],
               find_spec(opt.fit[i].key)->unit == "-" ? "" : " " + find_spec(opt.fit[i].key)->unit, opt.fit[i].start,
               opt.fit[i].lower, opt.fit[i].upper);
  if (!r.message.empty()) fmt::print("  {}\n", r.message);
  fmt::print("  chi2 = {:.6g} ({} degrees of freedom)\n", r.chi2, r.dof);
  for (std::size_t i = 0; i < data.values.size(); ++i)
    fmt::print("  X/X0 = {:<5g} {:<16} measured {:.4f}  model {:.4f}  residual {:+.4f}\n", data.values[i].x_over_x0,
               quantity_name(data.values[i].quantity), data.values[i].value, r.model[i], r.residuals[i]);
  fmt::print("  wrote {0}/calibration.csv, {0}/calibration.json and the fitted preset {0}/{1}.toml\n", out_dir,
             name.empty() ? p.cell_name + "-fitted" : name);
  if (r.stop_reason != "converged") {
    fmt::print(stderr, "error: the fit did not converge within --max-iterations = {} (its files record the last "
                       "iterate, stop_reason {} in calibration.json)\n", max_iterations, r.stop_reason);
    return kExitNumericalFailure;
  }
  return kExitOk;
}

int cmd_check(const CommonOptions& o) {
  const Params p = load_params(o.cell, o.sets);
  const Resolution res = parse_resolution(o.resolution);
  const SizeEstimate size = estimate_size(p, res);
  print_size(p, res, size);
  // the derived quantities need the geometry (the wall's stability limits come from its mesh);
  // a system that cannot be held in memory is not built
  const auto available = available_memory_bytes();
  if (available && size.bytes_per_state > *available) {
    fmt::print("  not built: one running state needs {} and this machine has {} available, so 'run' refuses it "
               "(--no-memory-check overrides); the time-step limits need the built wall and are not checked\n",
               bytes_text(size.bytes_per_state), bytes_text(*available));
    fmt::print("{}: valid, but too large for this machine\n", o.cell);
    return kExitOk;
  }
  Model model;
  State init;
  initialise(p, res, model, init);
  print_check(model);
  fmt::print("{}: valid\n", o.cell);
  return kExitOk;
}

}  // namespace

/// libgomp reads OMP_WAIT_POLICY once, when it is loaded, before main. Unset, its idle threads
/// spin for a long while between parallel regions (one per step), burning the CPU that another
/// job's threads need: two 2-thread runs side by side on 2 cores took 2-20 times as long as one
/// after the other (docs/performance.md, "Under load"). Where the user has not chosen a policy,
/// the program starts itself again with the passive one; the step is no slower with it.
static void prefer_passive_openmp_waits(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
  execv("/proc/self/exe", argv);  // returns only if it failed: run on with libgomp's default
}

int main(int argc, char** argv) {
  prefer_passive_openmp_waits(argv);
  CLI::App app{"celldry: 3-D SPH-CG simulation of plant cells during drying (Rathnayaka et al., Soft Matter 2018)"};
  app.set_version_flag("--version", version_string());
  app.footer(
      "Environment: OMP_NUM_THREADS (threads, unless --threads); CELLDRY_ISA = auto (default), baseline, avx2 or avx512: "
      "the instruction set of the force kernels (the same results with each; docs/performance.md); OMP_WAIT_POLICY "
      "(default passive: idle threads sleep rather than spin, so that other jobs on the machine keep their CPUs)");
  app.require_subcommand(1);

  CommonOptions run_o;
  double moisture = 1.0;
  std::string out_dir = "celldry-out";
  auto* run = app.add_subcommand("run", "run one dryness state to steady state and write DIR/summary.json");
  add_common(run, run_o);
  run->add_option("--moisture", moisture, "dryness state X/X0 in (0, 1] (default 1: fresh); a dried state runs the fresh state first");
  run->add_option("--out", out_dir, "output folder (default celldry-out)");
  std::string restart;
  run->add_option("--restart", restart,
                  "continue an interrupted run from its checkpoint FILE (DIR/checkpoint.ckpt, or DIR/fresh/checkpoint.ckpt "
                  "during a dried run's fresh state); the output folder is the checkpoint's");

  CommonOptions series_o;
  std::string states = "1,0.9,0.7,0.5,0.3,0.1";
  std::string series_out = "celldry-series";
  auto* series = app.add_subcommand("series", "run the moisture series of one cell: the fresh state, then each dried state from it");
  add_common(series, series_o);
  series->add_option("--states", states, "comma-separated X/X0 values (default 1,0.9,0.7,0.5,0.3,0.1)");
  series->add_option("--out", series_out, "output folder (default celldry-series): series.csv, state_<X>/summary.json");
  // --jobs of series and paper: independent runs side by side (run/concurrent.hpp)
  const std::string jobs_same = "; the results are the same for any value, only the log's order and the wall times change";
  int series_jobs = 1;
  series->add_option("--jobs", series_jobs,
                     "dried states run at once after the fresh state, sharing the OpenMP threads (7 threads, 3 jobs: 3, 2 and 2; default 1: "
                     "one after the other on all threads)" + jobs_same)
      ->check(CLI::Range(1, 4096));

  std::string paper_res = "paper", paper_out = "celldry-paper";
  std::vector<std::string> paper_sets;
  int paper_threads = 0;
  auto* paper = app.add_subcommand("paper", "replicate the paper: the series of all four presets, table3.csv and report.md");
  paper->add_option("--resolution", paper_res, "paper (default) or coarse")->check(CLI::IsMember({"paper", "coarse"}));
  paper->add_option("--out", paper_out, "output folder (default celldry-paper)");
  paper->add_option("--set", paper_sets, "override a configuration value for all four cells, key=value; repeatable")
      ->allow_extra_args(false);
  bool paper_faithful = false, paper_consistent_fluid = false;
  paper->add_flag("--paper-faithful", paper_faithful, kPaperFaithfulHelp);
  paper->add_flag("--consistent-fluid", paper_consistent_fluid, consistent_fluid_help());
  paper->add_option("--threads", paper_threads, "OpenMP threads (default: OMP_NUM_THREADS or the CPUs this process may use)")->check(CLI::Range(1, 4096));
  int paper_jobs = 0;
  paper->add_option("--jobs", paper_jobs,
                    "states run at once (of any cell: a cell's dried states start once its fresh state is done; and the alternative "
                    "runs), sharing the OpenMP threads (7 threads, 3 jobs: 3, 2 and 2; default 0: the threads, at most 4)" + jobs_same)
      ->check(CLI::Range(0, 4096));
  std::string paper_states = "1,0.9,0.7,0.5,0.3,0.1";
  paper->add_option("--states", paper_states, "comma-separated X/X0 values (default 1,0.9,0.7,0.5,0.3,0.1); Table 3 needs 0.1");
  OutputOptions paper_oo;
  add_output_options(paper, paper_oo);
  bool no_alternatives = false;
  paper->add_flag("--no-alternatives", no_alternatives,
                  "skip the alternative readings (fresh + X/X0 = 0.1 of every cell at coarse resolution under "
                  "two-sided contraction, scaled dried fluid mass, no mass transfer)");
  bool paper_water_loss = false;
  paper->add_flag("--water-loss", paper_water_loss,
                  "also dry every cell by water loss (procedure.drying = water_loss with the summed density and the mirror "
                  "boundary, at coarse resolution, X/X0 = 1, 0.98, 0.96, 0.95, 0.9, 0.7, 0.5, 0.3, 0.1: "
                  "DIR/water_loss/<cell>/) and report its shapes and turgor beside the paper model's (about 20 minutes "
                  "more on 2 cores; docs/model.md 4.9)");

  bool paper_tissue = false;
  paper->add_flag("--tissue", paper_tissue,
                  "also dry a 2x2x2 tissue block of apple and of potato cells (the tissue.* keys of --set, e.g. "
                  "tissue.geometry=spheres) at coarse resolution through the same states (DIR/tissue/<cell>/) and report "
                  "it beside the single cell (a few minutes more on 2 cores; docs/model.md 14)");

  bool paper_compress = false;
  paper->add_flag("--compress", paper_compress,
                  "also press the apple cell between two plates from X/X0 = 1, 0.5 and 0.1, and a fresh 2x2x2 apple tissue "
                  "block (the compression.* and tissue.* keys of --set; by default undrained, to strain 0.3 in 6 steps), at "
                  "coarse resolution (DIR/compression/<test>/), and report force, pressure and F = P A per step (about a "
                  "minute more on 2 cores; docs/model.md 15)");

  CommonOptions compress_o;
  CompressOptions compress_c;
  auto* compress = app.add_subcommand(
      "compress", "press a cell, or a tissue block (--cells), at X/X0 between two frictionless plates, in displacement steps each "
                  "run to its steady state (the [compression] keys of 'celldry schema'; docs/model.md 15)");
  add_common(compress, compress_o, false);
  compress->add_flag("--no-memory-check", compress_o.out.no_memory_check,
                     "run even when the estimated memory ('celldry check' prints it) exceeds what this machine has available");
  compress->add_option("--moisture", compress_c.moisture, "X/X0 of the state the test starts from (default 1: fresh)");
  compress->add_option("--strain", compress_c.strain, "largest nominal strain, 0 to 0.9 (compression.strain; default 0.3)");
  compress->add_option("--steps", compress_c.steps, "displacement steps to it (compression.steps; default 6)");
  compress->add_option("--drainage", compress_c.drainage,
                       "undrained (default: the cell keeps its water), drained (the turgor stays the state's) or timed "
                       "(the water crosses the wall at compression.permeability_m_per_pa_s over the test's time) "
                       "(compression.drainage)");
  compress->add_option("--speed-m-per-s", compress_c.speed,
                       "close the plates at this speed, the water leaving through the wall meanwhile (compression.speed_m_per_s; "
                       "selects --drainage timed)");
  compress->add_option("--hold-s", compress_c.hold,
                       "then hold the plates still this long, the water leaving the squeezed cell (compression.hold_s; selects "
                       "--drainage timed)");
  compress->add_flag("--unload", compress_c.unload, "then move the plates back in as many steps (compression.unload)");
  compress->add_option("--cells", compress_c.cells, "compress a tissue block of NX,NY,NZ cells instead of one cell");
  compress->add_option("--geometry", compress_c.geometry,
                       "the block's cells with --cells: voronoi (default) or spheres (tissue.geometry)")
      ->check(CLI::IsMember({"spheres", "voronoi"}));
  compress->add_option("--lattice", compress_c.lattice, "the block's lattice with --cells: cubic (default) or hexagonal")
      ->check(CLI::IsMember({"cubic", "hexagonal"}));
  compress->add_option("--out", compress_c.out,
                       "output folder (default celldry-compress): compression.csv, compression.json, step_<k>/final.*");

  CommonOptions tissue_o;
  std::string tissue_states = "1,0.9,0.7,0.5,0.3,0.1", tissue_out = "celldry-tissue", tissue_cells, tissue_geometry,
              tissue_lattice;
  int tissue_jobs = 1;
  auto* tissue = app.add_subcommand(
      "tissue", "run the moisture series of a tissue: a block of cells bonded by the middle lamella, drying together "
                "(the [tissue] keys of 'celldry schema')");
  add_common(tissue, tissue_o);
  tissue->add_option("--cells", tissue_cells, "cells of the block along x, y and z, NX,NY,NZ (tissue.cells_*; default 2,2,2)");
  tissue->add_option("--geometry", tissue_geometry,
                     "voronoi (default): the Voronoi cells of seeds (tissue.seeds), rounded to the porosity "
                     "tissue.porosity; spheres: each cell's sphere on a lattice (--lattice) (tissue.geometry)")
      ->check(CLI::IsMember({"spheres", "voronoi"}));
  tissue->add_option("--lattice", tissue_lattice, "with spheres: cubic (default) or hexagonal close packing (tissue.lattice)")
      ->check(CLI::IsMember({"cubic", "hexagonal"}));
  tissue->add_option("--states", tissue_states, "comma-separated X/X0 values (default 1,0.9,0.7,0.5,0.3,0.1)");
  tissue->add_option("--out", tissue_out,
                     "output folder (default celldry-tissue): tissue.csv, cells.csv, tissue.json, state_<X>/final.*");
  tissue->add_option("--jobs", tissue_jobs, "dried states run at once after the fresh state, sharing the threads" + jobs_same)
      ->check(CLI::Range(1, 4096));

  CommonOptions check_o;
  auto* check = app.add_subcommand("check", "validate a configuration and print the derived quantities without running");
  add_common(check, check_o, false);

  std::string plot_dir, plot_out, plot_formats = "png,svg";
  auto* plot = app.add_subcommand("plot", "draw the figures of an existing output folder (run, series, paper, tissue, "
                                          "compress or a study) without re-running: DIR/figures/*.png and *.svg");
  plot->add_option("dir", plot_dir,
                   "output folder of celldry run, series, paper, tissue, a study, compress, or a folder of compress "
                   "folders (their force-strain curves on one plot)")->required();
  plot->add_option("--out", plot_out, "figure folder (default DIR/figures)");
  plot->add_option("--formats", plot_formats, "comma-separated: png, svg, pdf (default png,svg)");
  int plot_jobs = 0;
  plot->add_option("--jobs", plot_jobs, "worker processes, one series each (default 0: the CPUs this process may use)")
      ->check(CLI::Range(0, 4096));

  CommonOptions conv_o;
  std::string conv_levels = "coarse,paper,2x", conv_states = "1,0.1", conv_out = "celldry-convergence";
  int conv_jobs = 1;
  auto* convergence = app.add_subcommand(
      "convergence", "run the same states at several resolutions and estimate the converged values (Richardson): "
                     "DIR/convergence.csv, DIR/richardson.csv, DIR/level_<n_wall>/");
  add_common(convergence, conv_o, false);
  convergence->remove_option(convergence->get_option("--resolution"));  // the levels set the resolution
  convergence->add_flag("--no-resume", conv_o.out.no_resume,
                        "run every level from scratch even if the output folder holds its finished states");
  convergence->add_option("--levels", conv_levels,
                          "comma-separated wall-particle counts, or coarse (numerics.coarse_n_wall), paper (cell.n_wall), "
                          "2x (twice the paper's linear resolution: 4 cell.n_wall); the fluid count and h are scaled "
                          "as the coarse resolution scales them (default coarse,paper,2x)");
  convergence->add_option("--states", conv_states, "comma-separated X/X0 values (default 1,0.1)");
  convergence->add_option("--jobs", conv_jobs, "dried states of a level run at once (default 1)" + jobs_same)
      ->check(CLI::Range(1, 4096));
  convergence->add_option("--out", conv_out, "output folder (default celldry-convergence)");

  CommonOptions sens_o;
  std::string sens_keys, sens_states = "1,0.1", sens_out = "celldry-sensitivity";
  double sens_step = 0.05;
  int sens_jobs = 0;
  auto* sensitivity = app.add_subcommand(
      "sensitivity", "the relative change of D/D0 and V/V0 per relative change of each parameter (central differences): "
                     "DIR/sensitivity.csv; celldry plot DIR draws the tornado figure");
  add_common(sensitivity, sens_o, false);
  sensitivity->add_option("--keys", sens_keys,
                          "comma-separated real-valued keys (default: the cell's physical parameters that are not 0: wall "
                          "thickness, shear modulus, turgor, compression modulus, bending stiffness, and those of the "
                          "drying law: contraction a, b and stiffness and the permeability, or under water loss the dry "
                          "matter's fraction and density and the hygro-shrinkage)");
  sensitivity->add_option("--step", sens_step, "relative step of each key (default 0.05: each key at 0.95 and 1.05 of its value)");
  sensitivity->add_option("--states", sens_states, "comma-separated X/X0 values (default 1,0.1)");
  sensitivity->add_option("--jobs", sens_jobs,
                          "series run at once (the base and 2 per key), sharing the threads (default 0: the threads)" +
                              jobs_same)
      ->check(CLI::Range(0, 4096));
  sensitivity->add_option("--out", sens_out, "output folder (default celldry-sensitivity); its runs/ keeps every series, "
                                             "so that a second run loads them");

  CommonOptions cal_o;
  std::string cal_data, cal_fit, cal_name, cal_out = "celldry-calibration";
  std::vector<std::string> cal_bounds;
  int cal_iterations = 20, cal_jobs = 0;
  auto* calibrate = app.add_subcommand(
      "calibrate", "fit parameters to measured shape ratios against X/X0 (least squares, Ceres's Levenberg-Marquardt): "
                   "DIR/calibration.csv, "
                   "calibration.json and a fitted preset DIR/<name>.toml");
  add_common(calibrate, cal_o, false);
  calibrate->add_option("--data", cal_data,
                        "CSV file: a column x_over_x0 and any of area_ratio, diameter_ratio, perimeter_ratio, "
                        "roundness_ratio, volume_ratio, each optionally with its standard uncertainty <name>_sd; "
                        "'#' lines are comments")
      ->required();
  calibrate->add_option("--fit", cal_fit, "comma-separated real-valued keys to fit, e.g. cell.contraction_a")->required();
  calibrate->add_option("--bounds", cal_bounds,
                        "key=lower:upper, repeatable (default for each key: half to twice its start value, within its "
                        "allowed range)");
  calibrate->add_option("--name", cal_name, "cell.name of the fitted preset (default <cell>-fitted)");
  calibrate->add_option("--max-iterations", cal_iterations,
                        "most Levenberg-Marquardt iterations, each at most 1 + 2 (fitted keys) series (default 20)")
      ->check(CLI::Range(1, 10000));
  calibrate->add_option("--jobs", cal_jobs,
                        "series run at once: the 1 + 2 x (fitted keys) points of a Jacobian's central differences, "
                        "sharing the threads (default 0: the threads)" + jobs_same)
      ->check(CLI::Range(0, 4096));
  calibrate->add_option("--out", cal_out, "output folder (default celldry-calibration); its runs/ keeps every "
                                          "evaluation's series, so that a second run loads them");

  for (auto* sub : {convergence, sensitivity, calibrate})
    sub->add_flag("--no-memory-check", (sub == convergence ? conv_o : sub == sensitivity ? sens_o : cal_o).out.no_memory_check,
                  "run even when the estimated memory ('celldry check' prints it) exceeds what this machine has available");

  bool schema_json_flag = false;
  auto* schema = app.add_subcommand("schema", "list every configuration key with unit, default, bounds and description");
  schema->add_flag("--json", schema_json_flag, "print as JSON");

  // a first argument that is neither an option nor a command: name it and the commands
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const auto* c : app.get_subcommands([](CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + c->get_name();
      known = known || c->get_name() == argv[1];
    }
    if (!known) {
      std::fprintf(stderr, "celldry: unknown command '%s'; allowed: %s (celldry --help)\n", argv[1], names.c_str());
      return kExitInputError;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitInputError;
  }
  for (auto* o : {&run_o, &series_o, &check_o, &conv_o, &sens_o, &cal_o, &tissue_o, &compress_o}) {
    apply_consistent_fluid(o->consistent_fluid, o->sets);
    apply_paper_faithful(o->paper_faithful, o->sets);
  }
  apply_consistent_fluid(paper_consistent_fluid, paper_sets);
  apply_paper_faithful(paper_faithful, paper_sets);
  try {
    (void)kernel_isa();  // reads and checks CELLDRY_ISA before anything runs or is written
    if (*run) return cmd_run(run_o, moisture, out_dir, restart);
    if (*check) return cmd_check(check_o);
    if (*series) return cmd_series(series_o, states, series_jobs, series_out);
    if (*compress) return cmd_compress(compress_o, compress_c);
    if (*tissue) return cmd_tissue(tissue_o, tissue_cells, tissue_geometry, tissue_lattice, tissue_states, tissue_jobs, tissue_out);
    if (*paper) return cmd_paper(paper_res, paper_sets, paper_threads, paper_jobs, paper_states, !no_alternatives,
                                       paper_water_loss, paper_tissue, paper_compress, paper_oo, paper_out);
    if (*convergence) return cmd_convergence(conv_o, conv_levels, conv_states, conv_jobs, conv_out);
    if (*sensitivity) return cmd_sensitivity(sens_o, sens_keys, sens_step, sens_states, sens_jobs, sens_out);
    if (*calibrate)
      return cmd_calibrate(cal_o, cal_data, cal_fit, cal_bounds, cal_name, cal_iterations, cal_jobs, cal_out);
    if (*plot) return cmd_plot(plot_dir, plot_out, plot_formats, plot_jobs);
    if (*schema) {
      std::cout << (schema_json_flag ? schema_json().dump(2) + "\n" : schema_text());
      return kExitOk;
    }
  } catch (const InputError& e) {
    fmt::print(stderr, "input error: {}\n", e.what());
    return kExitInputError;
  } catch (const IoError& e) {
    fmt::print(stderr, "i/o error: {}\n", e.what());
    return kExitIoError;
  } catch (const NumericalFailure& e) {
    fmt::print(stderr, "numerical failure ({}): {}\n", e.criterion, e.what());
    return kExitNumericalFailure;
  }
  return kExitOk;
}
