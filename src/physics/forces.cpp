#include "physics/forces.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

#include <omp.h>

#include "physics/laws.hpp"

namespace celldry {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The phases below are orphaned worksharing loops (`omp for` without `parallel`): compute_forces
// opens one parallel region and every thread calls each phase in turn, so a step pays for one
// fork/join instead of one per loop. The implicit barrier at the end of each `omp for` orders the
// phases. Buffers are sized before the region (resizing is not thread-safe), and scalars the
// threads share are passed by reference to variables declared outside it.

/// Pressure (P, or the gauge pressure P - P_T when the turgor acts as a wall traction), and the
/// per-particle factors of the SPH sums, P/rho^2 and 1/rho.
void fluid_pressure(const Model& m, const State& s, Workspace& w, double gauge_offset, bool sph) {
  const int n = s.n_fluid();
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    const double P =
        law::tait_pressure(s.rho[i], m.p.density, m.p.compression_modulus, m.p.eos_exponent, s.turgor) - gauge_offset;
    w.pressure[i] = P;
    if (sph) {
      const double ir = 1.0 / s.rho[i];
      w.inv_rho[i] = ir;
      w.p_over_rho2[i] = P * ir * ir;
    }
  }
}

void fluid_fluid(const Model& m, const State& s, Workspace& w) {
  const int n = s.n_fluid();
  const double two_mu = 2.0 * m.p.viscosity;
  const auto& L = w.lists;
  const auto& pr2 = w.p_over_rho2;
  const auto& inv_rho = w.inv_rho;
  // every pair once (half list): with gradW = rij F and vij = vi - vj,
  //   C = -gradW (Pi/rhoi^2 + Pj/rhoj^2) + vij 2 mu F / (rhoi rhoj),  S = vij . gradW;
  //   dvi/dt += mj C, dvj/dt -= mi C, drhoi/dt += mj S, drhoj/dt += mi S
  const law::CubicSpline::Derivative dW{s.h};
  auto& C = w.ff_pair_acc;
  auto& S = w.ff_pair_drho;
  // each thread takes one block of rows holding an equal share of the pairs (the rows' lengths
  // vary); the pair values do not depend on who computes them
  const int nt = omp_get_num_threads(), t = omp_get_thread_num();
  const auto row_at = [&](int k) {
    const long target = static_cast<long>(L.ff.size()) * k / nt;
    return static_cast<int>(std::lower_bound(L.ff_offset.begin(), L.ff_offset.begin() + n, target) - L.ff_offset.begin());
  };
  const int row_lo = row_at(t), row_hi = t + 1 == nt ? n : row_at(t + 1);
  // three passes over the block's pairs, so that the square root and the division run in a loop
  // without gathers, which the compiler vectorises:
  // 1. separations rij (kept in C) and r^2 (kept in S)
  for (int i = row_lo; i < row_hi; ++i) {
    const Vec3 xi = s.xf[i];
    for (int e = L.ff_offset[i]; e < L.ff_offset[i + 1]; ++e) {
      const Vec3 rij = xi - s.xf[L.ff[e]];
      C[e] = rij;
      S[e] = norm2(rij);
    }
  }
  // 2. F = (dW/dr)/r (in S); 0 beyond the support 2h
  {
    double* __restrict f = S.data();
    const int e_hi = L.ff_offset[row_hi];
    for (int e = L.ff_offset[row_lo]; e < e_hi; ++e) f[e] = dW.over_r(f[e]);
  }
  // 3. the pair values
  for (int i = row_lo; i < row_hi; ++i) {
    const double pi_rho2 = pr2[i];
    const double visc_i = two_mu * inv_rho[i];
    const Vec3 vi = s.vf[i];
    for (int e = L.ff_offset[i]; e < L.ff_offset[i + 1]; ++e) {
      const int j = L.ff[e];
      const double F = S[e];
      const Vec3 gradW = C[e] * F;
      const Vec3 vij = vi - s.vf[j];
      C[e] = vij * (visc_i * inv_rho[j] * F) - gradW * (pi_rho2 + pr2[j]);
      S[e] = dot(vij, gradW);
    }
  }
#pragma omp barrier
  // gather: the pairs in which i is first, then those in which it is second, in list order
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    Vec3 acc{};
    double drho = 0;
    for (int e = L.ff_offset[i]; e < L.ff_offset[i + 1]; ++e) {
      const double mj = s.mass[L.ff[e]];
      acc += C[e] * mj;
      drho += S[e] * mj;
    }
    for (int e = L.ff_second_offset[i]; e < L.ff_second_offset[i + 1]; ++e) {
      const int p = L.ff_second_pair[e];
      const double mk = s.mass[L.ff_second_first[e]];
      acc -= C[p] * mk;
      drho += S[p] * mk;
    }
    w.af[i] = acc;
    w.drho[i] = drho;
  }
}

