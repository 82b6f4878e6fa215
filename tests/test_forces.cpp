// Internal forces of an isolated cell: zero net force and torque; Newton's third law in the
// wall-fluid coupling; results identical for 1, 2 and 3 threads and for every instruction set the
// force kernels are compiled for.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cfenv>
#include <cstring>
#include <random>
#include <string>

#include "run/setup.hpp"
#include "test_util.hpp"
#include "core/isa.hpp"
#include "physics/forces.hpp"
#include "run/simulation.hpp"

using namespace celldry;
using celldry::testing::perturb;

namespace {
struct Totals {
  Vec3 force, torque;
  double scale = 0;  // sum of |F| for a relative tolerance
};

Totals totals(const State& s, const Workspace& w) {
  Totals t;
  for (int i = 0; i < s.n_fluid(); ++i) {
    const Vec3 f = w.af[i] * s.mass[i];
    t.force += f;
    t.torque += cross(s.xf[i], f);
    t.scale += norm(f);
  }
  for (int i = 0; i < s.n_wall(); ++i) {
    t.force += w.fw[i];
    t.torque += cross(s.xw[i], w.fw[i]);
    t.scale += norm(w.fw[i]);
  }
  return t;
}

Params with_contraction(Params p) {
  p.contraction_mode = ContractionMode::two_sided;  // every bond active
  return p;
}
}  // namespace

TEST(Forces, IsolatedCellHasZeroNetForce) {
  for (const TurgorLoad load : {TurgorLoad::wall_traction, TurgorLoad::fluid_particles}) {
    Model m;
    State s;
    Params p = load_params("apple");
    p.turgor_load = load;
    p.attraction_ratio = 0.05;  // exercise the attraction branch as well
    initialise(with_contraction(p), Resolution::Coarse, m, s);
    perturb(s, 0.02 * m.cells[0].fluid_spacing, 0.05, 11);
    s.bond_ref = m.top.bond_l0;
    s.cells[0].contraction_factor = 0.9;
    Workspace w;
    compute_forces(m, s, w);
    const Totals t = totals(s, w);
    EXPECT_LT(norm(t.force), 1e-10 * t.scale) << option_name(load);
  }
}

TEST(Forces, IsolatedCellHasZeroNetTorqueAtRest) {
  // The Morris viscous term and the full dashpot act along velocity differences, not along the
  // pair axis; at rest every force is central and the torque must vanish.
  Model m;
  State s;
  Params p = load_params("apple");
  p.attraction_ratio = 0.05;
  initialise(with_contraction(p), Resolution::Coarse, m, s);
  perturb(s, 0.02 * m.cells[0].fluid_spacing, 0.0, 12);
  s.bond_ref = m.top.bond_l0;
  s.cells[0].contraction_factor = 0.9;
  Workspace w;
  compute_forces(m, s, w);
  const Totals t = totals(s, w);
  EXPECT_LT(norm(t.torque), 1e-10 * t.scale * m.cells[0].R0);
}

TEST(Forces, WallFluidCouplingObeysNewtonsThirdLaw) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  perturb(s, 0.05 * m.cells[0].fluid_spacing, 0.0, 13);
  // push the fluid outward so it overlaps the wall's repulsion range
  for (auto& x : s.xf) x *= 1.08;
  Workspace w;
  ForceSwitches only_coupling;
  only_coupling.sph = only_coupling.wall = only_coupling.transfer = false;
  compute_forces(m, s, w, only_coupling);
  Vec3 on_fluid{}, on_sites{};
  for (int i = 0; i < s.n_fluid(); ++i) on_fluid += w.af[i] * s.mass[i];
  for (const auto& f : w.fsite) on_sites += f;
  double scale = 0;
  for (const auto& f : w.fsite) scale += norm(f);
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(norm(on_fluid + on_sites), 1e-10 * scale);
}

