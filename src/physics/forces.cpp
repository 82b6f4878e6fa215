#include "physics/forces.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <type_traits>

#include <omp.h>

#include "core/isa.hpp"
#include "core/simd.hpp"
#include "core/simd_avx2.hpp"
#include "core/simd_sse2.hpp"
#include "core/simd_avx512.hpp"
#include "core/team_barrier.hpp"
#include "physics/bending.hpp"
#include "physics/cell_contact.hpp"
#include "physics/plates.hpp"
#include "physics/pressure.hpp"
#include "physics/sph_kernel.hpp"
#include "physics/stiff_bond.hpp"
#include "physics/summation_density.hpp"
#include "physics/turgor_traction.hpp"
#include "physics/wall_images.hpp"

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
  bool sph, coupling, transfer, images, tissue;
};

/// A kernel copy's batch code for the mirrors, the summed density's rows or the image forces'
/// rows (force_kernels.inc: wall_planes, summed_density_sums, image_force_sums), which the scalar
/// phases around them call.
using RowSums = void (*)(const Model& m, const State& s, Workspace& w, const Team& team);
void wall_image_forces(const Model& m, const State& s, Workspace& w, const Team& team, RowSums rows);
void tissue_forces(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw, const Team& team);

/// The mirror record (MirrorRecord) of a fluid particle's wall plane. A particle without one gets
/// a plane through the origin, so that the batch kernels' unread lanes compute finite values.
MirrorRecord mirror_record(const law::WallPlane& p) {
  if (!p.found) return {{0, 0, 0, 1, 0, 0, 0, 0}};
  if (p.curvature == 0.0) return {{p.point.x, p.point.y, p.point.z, p.normal.x, p.normal.y, p.normal.z, 0, 1}};
  const Vec3 c = p.centre();
  return {{c.x, c.y, c.z, p.normal.x, p.normal.y, p.normal.z, p.radius(), p.curvature > 0 ? 2.0 : 3.0}};
}

// The force phases (force_kernels.inc), compiled three times: for baseline x86-64, for AVX2 and
// for AVX-512 (the x86-64-v4 subset, 512-bit vectors preferred). The CPU, or CELLDRY_ISA, picks
// one at run time (core/isa.hpp). Each copy includes the SPH pair formulas (sph_pair.inc) and the
// wall mirror's (mirror_pair.inc) in its namespace, so that they are compiled for its target with
// its batches (core/simd.hpp);
// functions the phases call from headers (Vec3, the wall's force laws, the standard library) are
// inlined into each copy and compiled for its target.
// Neither target adds FMA contraction: -ffp-contract=off holds under both pragmas. Each copy
// names its batches, how many SPH rows it runs side by side (a divisor of the lists' 8 lanes for
// double and 16 for single) and how many bonds and triangles its wall loops take at a time; every
// choice gives the same bits.
namespace baseline {
#ifdef CELLDRY_HAVE_SSE2_BATCHES
using Isa = simd::Sse2;
constexpr int kSphLanesDouble = 2, kSphLanesSingle = 4, kWallLanes = 2;
#else
using Isa = simd::Generic;
constexpr int kSphLanesDouble = 1, kSphLanesSingle = 1, kWallLanes = 8;
#endif
#include "physics/sph_pair.inc"
#include "physics/mirror_pair.inc"
#include "physics/force_kernels.inc"
}  // namespace baseline
#if defined(__x86_64__) && defined(__GNUC__)
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
using Isa = simd::Avx2;
constexpr int kSphLanesDouble = 4, kSphLanesSingle = 8, kWallLanes = 4;
#include "physics/sph_pair.inc"
#include "physics/mirror_pair.inc"
#include "physics/force_kernels.inc"
}  // namespace avx2
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw,avx512cd,prefer-vector-width=512")
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd(), which -Wmaybe-uninitialized and
// -Wuninitialized report as a use of an uninitialised value wherever they are inlined (a false
// positive: GCC bug 105593). They are silenced for this copy only: the baseline and AVX2 copies
// compile the same plain code and still report a real one.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
namespace avx512 {
using Isa = simd::Avx512;
constexpr int kSphLanesDouble = 8, kSphLanesSingle = 16, kWallLanes = 8;
#include "physics/sph_pair.inc"
#include "physics/mirror_pair.inc"
#include "physics/force_kernels.inc"
}  // namespace avx512
#pragma GCC diagnostic pop
#pragma GCC pop_options
#define CELLDRY_HAVE_X86_KERNELS 1
#endif

