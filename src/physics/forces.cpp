#include "physics/forces.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

#include <omp.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "core/isa.hpp"
#include "core/team_barrier.hpp"
#include "physics/laws.hpp"

namespace celldry {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// What the force phases read.
struct PhaseArgs {
  const Model& m;
  const State& s;
  Workspace& w;
  const ForceSwitches& sw;
  const ImposedPressure& imposed;
  bool sph, coupling, transfer;
  double gauge_offset;
};

// The force phases (force_kernels.inc), compiled three times: for baseline x86-64, for AVX2 and
// for AVX-512 (the x86-64-v4 subset, 512-bit vectors preferred). The CPU, or CELLDRY_ISA, picks
// one at run time (core/isa.hpp). Functions the phases call from headers (Vec3, the force laws,
// the standard library) are compiled baseline and inlined. Neither target adds FMA contraction:
// -ffp-contract=off holds under both pragmas.
namespace baseline {
#include "physics/force_kernels.inc"
}  // namespace baseline
#if defined(__x86_64__) && defined(__GNUC__)
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
#include "physics/force_kernels.inc"
}  // namespace avx2
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw,avx512cd,prefer-vector-width=512")
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd(), which -Wmaybe-uninitialized
// reports as a use of an uninitialised value wherever they are inlined (a false positive: GCC bug
// 105593). It is silenced for this copy only: the baseline and AVX2 copies compile the same
// plain code and still report a real one.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace avx512 {
#define CELLDRY_KERNEL_AVX512 1  // the .inc's intrinsics paths
#include "physics/force_kernels.inc"
#undef CELLDRY_KERNEL_AVX512
}  // namespace avx512
#pragma GCC diagnostic pop
#pragma GCC pop_options
#define CELLDRY_HAVE_X86_KERNELS 1
#endif

/// Largest squared distance between x and ref, merged into the threads' shared `result` (orphaned).
void max_norm2_difference(const std::vector<Vec3>& x, const std::vector<Vec3>& ref, double& result) {
  const int n = static_cast<int>(x.size());
  double mine = 0;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) mine = std::max(mine, norm2(x[i] - ref[i]));
#pragma omp critical(celldry_max_displacement)
  result = std::max(result, mine);  // a maximum: the same for any thread count and order
}

/// Positions of the wall sites (orphaned loops; `sites` already sized).
void sites_from_wall(const Model& m, const State& s, std::vector<Vec3>& sites) {
  const int nv = s.n_wall();
  const int nb = static_cast<int>(m.top.bonds.size());
#pragma omp for schedule(static) nowait
  for (int i = 0; i < nv; ++i) sites[i] = s.xw[i];
  if (m.virtual_sites) {
#pragma omp for schedule(static) nowait
    for (int k = 0; k < nb; ++k) sites[nv + k] = (s.xw[m.top.bonds[k][0]] + s.xw[m.top.bonds[k][1]]) * 0.5;
  }
}

void size_sites(const Model& m, const State& s, std::vector<Vec3>& sites) {
  sites.resize(static_cast<std::size_t>(s.n_wall()) + (m.virtual_sites ? m.top.bonds.size() : 0));
}

/// Transpose of a CSR list: for each column c, the entries e (positions in idx) with idx[e] == c,
/// in increasing row order.
void transpose(int n_rows, const std::vector<int>& off, const std::vector<int>& idx, int n_cols,
               std::vector<int>& t_off, std::vector<int>& t_entry) {
  t_off.assign(static_cast<std::size_t>(n_cols) + 1, 0);
  for (int v : idx) ++t_off[v + 1];
  for (int c = 0; c < n_cols; ++c) t_off[c + 1] += t_off[c];
  t_entry.resize(idx.size());
  std::vector<int> fill(t_off.begin(), t_off.end() - 1);
  for (int r = 0; r < n_rows; ++r)
    for (int e = off[r]; e < off[r + 1]; ++e) t_entry[fill[idx[e]]++] = e;
}

/// The fluid-fluid pairs' slots (NeighbourLists::ff_group_offset, ff_slot_j), from the rows; the
/// transpose's entries become slots.
void slot_pairs(int nf, NeighbourLists& L) {
  const int G = L.lanes;
  const int ng = (nf + G - 1) / G;
  const auto row_length = [&](int i) { return L.ff_offset[i + 1] - L.ff_offset[i]; };
  L.ff_group_offset.assign(static_cast<std::size_t>(ng) + 1, 0);
  for (int g = 0; g < ng; ++g) {
    int longest = 0;
    for (int i = g * G; i < std::min(nf, (g + 1) * G); ++i) longest = std::max(longest, row_length(i));
    L.ff_group_offset[g + 1] = L.ff_group_offset[g] + G * longest;
  }
  L.ff_slot_j.resize(static_cast<std::size_t>(L.ff_group_offset[ng]));
  std::vector<int> slot_of_entry(L.ff.size());
  for (int g = 0; g < ng; ++g) {
    const int base = L.ff_group_offset[g], longest = (L.ff_group_offset[g + 1] - base) / G;
    for (int lane = 0; lane < G; ++lane) {
      const int i = g * G + lane;
      for (int k = 0; k < longest; ++k) {
        const int slot = base + k * G + lane;
        if (i < nf && k < row_length(i)) {
          L.ff_slot_j[slot] = L.ff[L.ff_offset[i] + k];
          slot_of_entry[L.ff_offset[i] + k] = slot;
        } else {
          L.ff_slot_j[slot] = std::min(i, nf - 1);  // padding
        }
      }
    }
  }
  for (int& e : L.ff_second_pair) e = slot_of_entry[e];
}

