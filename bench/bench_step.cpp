// Benchmarks (Google Benchmark): the cost of one full celldry step (all force fields of
// docs/model.md sections 4-6, mass transfer, integration) for the four presets at the paper's
// resolution and for larger synthetic cells, on 1 and 2 threads; and an SPH-only case shaped like
// the LAMMPS comparison of docs/performance.md (fluid inside a fixed shell, repulsive wall-fluid
// force only).
// Counters: particle_steps_per_s (rate), steps_per_s (rate) and the share of each phase.
//   ./build/bench/celldry_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "run/setup.hpp"
#include "run/tissue.hpp"
#include "core/cpus.hpp"
#include "core/isa.hpp"
#include "run/summary.hpp"
#include "run/simulation.hpp"

using namespace celldry;

namespace {

const char* kCells[] = {"apple", "potato", "grape", "carrot"};

/// A simulation after `warmup` steps from the initial state (lists built, the fluid moving).
std::unique_ptr<Simulation> prepared(const Params& p, Resolution res, int warmup) {
  Model m;
  State s;
  initialise(p, res, m, s);
  auto sim = std::make_unique<Simulation>(m, s);
  sim->set_moisture(1.0);
  for (int i = 0; i < warmup; ++i) sim->step();
  return sim;
}

void report(benchmark::State& st, const Simulation& sim, const PhaseTimes& t0) {
  const double n = sim.state().n_fluid() + sim.state().n_wall();
  const PhaseTimes t = sim.phase_times() - t0;
  const double total = t.total();
  st.counters["particles"] = n;
  st.counters["fluid_pairs"] = static_cast<double>(sim.workspace().lists.ff.size());  // within 2h + skin
  st.counters["fluid_wall_pairs"] = static_cast<double>(sim.workspace().lists.fk.size());  // the summed density's, within 2h + skin
  st.counters["particle_steps_per_s"] = benchmark::Counter(n * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  if (total > 0) {
    st.counters["share_neighbours"] = t.neighbours / total;
    st.counters["share_sph"] = t.sph / total;
    st.counters["share_wall"] = t.wall / total;
    st.counters["share_coupling"] = t.coupling / total;
    st.counters["share_transfer"] = t.transfer / total;
    st.counters["share_integrate"] = t.integrate / total;
  }
}

void steps(benchmark::State& st, Simulation& sim) {
  const PhaseTimes t0 = sim.phase_times();
  for (auto _ : st) sim.step();
  report(st, sim, t0);
}

/// Full step, one preset at the paper's resolution. Args: cell index, threads.
void BM_StepPreset(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(1)));
  auto sim = prepared(load_params(kCells[st.range(0)]), Resolution::Paper, 2000);
  st.SetLabel(kCells[st.range(0)]);
  steps(st, *sim);
}
BENCHMARK(BM_StepPreset)->ArgsProduct({{0, 1, 2, 3}, {1, 2}})->ArgNames({"cell", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();

/// A tissue of NxNxN apple cells (run/tissue.hpp) at coarse resolution: the cost of a step per
/// particle against the single cell (N = 1), for 1, 8, 27 and 64 cells, spheres on the cubic
/// lattice or the default Voronoi cells, both with their lamella formed at set-up. Args: N,
/// threads, voronoi (0 or 1).
void BM_StepTissue(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  omp_set_num_threads(static_cast<int>(st.range(1)));
  const bool voronoi = st.range(2) != 0;
  const std::string side = std::to_string(n);
  std::vector<std::string> sets = {"tissue.cells_x=" + side, "tissue.cells_y=" + side, "tissue.cells_z=" + side};
  if (!voronoi) sets.insert(sets.end(), {"tissue.geometry=spheres", "tissue.lamella_formed=set_up"});
  Model m;
  State s;
  initialise_tissue(load_params("apple", sets), Resolution::Coarse, m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  for (int i = 0; i < 2000; ++i) sim.step();
  st.SetLabel(fmt::format("{} apple cells, {}, coarse", n * n * n, voronoi ? "Voronoi" : "spheres"));
  steps(st, sim);
}
BENCHMARK(BM_StepTissue)
    ->ArgsProduct({{1, 2, 3, 4}, {1, 2}, {0, 1}})
    ->ArgNames({"side", "threads", "voronoi"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The fresh apple with more threads than the CPUs the process may use: a multiple (arg) of them.
/// The step waits at every barrier for descheduled threads (docs/performance.md, "Under load");
/// compare with BM_StepPreset/cell:0 on as many threads as CPUs.
void BM_StepOversubscribed(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0)) * usable_cpus();
  omp_set_num_threads(threads);
  auto sim = prepared(load_params("apple"), Resolution::Paper, 2000);
  st.SetLabel(fmt::format("apple, {} threads on {} CPUs", threads, usable_cpus()));
  steps(st, *sim);
}
BENCHMARK(BM_StepOversubscribed)->Arg(2)->Arg(4)->ArgName("threads_per_cpu")->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same with the SPH pair forces in single precision (numerics.sph_precision = single).
void BM_StepPresetSingleSph(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(1)));
  auto sim = prepared(load_params(kCells[st.range(0)], {"numerics.sph_precision=single"}), Resolution::Paper, 2000);
  st.SetLabel(kCells[st.range(0)]);
  steps(st, *sim);
}
BENCHMARK(BM_StepPresetSingleSph)
    ->ArgsProduct({{0, 1, 2, 3}, {1, 2}})
    ->ArgNames({"cell", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The same with the consistent fluid (`--consistent-fluid`, consistent_fluid_sets()): the summed
/// density with its wall planes, the mirror boundary's image forces and the gradient moments over
/// the images, on top of BM_StepPreset's step. The packing is done in the set-up, not timed.
void BM_StepPresetConsistentFluid(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(1)));
  auto sim = prepared(load_params(kCells[st.range(0)], consistent_fluid_sets()), Resolution::Paper, 2000);
  st.SetLabel(kCells[st.range(0)]);
  steps(st, *sim);
}
BENCHMARK(BM_StepPresetConsistentFluid)
    ->ArgsProduct({{0, 1, 2, 3}, {1, 2}})
    ->ArgNames({"cell", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// Full step of the apple preset at the paper's resolution in its dried steady state at X/X0 = 0.1
/// (Table 3's state), reached as `celldry run --moisture 0.1` does (the fresh steady state first):
/// the contracted wall presses the fluid against it, and the wall-fluid pairs are about ten times
/// those of the fresh state. Args: threads.
void BM_StepDried(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(0)));
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Paper, m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  if (!sim.run_to_steady().steady) {
    st.SkipWithError("the fresh state did not reach its steady state");
    return;
  }
  sim.record_fresh_reference();
  sim.set_moisture(0.1);
  if (!sim.run_to_steady().steady) {
    st.SkipWithError("the dried state did not reach its steady state");
    return;
  }
  st.SetLabel("apple X/X0=0.1");
  steps(st, sim);
  st.counters["wall_fluid_pairs"] = static_cast<double>(sim.workspace().lists.fs.size());
}
BENCHMARK(BM_StepDried)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

/// Full step of an apple cell scaled to about N particles with the same h, spacing and wall
/// particle area (radius and wall thickness grow by k = (N / 5149)^(1/3)). Args: N, threads.
void BM_StepSynthetic(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(1)));
  const double k = std::cbrt(static_cast<double>(st.range(0)) / 5149.0);
  const auto base = load_params("apple");
  std::vector<std::string> sets = {
      fmt::format("cell.radius_um={}", base.radius * 1e6 * k),
      fmt::format("cell.wall_thickness_um={}", base.wall_thickness * 1e6 * k),
      fmt::format("cell.n_fluid={}", static_cast<long>(std::lround(base.n_fluid * k * k * k))),
      fmt::format("cell.n_wall={}", static_cast<long>(std::lround(base.n_wall * k * k)))};
  auto sim = prepared(load_params("apple", sets), Resolution::Paper, 200);
  steps(st, *sim);
}
BENCHMARK(BM_StepSynthetic)
    ->ArgsProduct({{5000, 50000, 500000}, {1, 2}})
    ->ArgNames({"particles", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(20);

/// The LAMMPS-like workload (docs/performance.md, "Against LAMMPS"): apple's fluid (SPH, continuity equation, Tait, Morris-type
/// viscosity) inside the apple's wall held fixed, with the repulsive wall-fluid force only; no wall
/// forces, no mass transfer. Counted particles: fluid + wall particles (as LAMMPS counts its fluid
/// and shell atoms); celldry's shell also carries one virtual site per bond, which LAMMPS's has
/// not, so this case does about three times LAMMPS's wall-fluid work. Args: threads.
void BM_SphOnlyLammpsCase(benchmark::State& st) {
  omp_set_num_threads(static_cast<int>(st.range(0)));
  Model m;
  State s;
  initialise(load_params("apple", {"fluid.mass_transfer=false"}), Resolution::Paper, m, s);
  Workspace w;
  ForceSwitches sw;
  sw.wall = false;
  sw.transfer = false;
  const double dt = m.p.time_step;
  compute_forces(m, s, w, sw);
  const PhaseTimes t0 = w.times;
  for (auto _ : st) {
    // velocity Verlet of the fluid (in parallel, as LAMMPS's fix sph is on its MPI ranks); the
    // shell stays where it is
    const int nf = s.n_fluid();
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nf; ++i) {
      s.vf[i] += w.af[i] * (0.5 * dt);
      s.xf[i] += s.vf[i] * dt;
    }
    compute_forces(m, s, w, sw);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nf; ++i) {
      s.vf[i] += w.af[i] * (0.5 * dt);
      s.rho[i] += w.drho[i] * dt;
    }
  }
  const double n = s.n_fluid() + s.n_wall();
  st.counters["particles"] = n;
  st.counters["fluid_pairs"] = static_cast<double>(w.lists.ff.size());  // within 2h + skin
  st.counters["wall_sites"] = static_cast<double>(w.sites.size());
  st.counters["particle_steps_per_s"] = benchmark::Counter(n * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  const PhaseTimes t = w.times - t0;
  if (t.total() > 0) st.counters["share_sph"] = t.sph / t.total();
}
BENCHMARK(BM_SphOnlyLammpsCase)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

/// Writes the LAMMPS input of the same workload as BM_SphOnlyLammpsCase: apple's
/// initial fluid (type 1, SPH, sph/taitwater/morris with the continuity equation) inside apple's
/// wall particles (type 2, held fixed), with a purely repulsive WCA lj/cut wall-fluid force whose
/// cut-off is celldry's gap r0. Same h (LAMMPS's cut-off is the kernel support 2h), spacing, sound
/// speed, masses, viscosity, time step and Verlet skin. scripts/lammps_compare.sh runs it.
void write_lammps_case(const std::string& dir, long steps) {
  Model m;
  State s;
  initialise(load_params("apple", {"fluid.mass_transfer=false", "steady.method=dynamic"}), Resolution::Paper, m, s);
  const double pad = 10 * m.cells[0].h0;
  Vec3 lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
  for (const auto* xs : {&s.xf, &s.xw})
    for (const auto& x : *xs) {
      lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
      hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
  std::string data = fmt::format("celldry {} apple initial state for LAMMPS atom_style sph (SI units)\n\n{} atoms\n2 atom types\n\n",
                                 version_string(), s.n_fluid() + s.n_wall());
  data += fmt::format("{:.9e} {:.9e} xlo xhi\n{:.9e} {:.9e} ylo yhi\n{:.9e} {:.9e} zlo zhi\n\nMasses\n\n1 {:.9e}\n2 {:.9e}\n\nAtoms # sph\n\n",
                      lo.x - pad, hi.x + pad, lo.y - pad, hi.y + pad, lo.z - pad, hi.z + pad, s.mass[0], m.cells[0].wall_mass);
  int id = 1;
  for (int i = 0; i < s.n_fluid(); ++i)
    data += fmt::format("{} 1 {:.9e} 0 1 {:.9e} {:.9e} {:.9e}\n", id++, s.rho[i], s.xf[i].x, s.xf[i].y, s.xf[i].z);
  for (int i = 0; i < s.n_wall(); ++i)
    data += fmt::format("{} 2 {:.9e} 0 1 {:.9e} {:.9e} {:.9e}\n", id++, m.p.density, s.xw[i].x, s.xw[i].y, s.xw[i].z);
  // WCA: cut-off 2^(1/6) sigma = r0; epsilon gives a repulsion of the order of celldry's at 0.9 r0
  const double sigma = m.cells[0].r0 / std::pow(2.0, 1.0 / 6.0);
  const double r = 0.9 * m.cells[0].r0, q = m.cells[0].r0 / r;
  const double f_celldry = m.cells[0].f0_rep * (std::pow(q, 8) - std::pow(q, 4)) / r;
  const double sr6 = std::pow(sigma / r, 6);
  const double eps = f_celldry * r / (24.0 * (2.0 * sr6 * sr6 - sr6));
  std::string in = fmt::format(
      "# celldry {}: the LAMMPS side of the comparison (see bench/bench_step.cpp, write_lammps_case)\n"
      "units si\natom_style sph\ndimension 3\nboundary f f f\nnewton on\natom_modify map array\n"
      "read_data data.apple\ngroup fluid type 1\ngroup shell type 2\n"
      "pair_style hybrid sph/taitwater/morris lj/cut {:.9e}\n"
      "pair_coeff 1 1 sph/taitwater/morris {:.9e} {:.9e} {:.9e} {:.9e}\n"
      "pair_coeff 1 2 lj/cut {:.9e} {:.9e} {:.9e}\npair_coeff 2 2 none\n"
      "comm_modify vel yes\nneighbor {:.9e} bin\nneigh_modify every 1 delay 0 check yes\n"
      "fix integrate fluid sph\ntimestep {:.9e}\nthermo 1000\nrun {}\n",
      version_string(), m.cells[0].r0, m.p.density, m.limits.sound_speed, m.p.viscosity, 2.0 * m.cells[0].h0, eps, sigma, m.cells[0].r0,
      m.p.neighbour_skin * m.cells[0].h0, m.p.time_step, steps);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/data.apple") << data;
  std::ofstream(dir + "/in.apple") << in;
  fmt::print("wrote {}/data.apple ({} fluid + {} wall particles) and {}/in.apple ({} steps)\n", dir, s.n_fluid(),
             s.n_wall(), dir, steps);
}

}  // namespace

int main(int argc, char** argv) {
  // --write-lammps-case=DIR [--lammps-steps=N]: write the LAMMPS input instead of benchmarking
  std::string lammps_dir;
  long lammps_steps = 2000;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--write-lammps-case=", 0) == 0) lammps_dir = a.substr(20);
    else if (a.rfind("--lammps-steps=", 0) == 0) lammps_steps = std::stol(a.substr(15));
    else rest.push_back(argv[i]);
  }
  if (!lammps_dir.empty()) {
    write_lammps_case(lammps_dir, lammps_steps);
    return 0;
  }
  int n = static_cast<int>(rest.size());
  benchmark::AddCustomContext("celldry_version", celldry::version_string());
  benchmark::AddCustomContext("kernel_isa", celldry::isa_name(celldry::kernel_isa()));  // CELLDRY_ISA
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
