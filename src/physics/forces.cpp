#include "physics/forces.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "physics/laws.hpp"

namespace celldry {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void fluid_fluid(const Model& m, const State& s, Workspace& w) {
  const int n = s.n_fluid();
  const double h = s.h, support2 = 4.0 * h * h;
  const double two_mu = 2.0 * m.p.viscosity;
  const auto& L = w.lists;
  // per-particle factors, once per step instead of once per pair: P/rho^2 and 1/rho
  auto& pr2 = w.p_over_rho2;
  auto& inv_rho = w.inv_rho;
  pr2.resize(n);
  inv_rho.resize(n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    inv_rho[i] = 1.0 / s.rho[i];
    pr2[i] = w.pressure[i] * inv_rho[i] * inv_rho[i];
  }
  // every pair once (half list): with gradW = rij F and vij = vi - vj,
  //   C = -gradW (Pi/rhoi^2 + Pj/rhoj^2) + vij 2 mu F / (rhoi rhoj),  S = vij . gradW;
  //   dvi/dt += mj C, dvj/dt -= mi C, drhoi/dt += mj S, drhoj/dt += mi S
  const law::CubicSpline::Derivative dW{h};
  auto& C = w.ff_pair_acc;
  auto& S = w.ff_pair_drho;
  C.resize(L.ff.size());
  S.resize(L.ff.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) {
    const double pi_rho2 = pr2[i];
    const double visc_i = two_mu * inv_rho[i];
    const Vec3 xi = s.xf[i], vi = s.vf[i];
    for (int e = L.ff_offset[i]; e < L.ff_offset[i + 1]; ++e) {
      const int j = L.ff[e];
      const Vec3 rij = xi - s.xf[j];
      const double r2 = norm2(rij);
      if (r2 >= support2) {
        C[e] = Vec3{};
        S[e] = 0.0;
        continue;
      }
      const double r = std::sqrt(r2);
      const double F = dW(r) / r;
      const Vec3 gradW = rij * F;
      const Vec3 vij = vi - s.vf[j];
      C[e] = vij * (visc_i * inv_rho[j] * F) - gradW * (pi_rho2 + pr2[j]);
      S[e] = dot(vij, gradW);
    }
  }
  // gather: the pairs in which i is first, then those in which it is second, in list order
#pragma omp parallel for schedule(static)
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
  const int nf = s.n_fluid();
  const int ns = static_cast<int>(w.sites.size());
  const auto& L = w.lists;
  auto& fp = w.fs_pair_force;
  fp.resize(L.fs.size());
  // on fluid particles: each pair once, kept for the sites
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nf; ++i) {
    Vec3 f{};
    for (int e = L.fs_offset[i]; e < L.fs_offset[i + 1]; ++e) {
      const Vec3 r = s.xf[i] - w.sites[L.fs[e]];
      fp[e] = r * lj.f_over_r(norm2(r));
      f += fp[e];
    }
    w.af[i] += f / s.mass[i];
  }
  // on sites: the opposite of their pairs' forces, gathered in increasing fluid order
#pragma omp parallel for schedule(static)
  for (int k = 0; k < ns; ++k) {
    Vec3 f{};
    for (int e = L.sf_offset[k]; e < L.sf_offset[k + 1]; ++e) f -= fp[L.sf[e]];
    w.fsite[k] = f;
  }
}

