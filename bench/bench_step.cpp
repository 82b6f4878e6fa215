// Benchmarks (Google Benchmark): the cost of one full celldry step (all force fields of MODEL
// sections 4-5, mass transfer, integration) for the four presets at the paper's resolution and for
// larger synthetic cells, on 1 and 2 threads; and an SPH-only case shaped like the LAMMPS
// comparison of issue 5 (fluid inside a fixed shell, repulsive wall-fluid force only).
// Counters: particle_steps_per_s (rate), steps_per_s (rate) and the share of each phase.
//   ./build/bench/celldry_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <omp.h>

#include <cmath>
#include <memory>
#include <string>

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

/// The LAMMPS-like workload of issue 5: apple's fluid (SPH, continuity equation, Tait, Morris-type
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
    // velocity Verlet of the fluid; the shell stays where it is
    for (int i = 0; i < s.n_fluid(); ++i) {
      s.vf[i] += w.af[i] * (0.5 * dt);
      s.xf[i] += s.vf[i] * dt;
    }
    compute_forces(m, s, w, sw);
    for (int i = 0; i < s.n_fluid(); ++i) {
      s.vf[i] += w.af[i] * (0.5 * dt);
      s.rho[i] += w.drho[i] * dt;
    }
  }
  const double n = s.n_fluid() + s.n_wall();
  st.counters["particles"] = n;
  st.counters["wall_sites"] = static_cast<double>(w.sites.size());
  st.counters["particle_steps_per_s"] = benchmark::Counter(n * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  const PhaseTimes t = w.times - t0;
  if (t.total() > 0) st.counters["share_sph"] = t.sph / t.total();
}
BENCHMARK(BM_SphOnlyLammpsCase)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