/// Builds the Verlet lists from the current positions (opens its own parallel loops).
void rebuild_lists(const Model& m, const State& s, Workspace& w, bool coupling) {
  auto& L = w.lists;
  const int nf = s.n_fluid();
  // the skin is a fraction of h at the last rebuild: a dried cell's h (and its lattice spacing)
  // shrink with the diameter, and a skin fixed to h0 would make it check ever more distant pairs
  const double skin = m.p.neighbour_skin * s.h;
  L.valid = true;
  ++L.builds;
  L.xf_ref = s.xf;
  L.xw_ref = s.xw;
  L.h_ref = s.h;
  // fluid -> fluid
  const double rff = 2.0 * s.h + skin;
  w.fluid_cells.build(s.xf, rff);
  std::vector<std::vector<int>> rows(static_cast<std::size_t>(nf));
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nf; ++i) {
    rows[i].clear();
    w.fluid_cells.for_each_within(s.xf[i], rff, s.xf, [&](int j, const Vec3&, double) { if (j > i) rows[i].push_back(j); });
  }
  auto flatten_rows = [](const std::vector<std::vector<int>>& r, std::vector<int>& off, std::vector<int>& idx) {
    off.assign(r.size() + 1, 0);
    for (std::size_t i = 0; i < r.size(); ++i) off[i + 1] = off[i] + static_cast<int>(r[i].size());
    idx.resize(static_cast<std::size_t>(off.back()));
    for (std::size_t i = 0; i < r.size(); ++i) std::copy(r[i].begin(), r[i].end(), idx.begin() + off[i]);
  };
  flatten_rows(rows, L.ff_offset, L.ff);
  transpose(nf, L.ff_offset, L.ff, nf, L.ff_second_offset, L.ff_second_pair);
  L.lanes = m.p.sph_precision == SphPrecision::single_precision ? NeighbourLists::kLanesSingle : NeighbourLists::kLanes;
  slot_pairs(nf, L);
  // fluid -> site, site -> fluid
  if (coupling) {
    // over the force's range only: the pairs left out contribute exactly zero
    const double rfs = law::WallFluidLJ{m.r0, m.rcut, m.f0_rep, m.f0_att}.range() + skin;
    w.site_cells.build(w.sites, rfs);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nf; ++i) {
      rows[i].clear();
      w.site_cells.for_each_within(s.xf[i], rfs, w.sites, [&](int k, const Vec3&, double) { rows[i].push_back(k); });
    }
    flatten_rows(rows, L.fs_offset, L.fs);
    transpose(nf, L.fs_offset, L.fs, static_cast<int>(w.sites.size()), L.sf_offset, L.sf);
    auto nonempty_rows = [](const std::vector<int>& off, std::vector<int>& out) {
      out.clear();
      for (std::size_t r = 0; r + 1 < off.size(); ++r)
        if (off[r + 1] > off[r]) out.push_back(static_cast<int>(r));
    };
    nonempty_rows(L.fs_offset, L.fs_rows);
    nonempty_rows(L.sf_offset, L.sf_rows);
  }
}

/// Whether a particle may have entered an interaction range since the last rebuild, given the
/// largest fluid and wall displacements since then.
bool lists_expired(const Model& m, const State& s, const NeighbourLists& L, double df, double dw) {
  const double need = std::max(2.0 * std::max(0.0, s.h - L.h_ref) + 2.0 * df, df + dw);
  return need >= m.p.neighbour_skin * L.h_ref;
}

bool lists_comparable(const State& s, const NeighbourLists& L) {
  return L.valid && L.xf_ref.size() == s.xf.size() && L.xw_ref.size() == s.xw.size();
}

}  // namespace

void rebuild_neighbour_lists(const Model& m, const State& at_reference, Workspace& w) {
  w.lists.valid = false;
  if (at_reference.n_fluid() == 0) return;
  update_sites(m, at_reference, w.sites);
  rebuild_lists(m, at_reference, w, true);
}

void update_sites(const Model& m, const State& s, std::vector<Vec3>& sites) {
  size_sites(m, s, sites);
#pragma omp parallel
  sites_from_wall(m, s, sites);
}