/// The entry points of one kernel copy that the code outside the copies calls.
struct KernelCopy {
  void (*force_phases)(const PhaseArgs&, const Team&);
  RowSums wall_planes, summed_density_sums;
};

/// The kernel copy of the CPU's instruction set, or CELLDRY_ISA's (core/isa.hpp).
const KernelCopy& kernel_copy() {
  static constexpr KernelCopy baseline_copy{baseline::force_phases, baseline::wall_planes, baseline::summed_density_sums};
#ifdef CELLDRY_HAVE_X86_KERNELS
  static constexpr KernelCopy avx2_copy{avx2::force_phases, avx2::wall_planes, avx2::summed_density_sums};
  static constexpr KernelCopy avx512_copy{avx512::force_phases, avx512::wall_planes, avx512::summed_density_sums};
  const KernelIsa isa = kernel_isa();
  return isa == KernelIsa::avx512 ? avx512_copy : isa == KernelIsa::avx2 ? avx2_copy : baseline_copy;
#else
  return baseline_copy;  // kernel_isa() is baseline on other CPUs
#endif
}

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
  for (const auto& c : m.cells) {
    const int first = c.wall.begin, n = c.n_wall(), site0 = c.sites.begin;
#pragma omp for schedule(static) nowait
    for (int q = 0; q < n; ++q) sites[site0 + q] = s.xw[first + q];
    if (m.virtual_sites) {
      const int k0 = c.bonds.begin, nb = c.bonds.size(), mid0 = site0 + n;
#pragma omp for schedule(static) nowait
      for (int q = 0; q < nb; ++q) sites[mid0 + q] = (s.xw[m.top.bonds[k0 + q][0]] + s.xw[m.top.bonds[k0 + q][1]]) * 0.5;
    }
  }
}

void size_sites(const Model& m, std::vector<Vec3>& sites) { sites.resize(static_cast<std::size_t>(m.n_sites())); }

/// What the lists need of every cell now.
void fill_list_cells(const Model& m, const State& s, std::vector<CellTerms>& terms, std::vector<ListCell>& out) {
  out.resize(m.cells.size());
  for (int c = 0; c < m.n_cells(); ++c) terms[c].wall_fluid = wall_fluid_now(m.cells[c], s.cells[c].h);
  for (int c = 0; c < m.n_cells(); ++c)
    out[c] = ListCell{m.cells[c].fluid, m.cells[c].sites, m.cells[c].wall, s.cells[c].h, terms[c].wall_fluid.range()};
}

int sph_lanes(const Model& m) {
  return m.p.sph_precision == SphPrecision::single_precision ? NeighbourLists::kLanesSingle : NeighbourLists::kLanes;
}

/// Every cell's SPH kernel constants (Workspace::sph_double, sph_single) and cubic spline
/// (Workspace::spline) for its h now.
void prepare_sph_constants(const Model& m, const State& s, Workspace& w) {
  const auto fill = [&](auto& out) {
    using T = typename std::decay_t<decltype(out.inv_h)>::value_type;
    for (auto* v : {&out.inv_h, &out.coef, &out.support2, &out.two_mu}) v->clear();
    for (int c = 0; c < m.n_cells(); ++c) {
      const auto dW = law::SplineDerivative<T>::of(s.cells[c].h);
      out.inv_h.push_back(dW.inv_h);
      out.coef.push_back(dW.c);
      out.support2.push_back(dW.support2);
      out.two_mu.push_back(law::splat<T>(2.0 * w.terms[c].viscosity));
    }
  };
  fill(w.sph_double);
  fill(w.sph_single);
  for (auto* v : {&w.spline.h, &w.spline.alpha, &w.spline.alpha_over_h}) v->clear();
  for (int c = 0; c < m.n_cells(); ++c) {
    const auto K = law::CubicSplineAt::of(s.cells[c].h);
    w.spline.h.push_back(K.h);
    w.spline.alpha.push_back(K.alpha);
    w.spline.alpha_over_h.push_back(K.alpha_over_h);
  }
}