void wall_internal(const Model& m, const State& s, Workspace& w, const ImposedPressure& imposed) {
  const auto& top = m.top;
  const int nb = static_cast<int>(top.bonds.size());
  const double gamma = m.p.damping;
  const bool axial = m.p.damping_mode == "axial";
  const bool one_sided = m.p.contraction_mode == "one_sided";
  const bool contraction = !s.bond_ref.empty() && s.contraction_factor != 1.0;
#pragma omp parallel for schedule(static)
  for (int k = 0; k < nb; ++k) {
    const int a = top.bonds[k][0], b = top.bonds[k][1];
    const Vec3 d = s.xw[b] - s.xw[a];
    const double l = norm(d);
    const Vec3 n = d / l;  // from a to b
    double T = law::StiffBond{m.bond_coeff[k], top.bond_l0[k]}.tension(l);
    if (contraction)
      T += law::Contraction{m.p.contraction_stiffness, s.bond_ref[k] * s.contraction_factor, one_sided}.tension(l);
    w.bond_tension[k] = T;
    const Vec3 vab = s.vw[a] - s.vw[b];
    const Vec3 damp = axial ? n * (-gamma * dot(vab, n)) : vab * (-gamma);
    w.bond_force[k] = n * T + damp;  // on a; the opposite on b
  }
  const double kb = m.p.bending_stiffness;
  const bool metric = m.p.bending_length == "metric";
  if (kb > 0) {
#pragma omp parallel for schedule(static)
    for (int k = 0; k < nb; ++k) {
      const auto& hg = top.hinges[k];
      law::Hinge{kb, metric ? 1.0 : top.bond_l0[k]}.forces(s.xw[hg[0]], s.xw[hg[1]], s.xw[hg[2]], s.xw[hg[3]],
                                                            w.hinge_force[k].data());
    }
  }
  const int nv = s.n_wall();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nv; ++i) {
    Vec3 f = w.fsite.empty() ? Vec3{} : w.fsite[i];
    for (int e = top.vertex_bond_offset[i]; e < top.vertex_bond_offset[i + 1]; ++e) {
      const int k = top.vertex_bond[e];
      f += (top.bonds[k][0] == i) ? w.bond_force[k] : -w.bond_force[k];
      if (m.virtual_sites && !w.fsite.empty()) f += w.fsite[nv + k] * 0.5;
    }
    if (kb > 0)
      for (int e = top.vertex_hinge_offset[i]; e < top.vertex_hinge_offset[i + 1]; ++e) {
        const int slot = top.vertex_hinge_slot[e];
        f += w.hinge_force[slot / 4][slot % 4];
      }
    w.fw[i] = f;
  }
  // uniform pressure on the triangles: the turgor (wall_traction) and/or an imposed test load;
  // each triangle pushes its vertices with P * (area vector) / 3 (gathered per vertex, in the
  // fixed triangle order, so the sum does not depend on the thread count)
  double traction = imposed.active ? imposed.pressure : 0.0;
  if (m.p.turgor_load == "wall_traction" && s.n_fluid() > 0) traction += s.turgor;
  if (traction != 0.0) {
    const double third = traction / 3.0;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nv; ++i) {
      Vec3 f{};
      for (int e = top.vertex_tri_offset[i]; e < top.vertex_tri_offset[i + 1]; ++e) f += w.tri_area_vector[top.vertex_tri[e]];
      w.fw[i] += f * third;
    }
  }
}

double max_displacement(const std::vector<Vec3>& x, const std::vector<Vec3>& ref) {
  double d2 = 0;
  const int n = static_cast<int>(x.size());
#pragma omp parallel for schedule(static) reduction(max : d2)
  for (int i = 0; i < n; ++i) d2 = std::max(d2, norm2(x[i] - ref[i]));  // a maximum: order-independent
  return std::sqrt(d2);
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

/// Rebuilds the Verlet lists when a particle may have entered an interaction range.
void update_lists(const Model& m, const State& s, Workspace& w, bool coupling) {
  auto& L = w.lists;
  // the skin is a fraction of h at the last rebuild: a dried cell's h (and its lattice spacing)
  // shrink with the diameter, and a skin fixed to h0 would make it check ever more distant pairs
  const int nf = s.n_fluid();
  if (L.valid && L.xf_ref.size() == s.xf.size() && L.xw_ref.size() == s.xw.size()) {
    const double df = max_displacement(s.xf, L.xf_ref), dw = max_displacement(s.xw, L.xw_ref);
    const double need = std::max(2.0 * std::max(0.0, s.h - L.h_ref) + 2.0 * df, df + dw);
    if (need < m.p.neighbour_skin * L.h_ref) return;
  }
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
  }
}

}  // namespace

void rebuild_neighbour_lists(const Model& m, const State& at_reference, Workspace& w) {
  w.lists.valid = false;
  if (at_reference.n_fluid() == 0) return;
  update_sites(m, at_reference, w.sites);
  update_lists(m, at_reference, w, true);
}

namespace {
/// Area vector (outward normal times area) of every wall triangle, and their total area.
double triangle_area_vectors(const Model& m, const State& s, std::vector<Vec3>& av, std::vector<double>& area) {
  const int nt = static_cast<int>(m.top.triangles.size());
  av.resize(nt);
  area.resize(nt);
#pragma omp parallel for schedule(static)
  for (int k = 0; k < nt; ++k) {
    const auto& t = m.top.triangles[k];
    av[k] = cross(s.xw[t[1]] - s.xw[t[0]], s.xw[t[2]] - s.xw[t[0]]) * 0.5;
    area[k] = norm(av[k]);
  }
  double a = 0;
  for (double x : area) a += x;  // serial, in triangle order: the same sum for any thread count
  return a;
}
}  // namespace

