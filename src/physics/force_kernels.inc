// The force phases: every force and rate of the model for one state (MODEL sections 4 and 5).
// This file is not compiled on its own: src/physics/forces.cpp includes it once per instruction
// set (core/isa.hpp), inside a namespace of that name: baseline, then under
// `#pragma GCC target("avx2")`, then under an AVX-512 target. It therefore includes no headers; it
// sees those of forces.cpp. All copies give the same result bits (test
// Forces.IdenticalForEveryKernelInstructionSet).

// The phases below are orphaned worksharing loops (`omp for` without `parallel`): force_phases (at
// the end) opens one parallel region and every thread calls each phase in turn, so a step pays for
// one fork/join instead of one per loop. The implicit barrier at the end of each `omp for` orders
// the phases. Buffers are sized before the region (resizing is not thread-safe), and scalars the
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
  auto& C = w.ff_second_acc;
  auto& S = w.ff_pair_scratch;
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
  // 1. r^2 (in S)
  for (int i = row_lo; i < row_hi; ++i) {
    const Vec3 xi = s.xf[i];
    for (int e = L.ff_offset[i]; e < L.ff_offset[i + 1]; ++e) S[e] = norm2(xi - s.xf[L.ff[e]]);
  }
  // 2. F = (dW/dr)/r (in S); 0 beyond the support 2h
  {
    double* __restrict f = S.data();
    const int e_hi = L.ff_offset[row_hi];
    for (int e = L.ff_offset[row_lo]; e < e_hi; ++e) f[e] = dW.over_r(f[e]);
  }
  // 3. the pair values; row i adds up its own pairs (those in which i is first, in list order) as
  // it goes, and keeps mi C and mi S (in S) for the pair's second particle
  for (int i = row_lo; i < row_hi; ++i) {
    const Vec3 xi = s.xf[i];
    const double pi_rho2 = pr2[i];
    const double visc_i = two_mu * inv_rho[i];
    const Vec3 vi = s.vf[i];
    const double mi = s.mass[i];
    Vec3 acc{};
    double drho = 0;
    for (int e = L.ff_offset[i]; e < L.ff_offset[i + 1]; ++e) {
      const int j = L.ff[e];
      const double F = S[e];
      const Vec3 gradW = (xi - s.xf[j]) * F;
      const Vec3 vij = vi - s.vf[j];
      const Vec3 c = vij * (visc_i * inv_rho[j] * F) - gradW * (pi_rho2 + pr2[j]);
      const double sv = dot(vij, gradW);
      const double mj = s.mass[j];
      acc += c * mj;
      drho += sv * mj;
      C[e] = c * mi;
      S[e] = sv * mi;
    }
    w.af[i] = acc;
    w.drho[i] = drho;
  }