/// `sum` plus the slots in which fluid particle i is its pair's second particle, added in list
/// order: the second half of every sum in the slot pattern below.
template <class T>
T add_second_slots(T sum, const NeighbourLists& L, int i, const std::vector<T>& slots) {
  for (int e = L.ff_second_offset[i]; e < L.ff_second_offset[i + 1]; ++e) sum += slots[L.ff_second_pair[e]];
  return sum;
}

/// The summation density of every fluid particle (fluid.density_method = summation) from the
/// fluid-fluid half lists, in the pattern of the SPH sums: each row adds its own share and its
/// pairs' in list order and leaves m_i times j's weight of i in the pair's slot for the second
/// particle j, which then adds its slots in order; so every particle's sum has the same bits for
/// any team size. The weights include the images across each particle's wall plane
/// (law::SummationDensity), found among the wall particles of its fluid-wall list. The planes
/// (`planes`) and the rows' sums (`rows`) are the kernel copy's batch code, with the scalar laws'
/// bits.
void summation_density(const Model& m, const State& s, Workspace& w, const Team& team, RowSums planes, RowSums rows) {
  const auto& L = w.lists;
  const int n = s.n_fluid(), nv = s.n_wall();
  const auto& top = m.top;
#pragma omp for schedule(static) nowait
  for (int v = 0; v < nv; ++v) {
    w.wall_normal[v] = law::vertex_normal(s.xw.data(), top, v);
    w.wall_curvature[v] = law::vertex_curvature(s.xw.data(), top, v, w.wall_normal[v]);
  }
  team.sync();
  planes(m, s, w, team);
  team.sync();
  rows(m, s, w, team);
  team.sync();
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) w.density[i] = add_second_slots(w.density[i], L, i, w.ff_second_density);
  team.sync();
}

/// The pressure forces of the wall's mirror images (coupling.pressure_boundary = mirror,
/// law::MirrorPressure) on every fluid particle, added to its acceleration, and their reactions on
/// the wall particles (Workspace::fimage). Pair (i, j) of a row gives i's force from j's image
/// across i's plane, its reaction going with j, and j's force from i's image across j's plane, its
/// reaction going with i; each particle's own image too. The row adds its own shares in list order
/// and leaves j's in the pair's slot, gathered by j in order, as the summed density does; then
/// each wall particle gathers its shares of the particles' reactions, in fluid order. So every sum
/// has the same bits for any team size. The rows are the kernel copy's batch code (`rows`:
/// image_force_sums, force_kernels.inc) with the scalar laws' bits; the rest is plain double code.
void wall_image_forces(const Model& m, const State& s, Workspace& w, const Team& team, RowSums rows) {
  const auto& L = w.lists;
  const int n = s.n_fluid();
  const double* const weight = w.fk_weight.data();  // per fluid-wall pair, 0 beyond 2h
  // P_i / rho_i^2, as the SPH pair force uses it (divided by gamma_i when renormalised)
  const bool renormalised = m.p.renormalised_gradient;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    const double ai = w.pressure[i] / (w.density[i] * w.density[i]);
    w.image_a[i] = renormalised ? ai / w.gradient_moment[i] : ai;
  }
  team.sync();
  rows(m, s, w, team);
  team.sync();
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    Vec3 force{}, reaction = w.image_reaction[i];
    for (int e = L.ff_second_offset[i]; e < L.ff_second_offset[i + 1]; ++e) {
      const int p = L.ff_second_pair[e];
      force += Vec3{w.image_force_second[0][p], w.image_force_second[1][p], w.image_force_second[2][p]};
      reaction += Vec3{w.image_reaction_second[0][p], w.image_reaction_second[1][p], w.image_reaction_second[2][p]};
    }
    w.af[i] += force / s.mass[i];
    w.image_reaction[i] = reaction;
    double total = 0;  // the weights its mirror was taken with, for the sharing below
    for (int e = L.fk_offset[i]; e < L.fk_offset[i + 1]; ++e) total += weight[e];
    w.fk_total[i] = total;
  }
  team.sync();
  // each particle's reactions shared among the wall particles within 2h of it by the weights its
  // mirror was taken with (law::nearest_wall_plane), so that they move continuously with it; a
  // particle without a mirror has no weights. Each wall particle adds its shares in increasing
  // fluid order (the transposed fluid-wall list), so the sums have the same bits for any team size.
  const int nv = s.n_wall();