bool compute_forces_in_team(const Model& m, const State& s, Workspace& w, const Team& team,
                            const ForceSwitches& sw, const ImposedPressure& imposed) {
  const int nf = s.n_fluid(), nv = s.n_wall();
  const std::size_t nb = m.top.bonds.size();
  const bool sph = sw.sph && nf > 0, coupling = sw.coupling && nf > 0;
  const bool transfer = sw.transfer && m.p.mass_transfer && nf > 0;
  auto& L = w.lists;
  auto& shared = w.team_shared;
  const bool leader = team.rank == 0;  // sizes the buffers and times the phases
  const auto t0 = Clock::now();

  // 1. the wall sites and the Verlet-list test
  if (sph || coupling) {
    if (leader) {
      size_sites(m, s, w.sites);
      shared.fluid_moved2 = shared.wall_moved2 = 0.0;
    }
    team.sync();
    const bool comparable = lists_comparable(s, L);
    sites_from_wall(m, s, w.sites);
    if (comparable) {
      max_norm2_difference(s.xf, L.xf_ref, shared.fluid_moved2);
      max_norm2_difference(s.xw, L.xw_ref, shared.wall_moved2);
    }
    team.sync();
    // every thread reads the same maxima (the leader resets them only in the next call, after
    // the next barrier), so all return here or none
    if (!comparable || lists_expired(m, s, L, std::sqrt(shared.fluid_moved2), std::sqrt(shared.wall_moved2))) {
      if (leader) w.times.neighbours += seconds_since(t0);
      return false;
    }
  }

  // 2. every force and rate (the buffers sized first, by one thread)
  if (leader) {
    w.times.neighbours += seconds_since(t0);
    w.af.resize(nf);
    w.drho.resize(nf);
    w.dmass.resize(nf);
    w.pressure.resize(nf);
    if (sph && m.p.sph_precision == SphPrecision::single_precision) {
      w.fluid_record_single.resize(nf);
      w.mass_single.resize(nf);
      for (auto& c : w.ff_second_single) c.resize(L.ff_slot_j.size());
    } else if (sph) {
      for (auto& c : w.ff_second_acc) c.resize(L.ff_slot_j.size());
      w.ff_second_drho.resize(L.ff_slot_j.size());
      // the scratch of one kernel or the other (kernel_isa() may change between calls)
      if (kernel_isa() == KernelIsa::avx512) {
        w.fluid_record.resize(nf);
      } else {
        w.p_over_rho2.resize(nf);
        w.inv_rho.resize(nf);
        w.ff_pair_scratch.resize(L.ff.size());
      }
    }
    if (coupling) {
      w.fs_pair_force.resize(L.fs.size());
      if (w.fsite.size() != w.sites.size() || w.fsite_zeroed_at_build != L.builds) {
        w.fsite.assign(w.sites.size(), Vec3{});  // wall_fluid writes only the sites with pairs
        w.fsite_zeroed_at_build = L.builds;
      }
    } else {
      w.fsite.clear();
    }
    w.tri_area_vector.resize(m.top.triangles.size());
    w.tri_area.resize(m.top.triangles.size());
    w.fw.resize(nv);
    for (auto& e : w.edge_force) e.resize(4 * nb);
    shared.transfer_rate_max = 0.0;
  }
  team.sync();
  // With the turgor applied as a wall traction, the SPH force uses the gauge pressure P - P_T.
  const double gauge_offset = m.p.turgor_load == TurgorLoad::wall_traction ? s.turgor : 0.0;
  const PhaseArgs args{m, s, w, sw, imposed, sph, coupling, transfer, gauge_offset};
#ifdef CELLDRY_HAVE_X86_KERNELS
  const KernelIsa isa = kernel_isa();
  const auto phases = isa == KernelIsa::avx512 ? avx512::force_phases
                      : isa == KernelIsa::avx2 ? avx2::force_phases
                                               : baseline::force_phases;
#else
  const auto phases = baseline::force_phases;  // kernel_isa() is baseline on other CPUs
#endif
  phases(args, team);
  return true;
}

void rebuild_expired_lists(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw) {
  const auto t0 = Clock::now();
  rebuild_lists(m, s, w, sw.coupling && s.n_fluid() > 0);
  w.times.neighbours += seconds_since(t0);
}

void compute_forces(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw,
                    const ImposedPressure& imposed) {
  for (;;) {
    TeamBarrier barrier;
    bool done = false;
#pragma omp parallel
    {
      const Team team = Team::current(barrier);
      const bool ok = compute_forces_in_team(m, s, w, team, sw, imposed);
      if (team.rank == 0) done = ok;
    }
    if (done) return;
    rebuild_expired_lists(m, s, w, sw);  // then the test passes: nothing has moved since
  }
}

}  // namespace celldry