TEST(Forces, IdenticalForOneTwoAndThreeThreads) {
  for (const char* precision : {"double", "single"}) {  // numerics.sph_precision
    SCOPED_TRACE(std::string("SPH in ") + precision);
    Model m;
    State s;
    initialise(load_params("apple", {std::string("numerics.sph_precision=") + precision}), Resolution::Coarse, m, s);
    auto run = [&](int threads, bool damped) {
      omp_set_num_threads(threads);
      State start = s;
      start.damped = damped;  // the relaxation stage: velocity damping and the capped faster mass transfer
      Simulation sim(m, start);
      for (int k = 0; k < 300; ++k) sim.step();
      return sim.state();
    };
    const int before = omp_get_max_threads();
    for (const bool damped : {false, true}) {
      SCOPED_TRACE(damped ? "relaxation stage" : "undamped");
      const State a = run(1, damped);
      for (const int threads : {2, 3}) {
        SCOPED_TRACE(threads);
        const State b = run(threads, damped);
        for (int i = 0; i < a.n_fluid(); ++i) {
          EXPECT_EQ(a.xf[i].x, b.xf[i].x);
          EXPECT_EQ(a.xf[i].y, b.xf[i].y);
          EXPECT_EQ(a.xf[i].z, b.xf[i].z);
          EXPECT_EQ(a.vf[i].x, b.vf[i].x);
          EXPECT_EQ(a.rho[i], b.rho[i]);
          EXPECT_EQ(a.mass[i], b.mass[i]);
        }
        for (int i = 0; i < a.n_wall(); ++i) {
          EXPECT_EQ(a.xw[i].x, b.xw[i].x);
          EXPECT_EQ(a.vw[i].z, b.vw[i].z);
        }
      }
    }
    omp_set_num_threads(before);
  }
}

// The force kernels exist as baseline x86-64, AVX2 and AVX-512 code (core/isa.hpp); the CPU
// picks one. All must give the same bits: 300 steps of a perturbed coarse apple, undamped and in the
// relaxation stage (damping, the capped faster mass transfer), on 1 and 2 threads, with the SPH
// pair forces in double and in single precision, and with the consistent fluid (the summed
// density's and the mirror images' batch rows).
TEST(Forces, IdenticalForEveryKernelInstructionSet) {
  const auto isas = supported_isas();
  if (isas.size() < 2) GTEST_SKIP() << "this CPU runs only the baseline kernels (no AVX2)";
  const std::vector<std::pair<std::string, std::vector<std::string>>> variants = {
      {"SPH in double", {"numerics.sph_precision=double"}},
      {"SPH in single", {"numerics.sph_precision=single"}},
      {"the consistent fluid", consistent_fluid_sets()}};
  for (const auto& [name, sets] : variants) {
    SCOPED_TRACE(name);
    Model m;
    State s;
    initialise(load_params("apple", sets), Resolution::Coarse, m, s);
    perturb(s, 0.02 * m.cells[0].fluid_spacing, 1e-4, 7);
    const KernelIsa before_isa = kernel_isa();
    const int before_threads = omp_get_max_threads();
    auto run = [&](KernelIsa isa, int threads, bool damped) {
      set_kernel_isa(isa);
      omp_set_num_threads(threads);
      State start = s;
      start.damped = damped;
      Simulation sim(m, start);
      for (int k = 0; k < 300; ++k) sim.step();
      return sim.state();
    };
    // index of the first entry whose bits differ, or -1
    auto first_difference = [](const auto& a, const auto& b) {
      for (std::size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(a[i])) != 0) return static_cast<long>(i);
      return -1L;
    };
    for (const bool damped : {false, true}) {
      SCOPED_TRACE(damped ? "relaxation stage" : "undamped");
      const State a = run(KernelIsa::baseline, 1, damped);
      for (const KernelIsa isa : isas) {
        for (const int threads : {1, 2}) {
          if (isa == KernelIsa::baseline && threads == 1) continue;
          SCOPED_TRACE(std::string(isa_name(isa)) + ", " + std::to_string(threads) + " threads");
          const State b = run(isa, threads, damped);
          EXPECT_EQ(first_difference(a.xf, b.xf), -1);
          EXPECT_EQ(first_difference(a.vf, b.vf), -1);
          EXPECT_EQ(first_difference(a.rho, b.rho), -1);
          EXPECT_EQ(first_difference(a.mass, b.mass), -1);
          EXPECT_EQ(first_difference(a.xw, b.xw), -1);
          EXPECT_EQ(first_difference(a.vw, b.vw), -1);
        }
      }
    }
    set_kernel_isa(before_isa);
    omp_set_num_threads(before_threads);
  }
}