#pragma omp for schedule(static) nowait
  for (int v = 0; v < nv; ++v) {
    Vec3 f{};
    for (int e = L.kf_offset[v]; e < L.kf_offset[v + 1]; ++e) {
      const int p = L.kf[e], i = L.fk_row[p];
      if (weight[p] != 0.0) f += w.image_reaction[i] * (weight[p] / w.fk_total[i]);
    }
    w.fimage[v] = f;
  }
  team.sync();
}

/// Every fluid particle's kernel-gradient moment gamma_i (fluid.renormalised_pressure_gradient,
/// law::gradient_moment over its neighbours within 2h, each of volume m_j/rho_j, and under
/// coupling.pressure_boundary = mirror over its own and its neighbours' images across its mirror,
/// their volumes scaled by the images' mass factors), in the pattern of the summed density: the
/// row adds its pairs in list order and leaves the second particle's share in the pair's slot.
void gradient_moments(const Model& m, const State& s, Workspace& w, bool images, const Team& team) {
  const auto& L = w.lists;
  const int n = s.n_fluid(), G = L.lanes;
  const double* const rho = fluid_density(m, s, w);
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    const double h = s.cells[m.fluid_cell[i]].h, support2 = 4.0 * h * h;
    const auto K = law::CubicSplineAt::of(h);
    const int base = L.ff_group_offset[i / G] + i % G, length = L.ff_offset[i + 1] - L.ff_offset[i];
    const double vi = s.mass[i] / rho[i];
    const law::WallPlane* pi = images && w.wall_plane[i].found ? &w.wall_plane[i] : nullptr;
    double sum = 0;
    if (pi) {
      const law::Image own = pi->mirror(s.xf[i]);
      const double r = norm(s.xf[i] - own.x);
      if (r > 0) sum += law::gradient_moment(vi * own.weight, r, K);
    }
    for (int k = 0; k < length; ++k) {
      const int slot = base + k * G, j = L.ff_slot_j[slot];
      const double r2 = norm2(s.xf[i] - s.xf[j]);
      double second = 0;
      if (r2 < support2) {
        const double r = std::sqrt(r2), vj = s.mass[j] / rho[j];
        sum += law::gradient_moment(vj, r, K);
        second = law::gradient_moment(vi, r, K);
        if (pi) {
          const law::Image im = pi->mirror(s.xf[j]);
          sum += law::gradient_moment(vj * im.weight, norm(s.xf[i] - im.x), K);
        }
        if (images && w.wall_plane[j].found) {
          const law::Image im = w.wall_plane[j].mirror(s.xf[i]);
          second += law::gradient_moment(vi * im.weight, norm(s.xf[j] - im.x), K);
        }
      }
      w.ff_second_moment[slot] = second;
    }
    w.gradient_moment[i] = sum;
  }
  team.sync();
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) w.gradient_moment[i] = add_second_slots(w.gradient_moment[i], L, i, w.ff_second_moment);
  team.sync();
}

/// The wall particles the forces between cells can reach now (Workspace::tissue_rows): those
/// with a lamella bond, and those whose own site or one of whose bonds' midpoint sites has
/// contact pairs in the lists. One thread, once per list build.
void find_tissue_rows(const Model& m, Workspace& w) {
  const TissueModel& T = m.tissue;
  const auto& L = w.lists;
  const int nv = static_cast<int>(m.wall_cell.size());
  std::vector<char> reached(static_cast<std::size_t>(nv), 0);
  for (int i = 0; i < nv; ++i) {
    bool r = T.vertex_lamella_offset[i + 1] > T.vertex_lamella_offset[i];
    const auto has_pairs = [&](int site) { return !L.ss_offset.empty() && L.ss_offset[site + 1] > L.ss_offset[site]; };
    r = r || has_pairs(vertex_site(m, i));
    for (int e = T.vertex_midpoint_offset[i]; e < T.vertex_midpoint_offset[i + 1] && !r; ++e) r = has_pairs(T.vertex_midpoint[e]);
    reached[i] = r;
  }
  w.tissue_rows.clear();
  for (int i = 0; i < nv; ++i)
    if (reached[i]) w.tissue_rows.push_back(i);
  std::fill(w.ftissue.begin(), w.ftissue.end(), Vec3{});
  std::fill(w.fcontact_site.begin(), w.fcontact_site.end(), Vec3{});
  w.tissue_rows_at_build = L.builds;
}