void wall_fluid(const Model& m, const State& s, Workspace& w) {
  const law::WallFluidLJ lj{m.r0, m.rcut, m.f0_rep, m.f0_att};
  const auto& L = w.lists;
  auto& fp = w.fs_pair_force;
  // on fluid particles: each pair once, kept for the sites; only the particles with pairs
  const int nrows = static_cast<int>(L.fs_rows.size());
#pragma omp for schedule(static)
  for (int r = 0; r < nrows; ++r) {
    const int i = L.fs_rows[r];
    Vec3 f{};
    for (int e = L.fs_offset[i]; e < L.fs_offset[i + 1]; ++e) {
      const Vec3 d = s.xf[i] - w.sites[L.fs[e]];
      fp[e] = d * lj.f_over_r(norm2(d));
      f += fp[e];
    }
    w.af[i] += f / s.mass[i];
  }
  // on sites: the opposite of their pairs' forces, gathered in increasing fluid order; the sites
  // without pairs keep the zero they were given at the list build
  const int nsites = static_cast<int>(L.sf_rows.size());
#pragma omp for schedule(static)
  for (int r = 0; r < nsites; ++r) {
    const int k = L.sf_rows[r];
    Vec3 f{};
    for (int e = L.sf_offset[k]; e < L.sf_offset[k + 1]; ++e) f -= fp[L.sf[e]];
    w.fsite[k] = f;
  }
}

/// Area vector (outward normal times area) of every wall triangle, and their total area.
void triangle_area_vectors(const Model& m, const State& s, Workspace& w) {
  const int nt = static_cast<int>(m.top.triangles.size());
#pragma omp for schedule(static)
  for (int k = 0; k < nt; ++k) {
    const auto& t = m.top.triangles[k];
    w.tri_area_vector[k] = cross(s.xw[t[1]] - s.xw[t[0]], s.xw[t[2]] - s.xw[t[0]]) * 0.5;
    w.tri_area[k] = norm(w.tri_area_vector[k]);
  }
#pragma omp single
  {
    double a = 0;
    for (double x : w.tri_area) a += x;  // serial, in triangle order: the same sum for any thread count
    w.wall_area = a;
  }
}