void update_sites(const Model& m, const State& s, std::vector<Vec3>& sites) {
  const int nv = s.n_wall();
  const int nb = static_cast<int>(m.top.bonds.size());
  sites.resize(static_cast<std::size_t>(nv + (m.virtual_sites ? nb : 0)));
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nv; ++i) sites[i] = s.xw[i];
  if (m.virtual_sites) {
#pragma omp parallel for schedule(static)
    for (int k = 0; k < nb; ++k) sites[nv + k] = (s.xw[m.top.bonds[k][0]] + s.xw[m.top.bonds[k][1]]) * 0.5;
  }
}

void compute_forces(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw,
                    const ImposedPressure& imposed) {
  const int nf = s.n_fluid(), nv = s.n_wall();
  const std::size_t nb = m.top.bonds.size();
  w.af.assign(nf, Vec3{});
  w.drho.assign(nf, 0.0);
  w.dmass.assign(nf, 0.0);
  w.pressure.resize(nf);
  w.fw.assign(nv, Vec3{});
  w.bond_tension.resize(nb);
  w.bond_force.resize(nb);
  w.hinge_force.resize(nb);

  auto t0 = Clock::now();
  if (nf > 0 && (sw.sph || sw.coupling)) {
    update_sites(m, s, w.sites);
    update_lists(m, s, w, sw.coupling);
  }
  w.times.neighbours += seconds_since(t0);

  t0 = Clock::now();
  // With the turgor applied as a wall traction, the SPH force uses the gauge pressure P - P_T.
  const double gauge_offset = m.p.turgor_load == "wall_traction" ? s.turgor : 0.0;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nf; ++i)
    w.pressure[i] = law::tait_pressure(s.rho[i], m.p.density, m.p.compression_modulus, m.p.eos_exponent, s.turgor) -
                    gauge_offset;
  if (sw.sph && nf > 0) fluid_fluid(m, s, w);
  w.times.sph += seconds_since(t0);

  t0 = Clock::now();
  if (sw.coupling && nf > 0) {
    w.fsite.assign(w.sites.size(), Vec3{});
    wall_fluid(m, s, w);
  } else {
    w.fsite.clear();
  }
  w.times.coupling += seconds_since(t0);

  t0 = Clock::now();
  w.wall_area = triangle_area_vectors(m, s, w.tri_area_vector, w.tri_area);
  if (sw.wall) wall_internal(m, s, w, imposed);
  w.times.wall += seconds_since(t0);

  t0 = Clock::now();
  if (sw.transfer && m.p.mass_transfer && nf > 0) {
    // dm/dt = -(A_c L_p rho / n_f)(P + Pi); continuity gains (rho/m) dm/dt
    double lp = m.p.permeability;
    if (s.damped && m.p.relaxation_permeability_factor > 1.0) {
      // The relaxation stage's faster mass transfer, capped where the explicit update of a
      // particle's pressure would lose its margin: P_i relaxes at the rate
      // k_i = (dP/drho) (rho_i / m_i) A_c L_p rho_i / n_f, with dP/drho = n (P - P_T + K) / rho
      // for the Tait law, and k_i dt is kept <= 0.5 (forward Euler is stable below 2).
      double k_over_lp = 0;
      const double base = gauge_offset - s.turgor + m.p.compression_modulus;
#pragma omp parallel for schedule(static) reduction(max : k_over_lp)
      for (int i = 0; i < nf; ++i)
        k_over_lp = std::max(k_over_lp, m.p.eos_exponent * (w.pressure[i] + base) * s.rho[i] / s.mass[i]);
      k_over_lp *= w.wall_area / nf;
      const double cap = k_over_lp > 0 ? 0.5 / (k_over_lp * m.p.permeability * m.dt) : m.p.relaxation_permeability_factor;
      lp *= std::max(1.0, std::min(m.p.relaxation_permeability_factor, cap));
    }
    const double coef = w.wall_area * lp / nf;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nf; ++i) {
      const double dm = -coef * s.rho[i] * (w.pressure[i] + gauge_offset + s.osmotic);
      w.dmass[i] = dm;
      w.drho[i] += s.rho[i] / s.mass[i] * dm;
    }
  }
  w.times.transfer += seconds_since(t0);
}

}  // namespace celldry