/// The forces between the cells of a tissue (Model::tissue), added to the wall forces: each site
/// with contact pairs gathers them (law::WallContact) in list order, then each wall particle they
/// can reach (Workspace::tissue_rows) gathers its own site's force, half of each of its bonds'
/// midpoint sites' (in bond order) and its intact middle-lamella bonds (law::LamellaBond) into
/// Workspace::ftissue and fw. Every sum has a fixed order: the same bits for any team size.
void tissue_forces(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw, const Team& team) {
  const TissueModel& T = m.tissue;
  const auto& L = w.lists;
  const bool contact = sw.contact && T.contact && !L.ss_offset.empty();
  if (contact) {
    const int nrows = static_cast<int>(L.ss_rows.size());
#pragma omp for schedule(static) nowait
    for (int r = 0; r < nrows; ++r) {
      const int k = L.ss_rows[r];
      const int ck = T.site_cell[k];
      Vec3 f{};
      for (int e = L.ss_offset[k]; e < L.ss_offset[k + 1]; ++e) {
        const int j = L.ss[e], cj = T.site_cell[j];
        const law::WallContact pair{0.5 * (T.contact_distance[ck] + T.contact_distance[cj]),
                                    0.5 * (T.contact_stiffness[ck] + T.contact_stiffness[cj])};
        f += pair.force(w.sites[k] - w.sites[j]);
      }
      w.fcontact_site[k] = f;
    }
    team.sync();
  }
  const bool lamella = sw.lamella && !T.lamella.empty();
  const int nrows = static_cast<int>(w.tissue_rows.size());
#pragma omp for schedule(static) nowait
  for (int r = 0; r < nrows; ++r) {
    const int i = w.tissue_rows[r];
    Vec3 f{};
    if (contact) {
      f = w.fcontact_site[vertex_site(m, i)];
      for (int e = T.vertex_midpoint_offset[i]; e < T.vertex_midpoint_offset[i + 1]; ++e)
        f += w.fcontact_site[T.vertex_midpoint[e]] * 0.5;
    }
    if (lamella)
      for (int e = T.vertex_lamella_offset[i]; e < T.vertex_lamella_offset[i + 1]; ++e) {
        const int b = T.vertex_lamella[e];
        if (!s.lamella_intact(b)) continue;
        const int other = T.lamella[b][0] == i ? T.lamella[b][1] : T.lamella[b][0];
        f += law::LamellaBond{T.lamella_l0[b], T.lamella_k[b], T.lamella_thickness}.force(s.xw[i] - s.xw[other]);
      }
    w.ftissue[i] = f;
    w.fw[i] += f;
  }
  team.sync();
}

void ensure_terms(const Model& m, Workspace& w) {
  if (w.terms.size() != m.cells.size()) w.terms = terms_of(m);
}

void rebuild_lists(const Model& m, const State& s, Workspace& w, bool coupling) {
  ensure_terms(m, w);
  fill_list_cells(m, s, w.terms, w.list_cells);
  build_lists(s.xf, s.xw, w.sites, w.list_cells, m.p.neighbour_skin, sph_lanes(m), coupling,
              m.p.density_method == DensityMethod::summation, w.lists, m.tissue.contact ? m.tissue.contact_range : 0.0);
}

}  // namespace

void rebuild_neighbour_lists(const Model& m, const State& at_reference, Workspace& w) {
  w.lists.valid = false;
  if (at_reference.n_fluid() == 0) return;
  update_sites(m, at_reference, w.sites);
  rebuild_lists(m, at_reference, w, true);
}

void update_sites(const Model& m, const State& s, std::vector<Vec3>& sites) {
  size_sites(m, sites);
#pragma omp parallel
  sites_from_wall(m, s, sites);
}