void wall_internal(const Model& m, const State& s, Workspace& w, const ImposedPressure& imposed) {
  const auto& top = m.top;
  const int nb = static_cast<int>(top.bonds.size());
  const double gamma = m.p.damping;
  const bool axial = m.p.damping_mode == "axial";
  const bool one_sided = m.p.contraction_mode == "one_sided";
  const bool contraction = !s.bond_ref.empty() && s.contraction_factor != 1.0;
  const double kb = m.p.bending_stiffness;
  const bool metric = m.p.bending_length == "metric";
  // per bond k: its tension and damping, and the bending hinge on the same edge (hinges[k] starts
  // with bonds[k], so the hinge's slots 0 and 1 are the bond's ends), in one pass over the bonds.
  // It runs in chunks of B bonds: the chunk's edge vectors and velocities are gathered into small
  // arrays first, so that the arithmetic (square roots and divisions) runs in `omp simd` loops
  // without indirection. With GCC 12 the hinge loop vectorises and the bond loop does not.
  const int nv = s.n_wall();
  const bool sites = !w.fsite.empty(), mid_sites = sites && m.virtual_sites;
  constexpr int B = 32;
  const int n_chunks = (nb + B - 1) / B;
  const double kc = contraction ? m.p.contraction_stiffness : 0.0;
#pragma omp for schedule(static)
  for (int chunk = 0; chunk < n_chunks; ++chunk) {
    const int k0 = chunk * B, nk = std::min(B, nb - k0);
    Vec3 e1[B], e2[B], g2[B], vab[B];  // b - a, c - a, d - b (hinge (a,b,c),(b,a,d)), va - vb
    double target[B];                  // contraction target length (unused when kc = 0)
    double hinge_l0[B];                // the hinge's length scale: l0, or 1 for the metric Ln
    for (int q = 0; q < nk; ++q) {
      const auto& hg = top.hinges[k0 + q];
      const Vec3 xa = s.xw[hg[0]], xb = s.xw[hg[1]];
      e1[q] = xb - xa;
      e2[q] = s.xw[hg[2]] - xa;
      g2[q] = s.xw[hg[3]] - xb;
      vab[q] = s.vw[hg[0]] - s.vw[hg[1]];
      target[q] = contraction ? s.bond_ref[k0 + q] * s.contraction_factor : 0.0;
      hinge_l0[q] = metric ? 1.0 : top.bond_l0[k0 + q];
    }
    Vec3 fb[B], fh[B][4];
    // the damping's form is chosen outside the loop, so that the loop has no branch
    auto bond_pass = [&](auto axial_damping) {
#pragma omp simd
      for (int q = 0; q < nk; ++q) {
        const int k = k0 + q;
        const double l = norm(e1[q]);
        const Vec3 n = e1[q] * (1.0 / l);  // from a to b
        const double tension = law::StiffBond{m.bond_coeff[k], top.bond_l0[k]}.tension(l) +
                               law::Contraction{kc, target[q], one_sided}.tension(l);
        Vec3 damp;
        if constexpr (decltype(axial_damping)::value) damp = n * (-gamma * dot(vab[q], n));
        else damp = vab[q] * (-gamma);
        fb[q] = n * tension + damp;  // on a; the opposite on b
      }
    };
    if (axial) bond_pass(std::true_type{});
    else bond_pass(std::false_type{});
    if (kb > 0) {
#pragma omp simd
      for (int q = 0; q < nk; ++q)
        law::Hinge::forces_from_edges(kb, hinge_l0[q], e1[q], e2[q], g2[q], fh[q]);
    }
    // per bond, the forces on its hinge's four vertices: the bond's force on a and b, half of
    // its midpoint site's wall-fluid force on each, and the hinge's forces on a, b, c and d
    for (int q = 0; q < nk; ++q) {
      const int k = k0 + q;
      const Vec3 half_mid = mid_sites ? w.fsite[nv + k] * 0.5 : Vec3{};
      auto& ef = w.edge_force[k];
      if (kb > 0) {
        ef[0] = fb[q] + half_mid + fh[q][0];
        ef[1] = -fb[q] + half_mid + fh[q][1];
        ef[2] = fh[q][2];
        ef[3] = fh[q][3];
      } else {
        ef[0] = fb[q] + half_mid;
        ef[1] = -fb[q] + half_mid;
        ef[2] = ef[3] = Vec3{};
      }
    }
  }
  // uniform pressure on the triangles: the turgor (wall_traction) and/or an imposed test load;
  // each triangle pushes its vertices with P * (area vector) / 3
  double traction = imposed.active ? imposed.pressure : 0.0;
  if (m.p.turgor_load == "wall_traction" && s.n_fluid() > 0) traction += s.turgor;
  const double third = traction / 3.0;
  // per vertex, in the fixed order of its incidence lists (so the sums do not depend on the thread
  // count): its site's wall-fluid force, its slots in the bonds' edge forces, then its triangles'
  // pressure load
#pragma omp for schedule(static)
  for (int i = 0; i < nv; ++i) {
    Vec3 f = sites ? w.fsite[i] : Vec3{};
    for (int e = top.vertex_hinge_offset[i]; e < top.vertex_hinge_offset[i + 1]; ++e) {
      const int slot = top.vertex_hinge_slot[e];
      f += w.edge_force[slot / 4][slot % 4];
    }
    if (traction != 0.0) {
      Vec3 p{};
      for (int e = top.vertex_tri_offset[i]; e < top.vertex_tri_offset[i + 1]; ++e) p += w.tri_area_vector[top.vertex_tri[e]];
      f += p * third;
    }
    w.fw[i] = f;
  }
}

/// Mass transfer through the wall, dm/dt = -(A_c L_p rho / n_f)(P + Pi); the continuity equation
/// gains (rho/m) dm/dt. `rate_max` is shared by the threads (0 on entry).
void mass_transfer(const Model& m, const State& s, Workspace& w, double gauge_offset, double& rate_max) {
  const int nf = s.n_fluid();
  double lp = m.p.permeability;
  if (s.damped && m.p.relaxation_permeability_factor > 1.0) {
    // The relaxation stage's faster mass transfer, capped where the explicit update of a
    // particle's pressure would lose its margin: P_i relaxes at the rate
    // k_i = (dP/drho) (rho_i / m_i) A_c L_p rho_i / n_f, with dP/drho = n (P - P_T + K) / rho
    // for the Tait law, and k_i dt is kept <= 0.5 (forward Euler is stable below 2).
    const double base = gauge_offset - s.turgor + m.p.compression_modulus;
    double mine = 0;
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nf; ++i) mine = std::max(mine, m.p.eos_exponent * (w.pressure[i] + base) * s.rho[i] / s.mass[i]);
#pragma omp critical(celldry_transfer_rate_max)
    rate_max = std::max(rate_max, mine);  // a maximum: the same for any thread count and order
#pragma omp barrier
    const double k_over_lp = rate_max * (w.wall_area / nf);
    const double cap = k_over_lp > 0 ? 0.5 / (k_over_lp * m.p.permeability * m.dt) : m.p.relaxation_permeability_factor;
    lp *= std::max(1.0, std::min(m.p.relaxation_permeability_factor, cap));
  }
  const double coef = w.wall_area * lp / nf;