// No kernel forms an invalid operation (0/0, sqrt of a negative, inf - inf) or a division by zero
// on a healthy state, so that a run with floating-point exceptions trapped (a common way to hunt a
// NaN) does not stop in the kernels. The AVX-512 SPH kernel's padding lanes once computed 0/0,
// masked out. One thread: the flags are per thread, and this one reads the main thread's.
TEST(Forces, NoKernelRaisesAnInvalidOperationOrADivisionByZero) {
  const KernelIsa before_isa = kernel_isa();
  const int before_threads = omp_get_max_threads();
  omp_set_num_threads(1);
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  perturb(s, 0.02 * m.cells[0].fluid_spacing, 1e-4, 7);
  Model single = m;  // numerics.sph_precision = single: its own kernels
  single.p.sph_precision = SphPrecision::single_precision;
  // the consistent fluid: the summed density's and the mirror images' batch rows, whose lanes
  // without a mirror or past a row's end compute values no one reads
  Model consistent;
  State packed;
  initialise(load_params("apple", consistent_fluid_sets()), Resolution::Coarse, consistent, packed);
  perturb(packed, 0.02 * consistent.cells[0].fluid_spacing, 1e-4, 7);
  for (const Model* model : {&m, &single, &consistent})
    for (const KernelIsa isa : supported_isas()) {
      SCOPED_TRACE(std::string(isa_name(isa)) + ", SPH in " + std::string(option_name(model->p.sph_precision)) +
                   (model == &consistent ? ", the consistent fluid" : ""));
      const State& state = model == &consistent ? packed : s;
      set_kernel_isa(isa);
      Workspace w;
      compute_forces(*model, state, w);  // builds the lists (outside the flags' window: std::sort etc.)
      std::feclearexcept(FE_ALL_EXCEPT);
      compute_forces(*model, state, w);
      const int raised = std::fetestexcept(FE_INVALID | FE_DIVBYZERO);
      EXPECT_EQ(raised & FE_INVALID, 0) << "invalid operation";
      EXPECT_EQ(raised & FE_DIVBYZERO, 0) << "division by zero";
    }
  set_kernel_isa(before_isa);
  omp_set_num_threads(before_threads);
}

TEST(Forces, KernelInstructionSetCanBeChosen) {
  const KernelIsa before = kernel_isa();
  set_kernel_isa(KernelIsa::baseline);  // every CPU runs the baseline kernels
  EXPECT_EQ(kernel_isa(), KernelIsa::baseline);
  EXPECT_STREQ(isa_name(KernelIsa::baseline), "baseline");
  EXPECT_STREQ(isa_name(KernelIsa::avx2), "avx2");
  EXPECT_STREQ(isa_name(KernelIsa::avx512), "avx512");
  const auto isas = supported_isas();
  EXPECT_EQ(isas.front(), KernelIsa::baseline);
  // AVX-512 (x86-64-v4) includes AVX2: a CPU with the one has the other
  if (std::find(isas.begin(), isas.end(), KernelIsa::avx512) != isas.end()) {
    EXPECT_NE(std::find(isas.begin(), isas.end(), KernelIsa::avx2), isas.end());
  }
  set_kernel_isa(before);
}