bool compute_forces_in_team(const Model& m, const State& s, Workspace& w, const Team& team,
                            const ForceSwitches& sw, const ImposedPressure& imposed) {
  const int nf = s.n_fluid(), nv = s.n_wall();
  const std::size_t nb = m.top.bonds.size();
  bool any_transfer = false;
  for (const auto& c : m.cells) any_transfer = any_transfer || c.p.mass_transfer;
  const bool sph = sw.sph && nf > 0, coupling = sw.coupling && nf > 0;
  const bool transfer = sw.transfer && any_transfer && nf > 0;
  const bool summation = m.p.density_method == DensityMethod::summation && nf > 0;
  const bool mirror = summation && m.p.pressure_boundary == PressureBoundary::mirror;  // the images exist
  const bool images = mirror && sw.images;  // and their forces act
  const bool tissue = m.tissue.active();
  auto& L = w.lists;
  auto& shared = w.team_shared;
  const bool leader = team.rank == 0;  // sizes the buffers and times the phases
  const auto t0 = Clock::now();

  // 1. the wall sites and the Verlet-list test
  if (leader) {
    ensure_terms(m, w);
    fill_list_cells(m, s, w.terms, w.list_cells);
  }
  if (sph || coupling || summation || tissue) {
    if (leader) {
      size_sites(m, w.sites);
      shared.fluid_moved2 = shared.wall_moved2 = 0.0;
    }
    team.sync();
    const bool comparable = lists_comparable(L, nf, nv);
    sites_from_wall(m, s, w.sites);
    if (comparable) {
      max_norm2_difference(s.xf, L.xf_ref, shared.fluid_moved2);
      max_norm2_difference(s.xw, L.xw_ref, shared.wall_moved2);
    }
    team.sync();
    // every thread reads the same maxima (the leader resets them only in the next call, after
    // the next barrier), so all return here or none
    if (!comparable ||
        lists_expired(L, w.list_cells, std::sqrt(shared.fluid_moved2), std::sqrt(shared.wall_moved2))) {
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
    if (summation) {
      w.density.resize(nf);
      w.wall_plane.resize(nf);
      w.mirror_record.resize(nf);
      w.fk_weight.resize(L.fk.size());
      w.wall_normal.resize(nv);
      w.wall_curvature.resize(nv);
      w.ff_second_density.resize(L.ff_slot_j.size());
    }
    if (m.p.renormalised_gradient) {
      w.gradient_moment.resize(nf);
      w.ff_second_moment.resize(L.ff_slot_j.size());
    }
    if (images) {
      for (auto& c : w.image_force_second) c.resize(L.ff_slot_j.size());
      for (auto& c : w.image_reaction_second) c.resize(L.ff_slot_j.size());
      w.image_a.resize(nf);
      w.fk_total.resize(nf);
      w.image_reaction.resize(nf);
      w.fimage.resize(nv);
    } else {
      w.fimage.clear();
    }
    prepare_sph_constants(m, s, w);
    if (sph && m.p.sph_precision == SphPrecision::single_precision) {
      w.fluid_record_single.resize(nf);
      w.mass_single.resize(nf);
      for (auto& c : w.ff_second_single) c.resize(L.ff_slot_j.size());
    } else if (sph) {
      w.fluid_record.resize(nf);
      for (auto& c : w.ff_second_acc) c.resize(L.ff_slot_j.size());
      w.ff_second_drho.resize(L.ff_slot_j.size());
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
    w.wall_area.resize(m.cells.size());
    w.fw.resize(nv);
    if (tissue && (w.ftissue.size() != static_cast<std::size_t>(nv) || w.tissue_rows_at_build != L.builds)) {
      w.fcontact_site.resize(w.sites.size());
      w.ftissue.resize(nv);
      find_tissue_rows(m, w);
    }
    for (auto& e : w.edge_force) e.resize(4 * nb);
    shared.transfer_rate_max.assign(m.cells.size(), 0.0);
  }
  team.sync();
  const KernelCopy& kernels = kernel_copy();
  if (summation) {  // timed with the SPH phase
    const auto t_sum = Clock::now();
    summation_density(m, s, w, team, kernels.wall_planes, kernels.summed_density_sums);
    if (leader) w.times.sph += seconds_since(t_sum);
  }
  if (m.p.renormalised_gradient && nf > 0) {
    const auto t_moment = Clock::now();
    gradient_moments(m, s, w, mirror, team);
    if (leader) w.times.sph += seconds_since(t_moment);
  }
  const PhaseArgs args{m, s, w, sw, imposed, sph, coupling, transfer, images, tissue};
  kernels.force_phases(args, team);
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