#pragma omp barrier
  // then those in which i is second, in list order
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    Vec3 acc = w.af[i];
    double drho = w.drho[i];
    for (int e = L.ff_second_offset[i]; e < L.ff_second_offset[i + 1]; ++e) {
      const int p = L.ff_second_pair[e];
      acc -= C[p];
      drho += S[p];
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
  // arrays of components first, so that the arithmetic (square roots and divisions) runs in
  // `omp simd` loops without indirection, which GCC vectorises. These loops are written in doubles:
  // GCC does not vectorise an `omp simd` loop with Vec3 locals (it keeps a per-lane copy of each in
  // memory). The arrays are left uninitialised; each loop writes the first nk entries it reads.
  const int nv = s.n_wall();
  const bool sites = !w.fsite.empty(), mid_sites = sites && m.virtual_sites;
  constexpr int B = 32;
  const int n_chunks = (nb + B - 1) / B;
  const double kc = contraction ? m.p.contraction_stiffness : 0.0;
#pragma omp for schedule(static)
  for (int chunk = 0; chunk < n_chunks; ++chunk) {
    const int k0 = chunk * B, nk = std::min(B, nb - k0);
    // per bond q of the chunk, hinge (a,b,c),(b,a,d): e1 = b - a, e2 = c - a, g2 = d - b, and
    // vab = va - vb; each as x, y, z rows
    double e1[3][B], e2[3][B], g2[3][B], vab[3][B];
    double target[B];    // contraction target length (unused when kc = 0)
    double hinge_l0[B];  // the hinge's length scale: l0, or 1 for the metric Ln
    for (int q = 0; q < nk; ++q) {
      const auto& hg = top.hinges[k0 + q];
      const Vec3 xa = s.xw[hg[0]], xb = s.xw[hg[1]];
      const Vec3 d1 = xb - xa, d2 = s.xw[hg[2]] - xa, d3 = s.xw[hg[3]] - xb, dv = s.vw[hg[0]] - s.vw[hg[1]];
      e1[0][q] = d1.x, e1[1][q] = d1.y, e1[2][q] = d1.z;
      e2[0][q] = d2.x, e2[1][q] = d2.y, e2[2][q] = d2.z;
      g2[0][q] = d3.x, g2[1][q] = d3.y, g2[2][q] = d3.z;
      vab[0][q] = dv.x, vab[1][q] = dv.y, vab[2][q] = dv.z;
      target[q] = contraction ? s.bond_ref[k0 + q] * s.contraction_factor : 0.0;
      hinge_l0[q] = metric ? 1.0 : top.bond_l0[k0 + q];
    }
    double fb[3][B];        // the bond's force on a (the opposite on b)
    double fh[3][4][B];     // the hinge's forces on a, b, c, d
#pragma omp simd
    for (int q = 0; q < nk; ++q) {
      const int k = k0 + q;
      const double ex = e1[0][q], ey = e1[1][q], ez = e1[2][q];
      const double l = std::sqrt(ex * ex + ey * ey + ez * ez);
      const double il = 1.0 / l;
      const double nx = ex * il, ny = ey * il, nz = ez * il;  // from a to b
      const double tension = law::StiffBond{m.bond_coeff[k], top.bond_l0[k]}.tension(l) +
                             law::Contraction{kc, target[q], one_sided}.tension(l);
      // `axial` is the same for every bond: both forms are computed and one is selected
      const double vx = vab[0][q], vy = vab[1][q], vz = vab[2][q];
      const double vn = -gamma * (vx * nx + vy * ny + vz * nz);
      const double dx = axial ? nx * vn : vx * -gamma, dy = axial ? ny * vn : vy * -gamma,
                   dz = axial ? nz * vn : vz * -gamma;
      fb[0][q] = nx * tension + dx;
      fb[1][q] = ny * tension + dy;
      fb[2][q] = nz * tension + dz;
    }
    if (kb > 0) {
#pragma omp simd
      for (int q = 0; q < nk; ++q)
        law::Hinge::forces_from_components(kb, hinge_l0[q], e1[0][q], e1[1][q], e1[2][q], e2[0][q], e2[1][q],
                                           e2[2][q], g2[0][q], g2[1][q], g2[2][q], &fh[0][0][q], &fh[1][0][q],
                                           &fh[2][0][q], B);
    }
    // per bond, the forces on its hinge's four vertices: the bond's force on a and b, half of
    // its midpoint site's wall-fluid force on each, and the hinge's forces on a, b, c and d
    for (int q = 0; q < nk; ++q) {
      const int k = k0 + q;
      const Vec3 half_mid = mid_sites ? w.fsite[nv + k] * 0.5 : Vec3{};
      const Vec3 bond{fb[0][q], fb[1][q], fb[2][q]};
      Vec3* ef = &w.edge_force[4 * static_cast<std::size_t>(k)];
      if (kb > 0) {
        const auto hinge = [&](int v) { return Vec3{fh[0][v][q], fh[1][v][q], fh[2][v][q]}; };
        ef[0] = bond + half_mid + hinge(0);
        ef[1] = -bond + half_mid + hinge(1);
        ef[2] = hinge(2);
        ef[3] = hinge(3);
      } else {
        ef[0] = bond + half_mid;
        ef[1] = -bond + half_mid;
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
    for (int e = top.vertex_hinge_offset[i]; e < top.vertex_hinge_offset[i + 1]; ++e)
      f += w.edge_force[top.vertex_hinge_slot[e]];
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

/// Every force and rate, in one parallel region.
void force_phases(const PhaseArgs& a) {
  const Model& m = a.m;
  const State& s = a.s;
  Workspace& w = a.w;
  const int nf = s.n_fluid(), nv = s.n_wall();
  double rate_max = 0;      // mass_transfer's maximum, shared by the threads
  auto t0 = Clock::now();   // the phase timer's last reading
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
    fluid_pressure(m, s, w, a.gauge_offset, a.sph);
    if (!a.sph || !a.transfer) {  // the rates no phase below writes
#pragma omp for schedule(static)
      for (int i = 0; i < nf; ++i) {
        if (!a.sph) {
          w.af[i] = Vec3{};
          w.drho[i] = 0.0;
        }
        if (!a.transfer) w.dmass[i] = 0.0;
      }
    }
    if (a.sph) fluid_fluid(m, s, w);
    lap(w.times.sph);
    if (a.coupling) wall_fluid(m, s, w);
    lap(w.times.coupling);
    triangle_area_vectors(m, s, w);
    if (a.sw.wall) {
      wall_internal(m, s, w, a.imposed);
    } else {
#pragma omp for schedule(static)
      for (int i = 0; i < nv; ++i) w.fw[i] = Vec3{};
    }
    lap(w.times.wall);
    if (a.transfer) mass_transfer(m, s, w, a.gauge_offset, rate_max);
    lap(w.times.transfer);
  }
}