#pragma omp for schedule(static)
  for (int i = 0; i < nf; ++i) {
    const double dm = -coef * s.rho[i] * (w.pressure[i] + gauge_offset + s.osmotic);
    w.dmass[i] = dm;
    w.drho[i] += s.rho[i] / s.mass[i] * dm;
  }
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
/// in increasing row order, and their rows.
void transpose(int n_rows, const std::vector<int>& off, const std::vector<int>& idx, int n_cols,
               std::vector<int>& t_off, std::vector<int>& t_entry, std::vector<int>* t_row) {
  t_off.assign(static_cast<std::size_t>(n_cols) + 1, 0);
  for (int v : idx) ++t_off[v + 1];
  for (int c = 0; c < n_cols; ++c) t_off[c + 1] += t_off[c];
  t_entry.resize(idx.size());
  if (t_row) t_row->resize(idx.size());
  std::vector<int> fill(t_off.begin(), t_off.end() - 1);
  for (int r = 0; r < n_rows; ++r)
    for (int e = off[r]; e < off[r + 1]; ++e) {
      const int at = fill[idx[e]]++;
      t_entry[at] = e;
      if (t_row) (*t_row)[at] = r;
    }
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
  transpose(nf, L.ff_offset, L.ff, nf, L.ff_second_offset, L.ff_second_pair, &L.ff_second_first);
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
    transpose(nf, L.fs_offset, L.fs, static_cast<int>(w.sites.size()), L.sf_offset, L.sf, nullptr);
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

void compute_forces(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw,
                    const ImposedPressure& imposed) {
  const int nf = s.n_fluid(), nv = s.n_wall();
  const std::size_t nb = m.top.bonds.size();
  const bool sph = sw.sph && nf > 0, coupling = sw.coupling && nf > 0;
  const bool transfer = sw.transfer && m.p.mass_transfer && nf > 0;
  auto& L = w.lists;

  // 1. wall sites and the Verlet-list test, in one parallel region; a rebuild (rare) opens its own
  auto t0 = Clock::now();
  if (sph || coupling) {
    size_sites(m, s, w.sites);
    const bool comparable = lists_comparable(s, L);
    double df2 = 0, dw2 = 0;
#pragma omp parallel
    {
      sites_from_wall(m, s, w.sites);
      if (comparable) {
        max_norm2_difference(s.xf, L.xf_ref, df2);
        max_norm2_difference(s.xw, L.xw_ref, dw2);
      }
    }
    if (!comparable || lists_expired(m, s, L, std::sqrt(df2), std::sqrt(dw2))) rebuild_lists(m, s, w, coupling);
  }
  w.times.neighbours += seconds_since(t0);

  // 2. every force and rate, in one parallel region (the buffers sized first)
  w.af.resize(nf);
  w.drho.resize(nf);
  w.dmass.resize(nf);
  w.pressure.resize(nf);
  if (sph) {
    w.p_over_rho2.resize(nf);
    w.inv_rho.resize(nf);
    w.ff_pair_acc.resize(L.ff.size());
    w.ff_pair_drho.resize(L.ff.size());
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
  w.edge_force.resize(nb);
  // With the turgor applied as a wall traction, the SPH force uses the gauge pressure P - P_T.
  const double gauge_offset = m.p.turgor_load == "wall_traction" ? s.turgor : 0.0;
  double rate_max = 0;  // shared by the threads (mass_transfer)
  t0 = Clock::now();
#pragma omp parallel
  {
    // thread 0 times the phases, after the barrier that ends each
    const bool timer = omp_get_thread_num() == 0;
    auto lap = [&](double& phase) {
      if (timer) {
        phase += seconds_since(t0);
        t0 = Clock::now();
      }
    };
    fluid_pressure(m, s, w, gauge_offset, sph);
    if (!sph || !transfer) {  // the rates no phase below writes
#pragma omp for schedule(static)
      for (int i = 0; i < nf; ++i) {
        if (!sph) {
          w.af[i] = Vec3{};
          w.drho[i] = 0.0;
        }
        if (!transfer) w.dmass[i] = 0.0;
      }
    }
    if (sph) fluid_fluid(m, s, w);
    lap(w.times.sph);
    if (coupling) wall_fluid(m, s, w);
    lap(w.times.coupling);
    triangle_area_vectors(m, s, w);
    if (sw.wall) {
      wall_internal(m, s, w, imposed);
    } else {
#pragma omp for schedule(static)
      for (int i = 0; i < nv; ++i) w.fw[i] = Vec3{};
    }
    lap(w.times.wall);
    if (transfer) mass_transfer(m, s, w, gauge_offset, rate_max);
    lap(w.times.transfer);
  }
}

}  // namespace celldry
