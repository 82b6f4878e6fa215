// The force phases: every force and rate of the model for one state (docs/model.md), as loops
// over the particles, pairs, bonds and triangles of every cell that call the terms' evaluators
// (physics/*.hpp).
//
// This file is not compiled on its own: physics/forces.cpp includes it once per instruction set
// (core/isa.hpp) inside a namespace of that name, with `Isa` (the batch implementation,
// core/simd.hpp) and `kSphLanesDouble`, `kSphLanesSingle` (how many SPH rows run side by side)
// declared there, after that namespace's copy of the SPH pair formulas (sph_pair.inc). It
// includes no headers; it sees those of forces.cpp. It holds no intrinsics: the batches do, and
// each lane of a batch computes the bits of the scalar code, so every copy gives the same results
// (tests Forces.IdenticalForEveryKernelInstructionSet, Reference.*).
//
// The phases are orphaned worksharing loops (`omp for` without `parallel`): force_phases (at the
// end) is called by every thread of one parallel region, so a step pays for one fork/join instead
// of one per loop. The loops are `nowait`, and team.sync() (a TeamBarrier, which makes no system
// call, unlike libgomp's barriers) orders the phases wherever an `omp for` would have ended with
// its implicit barrier. Buffers are sized before the region (resizing is not thread-safe), and
// scalars the threads share are passed by reference to variables declared outside it.

// the wall's gathers and stores and the triangles' areas, kWallLanes bonds or triangles at a time
using WallBatch = simd::Batch<double, kWallLanes, Isa>;
constexpr int kW = kWallLanes;

/// Pressure (P, or the gauge pressure P - P_w when the wall carries the traction P_w: the turgor,
/// the held fluid's pressure in a cell that holds its water, or a sealed cell's content's), and each
/// particle's record for the SPH pairs (P/rho^2, divided by the gradient moment gamma_i under
/// fluid.renormalised_pressure_gradient, and 1/rho among its fields).
void fluid_pressure(const Model& m, const State& s, Workspace& w, bool sph, const Team& team) {
  const bool single = sph && m.p.sph_precision == SphPrecision::single_precision;
  const bool traction = m.p.turgor_load == TurgorLoad::wall_traction, renormalised = m.p.renormalised_gradient;
  const double* const rho = fluid_density(m, s, w);
  for (int c = 0; c < m.n_cells(); ++c) {
    const law::TaitEos& eos = w.terms[c].eos;
    const double turgor = s.cells[c].turgor, gauge_offset = traction ? gauge_reference(m, s.cells[c]) : 0.0;
    const int first = m.cells[c].fluid.begin, last = m.cells[c].fluid.end;
#pragma omp for schedule(static) nowait
    for (int i = first; i < last; ++i) {
      const double P = eos.pressure(rho[i], turgor) - gauge_offset;
      w.pressure[i] = P;
      const double ir = 1.0 / rho[i], a = renormalised ? P * ir * ir / w.gradient_moment[i] : P * ir * ir;
      if (single) {  // rounded to float from the double values
        const auto f = [](double x) { return static_cast<float>(x); };
        w.fluid_record_single[i] = {{f(s.xf[i].x), f(s.xf[i].y), f(s.xf[i].z), f(a), f(s.vf[i].x),
                                     f(s.vf[i].y), f(s.vf[i].z), f(ir)}};
        w.mass_single[i] = f(s.mass[i]);
      } else if (sph) {
        w.fluid_record[i] = {{s.xf[i].x, s.xf[i].y, s.xf[i].z, a, s.vf[i].x, s.vf[i].y, s.vf[i].z, ir}};
      }
    }
  }
  team.sync();
}

/// What the SPH rows read and write, in the kernel's precision T.
template <class T>
struct SphRowsArgs {
  const NeighbourLists& L;
  int n;                 // fluid particles
  const T* records;      // per particle its record (FluidRecord or FluidRecordSingle): 8 values
  const T* mass;         // per particle
  const int* fluid_cell;
  const SphConstants<T>& cells;  // per cell: (dW/dr)/r of its h, 2 mu
  T* second[4];          // per slot: mi C (x, y, z) and mi S, for the pair's second particle
  Workspace& w;
};

/// The pairs of rows lane0 .. lane0 + W - 1 of row group g side by side, W = B::lanes (the group's
/// lanes, or fewer): step k takes the k-th pair of each row. Each lane adds its pair to its own
/// row's sums in list order; lanes past a row's end are masked out, and take r^2 = (2h)^2 so that
/// they compute F = 0 and form no 0/0 (a run with floating-point exceptions trapped would stop
/// there). So each row's results are the same bits for any W.
template <class B>
void sph_rows(const SphRowsArgs<typename B::value_type>& a, int g, int lane0) {
  using T = typename B::value_type;
  constexpr int W = B::lanes;
  const auto& L = a.L;
  const int G = L.lanes;
  const int base = L.ff_group_offset[g];
  // locals, not reads through `a`: the batch stores may alias anything, and would make the
  // compiler reload every pointer after each
  const T* const records = a.records;
  const T* const mass = a.mass;
  const int* const slot_j = L.ff_slot_j.data();
  T* const second0 = a.second[0];
  T* const second1 = a.second[1];
  T* const second2 = a.second[2];
  T* const second3 = a.second[3];
  // the rows' own records, masses and cells' constants, gathered like the second particles'
  alignas(64) int rows[W], cells[W], length[W];
  int longest = 0;
  for (int lane = 0; lane < W; ++lane) {
    const int row = g * G + lane0 + lane;
    const int i = std::min(row, a.n - 1);  // lanes past the last row repeat it, with no pairs
    rows[lane] = i;
    cells[lane] = a.fluid_cell[i];
    length[lane] = row < a.n ? L.ff_offset[i + 1] - L.ff_offset[i] : 0;
    longest = std::max(longest, length[lane]);
  }
  B own[8];
  B::gather_records(records, rows, own);
  const B &xi = own[0], &yi = own[1], &zi = own[2], &p_i = own[3], &vxi = own[4], &vyi = own[5], &vzi = own[6];
  const B visc_i = B::gather(a.cells.two_mu.data(), cells) * own[7];  // 2 mu / rho_i
  const B m_i = B::gather(mass, rows);
  const SplineDerivative<B> dW{B::gather(a.cells.inv_h.data(), cells), B::gather(a.cells.coef.data(), cells),
                               B::gather(a.cells.support2.data(), cells)};
  const B zero = splat<B>(0.0);
  B ax = zero, ay = zero, az = zero, drho = zero;
  for (int k = 0; k < longest; ++k) {
    const int s0 = base + k * G + lane0;
    const auto pair = B::counts_above(length, k);
    const int* js = slot_j + s0;
    B rj[8];  // the second particles' records, one batch per field
    B::gather_records(records, js, rj);
    const B dx = xi - rj[0], dy = yi - rj[1], dz = zi - rj[2];
    const B r2 = select(pair, dx * dx + dy * dy + dz * dz, dW.support2);
    const B F = dW.over_r(r2);
    const auto rates = sph_pair(dx, dy, dz, vxi - rj[4], vyi - rj[5], vzi - rj[6], F, visc_i, rj[7], p_i, rj[3]);
    const B mj = B::gather(mass, js);
    ax = masked_add(ax, pair, rates.cx * mj);
    ay = masked_add(ay, pair, rates.cy * mj);
    az = masked_add(az, pair, rates.cz * mj);
    drho = masked_add(drho, pair, rates.s * mj);
    // kept for the pair's second particle (padding slots are never read)
    (rates.cx * m_i).store(second0 + s0);
    (rates.cy * m_i).store(second1 + s0);
    (rates.cz * m_i).store(second2 + s0);
    (rates.s * m_i).store(second3 + s0);
  }
  alignas(64) T out[4][W];
  ax.store(out[0]), ay.store(out[1]), az.store(out[2]), drho.store(out[3]);
  for (int lane = 0; lane < W && g * G + lane0 + lane < a.n; ++lane) {
    const int i = g * G + lane0 + lane;
    a.w.af[i] = Vec3{out[0][lane], out[1][lane], out[2][lane]};
    a.w.drho[i] = out[3][lane];
  }
}

/// The block of row groups [first, second) of this thread: consecutive groups holding an equal
/// share of the slots (the pair values do not depend on who computes them).
std::pair<int, int> my_row_groups(const NeighbourLists& L, int n_groups, const Team& team) {
  const auto group_at = [&](int k) {
    const long target = static_cast<long>(L.ff_group_offset[n_groups]) * k / team.size;
    return static_cast<int>(std::lower_bound(L.ff_group_offset.begin(), L.ff_group_offset.begin() + n_groups, target) -
                            L.ff_group_offset.begin());
  };
  return {group_at(team.rank), team.rank + 1 == team.size ? n_groups : group_at(team.rank + 1)};
}

/// rows(g, lane0) for every row group g of this thread's block (my_row_groups) of the n fluid
/// particles' groups, each group's rows W at a time (W a divisor of the lists' lanes).
template <int W, class Rows>
void for_my_rows(const NeighbourLists& L, int n, const Team& team, Rows&& rows) {
  const int G = L.lanes, n_groups = (n + G - 1) / G;
  const auto [g_lo, g_hi] = my_row_groups(L, n_groups, team);
  for (int g = g_lo; g < g_hi; ++g)
    for (int lane0 = 0; lane0 < G; lane0 += W) rows(g, lane0);
}

/// The second half of the SPH sums: each particle adds, in list order and in double, the rates
/// its pairs left in their slots for it as the second particle (per slot: mi C as x, y, z, and
/// mi S; double or float, by the kernel's precision).
template <class T>
void add_second_particle_rates(const NeighbourLists& L, int n, T* const second[4], Workspace& w) {
  const T *cx = second[0], *cy = second[1], *cz = second[2], *s = second[3];
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    Vec3 acc = w.af[i];
    double drho = w.drho[i];
    for (int e = L.ff_second_offset[i]; e < L.ff_second_offset[i + 1]; ++e) {
      const int p = L.ff_second_pair[e];
      acc -= Vec3{cx[p], cy[p], cz[p]};
      drho += s[p];
    }
    w.af[i] = acc;
    w.drho[i] = drho;
  }
}

/// Every cell's (dW/dr)/r and 2 mu in T, in the workspace (SphConstants).
template <class T>
SphConstants<T>& sph_constants(Workspace& w) {
  if constexpr (std::is_same_v<T, float>) {
    return w.sph_single;
  } else {
    return w.sph_double;
  }
}

/// The SPH sums in precision T (double, or float for numerics.sph_precision = single), B a batch
/// of T whose width divides the lists' lanes. Every pair once (half list), by law::sph_pair: first
/// each row adds up its own pairs in list order and keeps mi C and mi S in the pair's slot for the
/// second particle (each thread takes one block of row groups holding an equal share of the
/// slots); then each particle adds the slots in which it is second. In single precision a row's
/// own pairs are added in float and everything after in double.
template <class B>
void sph_sums(const Model& m, const State& s, Workspace& w, const typename B::value_type* records,
              const typename B::value_type* mass, typename B::value_type* const second[4], const Team& team) {
  using T = typename B::value_type;
  const int n = s.n_fluid();
  const auto& L = w.lists;
  // per cell (dW/dr)/r of its h and 2 mu, in T (prepare_sph_constants)
  const SphRowsArgs<T> args{L, n, records, mass, m.fluid_cell.data(), sph_constants<T>(w),
                            {second[0], second[1], second[2], second[3]}, w};
  for_my_rows<B::lanes>(L, n, team, [&](int g, int lane0) { sph_rows<B>(args, g, lane0); });
  team.sync();
  add_second_particle_rates(L, n, second, w);
  team.sync();
}

void fluid_fluid(const Model& m, const State& s, Workspace& w, const Team& team) {
  if (m.p.sph_precision == SphPrecision::single_precision) {
    float* const second[4] = {w.ff_second_single[0].data(), w.ff_second_single[1].data(),
                              w.ff_second_single[2].data(), w.ff_second_single[3].data()};
    sph_sums<simd::Batch<float, kSphLanesSingle, Isa>>(m, s, w, w.fluid_record_single[0].v, w.mass_single.data(),
                                                       second, team);
  } else {
    double* const second[4] = {w.ff_second_acc[0].data(), w.ff_second_acc[1].data(), w.ff_second_acc[2].data(),
                               w.ff_second_drho.data()};
    sph_sums<simd::Batch<double, kSphLanesDouble, Isa>>(m, s, w, w.fluid_record[0].v, s.mass.data(), second, team);
  }
}

/// Every fluid particle's wall mirror (law::nearest_wall_plane among the wall particles of its
/// fluid-wall list, Workspace::wall_plane), its mirror record and its candidates' weights
/// (Workspace::fk_weight). The candidates' distances, kernel weights and weighted depths, normals
/// and curvatures are computed B::lanes at a time, and added in candidate order by
/// law::WallPlaneSums, so that the planes have the scalar law's bits.
void wall_planes(const Model& m, const State& s, Workspace& w, const Team& /*team: the caller syncs*/) {
  using B = simd::Batch<double, kSphLanesDouble, Isa>;
  constexpr int N = B::lanes;
  using simd::sqrt, simd::select;
  const auto& L = w.lists;
  const int n = s.n_fluid();
  const Vec3* const xw = s.xw.data();
  const Vec3* const normal = w.wall_normal.data();
  const double* const curvature = w.wall_curvature.data();
  double* const weight = w.fk_weight.data();
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    const int c = m.fluid_cell[i], first = L.fk_offset[i], last = L.fk_offset[i + 1];
    const double h = s.cells[c].h;
    const B hb = B::broadcast(w.spline.h[c]), alpha = B::broadcast(w.spline.alpha[c]);
    const B support2 = B::broadcast(4.0 * h * h), zero = splat<B>(0.0), half = splat<B>(0.5);
    const Vec3 x = s.xf[i];
    const B x0 = B::broadcast(x.x), x1 = B::broadcast(x.y), x2 = B::broadcast(x.z);
    law::WallPlaneSums sums(h);
    for (int e0 = first; e0 < last; e0 += N) {
      const int count = std::min(N, last - e0);
      alignas(64) int v[N];
      for (int l = 0; l < N; ++l) v[l] = L.fk[e0 + std::min(l, count - 1)];  // past the end: the last again
      B p[3], nv[3];
      B::gather_vec3(xw, v, 1, p);
      const B dx = p[0] - x0, dy = p[1] - x1, dz = p[2] - x2;
      const B r2 = dx * dx + dy * dy + dz * dz;
      const auto within_support = r2 < support2;
      if (!any(within_support)) {  // the list's skin: none within 2h
        for (int l = 0; l < count; ++l) weight[e0 + l] = 0.0;
        continue;
      }
      B::gather_vec3(normal, v, 1, nv);
      const B kv = B::gather(curvature, v);
      const B wv = select(within_support, spline_W(sqrt(r2), hb, alpha), zero);
      const B along = nv[0] * dx + nv[1] * dy + nv[2] * dz;
      alignas(64) double out[7][N];
      r2.store(out[0]);
      wv.store(out[1]);
      (wv * (along - half * kv * (r2 - along * along))).store(out[2]);
      (nv[0] * wv).store(out[3]);
      (nv[1] * wv).store(out[4]);
      (nv[2] * wv).store(out[5]);
      (kv * wv).store(out[6]);
      for (int l = 0; l < count; ++l) {
        const bool within = out[0][l] < 4.0 * h * h;
        weight[e0 + l] = within ? out[1][l] : 0.0;
        if (within) sums.add(v[l], out[0][l], out[1][l], out[2][l], Vec3{out[3][l], out[4][l], out[5][l]}, out[6][l]);
      }
    }
    w.wall_plane[i] = sums.plane(x, xw, normal, curvature, h);
    w.mirror_record[i] = mirror_record(w.wall_plane[i]);
  }
}

/// The rows lane0 .. lane0 + B::lanes - 1 of row group g, for the summed density and the image
/// forces: each lane's fluid particle (a lane past the last row repeats it, with no pairs), its
/// cell and its pair count; the longest count.
template <class B>
struct MirrorRows {
  alignas(64) int rows[B::lanes], cells[B::lanes], length[B::lanes];
  int longest = 0;
  MirrorRows(const NeighbourLists& L, const int* fluid_cell, int n, int g, int lane0) {
    for (int lane = 0; lane < B::lanes; ++lane) {
      const int row = g * L.lanes + lane0 + lane;
      const int i = std::min(row, n - 1);
      rows[lane] = i;
      cells[lane] = fluid_cell[i];
      length[lane] = row < n ? L.ff_offset[i + 1] - L.ff_offset[i] : 0;
      longest = std::max(longest, length[lane]);
    }
  }
};

/// The summed density (law::SummationDensity) of rows lane0 .. lane0 + B::lanes - 1 of row group
/// g side by side, each lane's row in list order as the scalar sum adds it: its own share, then
/// m_j times its weight of each pair's j; the pair's weight of the row particle for j, times m_i,
/// left in the pair's slot (Workspace::ff_second_density). Every lane has the scalar code's bits.
template <class B>
void summed_density_rows(const Model& m, const State& s, Workspace& w, int g, int lane0) {
  using simd::sqrt, simd::select;
  const auto& L = w.lists;
  const int G = L.lanes, base = L.ff_group_offset[g];
  const MirrorRows<B> R(L, m.fluid_cell.data(), s.n_fluid(), g, lane0);
  const double* const records = w.mirror_record[0].v;
  const double* const mass = s.mass.data();
  const Vec3* const xf = s.xf.data();
  const int* const slot_j = L.ff_slot_j.data();
  double* const second = w.ff_second_density.data();
  B xi[3], pi[8];
  B::gather_vec3(xf, R.rows, 1, xi);
  B::gather_records(records, R.rows, pi);
  const B h = B::gather(w.spline.h.data(), R.cells), alpha = B::gather(w.spline.alpha.data(), R.cells);
  const B m_i = B::gather(mass, R.rows), zero = splat<B>(0.0);
  const auto mirror_i = has_mirror(pi);
  // the own share: m_i (W(0) + J W(|x_i - x_i'|))
  const BatchImage<B> own = mirror_image(pi, xi[0], xi[1], xi[2]);
  const B ox = xi[0] - own.x, oy = xi[1] - own.y, oz = xi[2] - own.z;
  const B own_weight = spline_W(zero, h, alpha) +
                       select(mirror_i, own.weight * spline_W(sqrt(ox * ox + oy * oy + oz * oz), h, alpha), zero);
  B sum = m_i * own_weight;
  for (int k = 0; k < R.longest; ++k) {
    const int s0 = base + k * G + lane0;
    const auto pair = B::counts_above(R.length, k);
    const int* js = slot_j + s0;
    B xj[3], pj[8];
    B::gather_vec3(xf, js, 1, xj);
    B::gather_records(records, js, pj);
    const B m_j = B::gather(mass, js);
    const B dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
    const B W_ij = spline_W(sqrt(dx * dx + dy * dy + dz * dz), h, alpha);
    const auto within = zero < W_ij;
    const auto image_for_i = pair & mirror_i & within, image_for_j = pair & has_mirror(pj) & within;
    B weight_i = W_ij, weight_j = W_ij;  // a pair without images (most are, inside the fluid)
    if (any(image_for_i | image_for_j)) {
      // i's weight of j: W_ij + J W(|x_i - x_j'|), x_j' the image of x_j across i's mirror
      const BatchImage<B> a = mirror_image(pi, xj[0], xj[1], xj[2]);
      const B ax = xi[0] - a.x, ay = xi[1] - a.y, az = xi[2] - a.z;
      weight_i = select(image_for_i, W_ij + a.weight * spline_W(sqrt(ax * ax + ay * ay + az * az), h, alpha), W_ij);
      // j's weight of i, across j's mirror
      const BatchImage<B> b = mirror_image(pj, xi[0], xi[1], xi[2]);
      const B bx = xj[0] - b.x, by = xj[1] - b.y, bz = xj[2] - b.z;
      weight_j = select(image_for_j, W_ij + b.weight * spline_W(sqrt(bx * bx + by * by + bz * bz), h, alpha), W_ij);
    }
    sum = masked_add(sum, pair, m_j * weight_i);
    (m_i * weight_j).store(second + s0);  // padding slots are never read
  }
  alignas(64) double out[B::lanes];
  sum.store(out);
  for (int lane = 0; lane < B::lanes && g * G + lane0 + lane < s.n_fluid(); ++lane) w.density[g * G + lane0 + lane] = out[lane];
}

/// Every fluid particle's summed density's own sums (summed_density_rows), in blocks of row groups
/// holding equal shares of the slots.
void summed_density_sums(const Model& m, const State& s, Workspace& w, const Team& team) {
  using B = simd::Batch<double, kSphLanesDouble, Isa>;
  for_my_rows<B::lanes>(w.lists, s.n_fluid(), team, [&](int g, int lane0) { summed_density_rows<B>(m, s, w, g, lane0); });
}

/// The image forces (law::MirrorPressure) of rows lane0 .. lane0 + B::lanes - 1 of row group g
/// side by side, in the scalar order of wall_image_forces (forces.cpp): each row's force from its
/// own image, then per pair in list order i's force from j's image across i's mirror (the reaction
/// with j where j has a mirror, else with i) and j's force from i's image across j's mirror (the
/// reaction with i where i has a mirror, else with j); j's force and reaction left in the pair's
/// slot. Every lane has the scalar code's bits.
template <class B>
void image_force_rows(const Model& m, const State& s, Workspace& w, int g, int lane0) {
  using simd::select;
  const auto& L = w.lists;
  const int G = L.lanes, base = L.ff_group_offset[g];
  const MirrorRows<B> R(L, m.fluid_cell.data(), s.n_fluid(), g, lane0);
  const double* const records = w.mirror_record[0].v;
  const double* const mass = s.mass.data();
  const double* const pa = w.image_a.data();
  const Vec3* const xf = s.xf.data();
  const int* const slot_j = L.ff_slot_j.data();
  double* const fs[3] = {w.image_force_second[0].data(), w.image_force_second[1].data(), w.image_force_second[2].data()};
  double* const rs[3] = {w.image_reaction_second[0].data(), w.image_reaction_second[1].data(),
                         w.image_reaction_second[2].data()};
  B xi[3], pi[8];
  B::gather_vec3(xf, R.rows, 1, xi);
  B::gather_records(records, R.rows, pi);
  const B h = B::gather(w.spline.h.data(), R.cells), aoh = B::gather(w.spline.alpha_over_h.data(), R.cells);
  const B support2 = splat<B>(4.0) * h * h;
  const B m_i = B::gather(mass, R.rows), a_i = B::gather(pa, R.rows), zero = splat<B>(0.0);
  const auto mirror_i = has_mirror(pi);
  B force[3], reaction[3], f[3];
  image_pressure_force(m_i, m_i, a_i, a_i, xi[0], xi[1], xi[2], mirror_image(pi, xi[0], xi[1], xi[2]), h, aoh, f);
  for (int d = 0; d < 3; ++d) force[d] = masked_add(zero, mirror_i, f[d]), reaction[d] = masked_add(zero, mirror_i, -f[d]);
  for (int k = 0; k < R.longest; ++k) {
    const int s0 = base + k * G + lane0;
    const auto pair = B::counts_above(R.length, k);
    const int* js = slot_j + s0;
    B xj[3], pj[8];
    B::gather_vec3(xf, js, 1, xj);
    B::gather_records(records, js, pj);
    const B m_j = B::gather(mass, js), a_j = B::gather(pa, js);
    const auto mirror_j = has_mirror(pj);
    const B dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
    const auto near = pair & (dx * dx + dy * dy + dz * dz < support2) & (mirror_i | mirror_j);
    if (!any(near)) {  // no image within 2h of either particle: nothing but zeros for j
      for (int d = 0; d < 3; ++d) zero.store(fs[d] + s0), zero.store(rs[d] + s0);
      continue;
    }
    const auto on_i = near & mirror_i, on_j = near & mirror_j;
    B fi[3], fj[3], second_force[3], second_reaction[3];
    // i from j's image across i's mirror
    image_pressure_force(m_i, m_j, a_i, a_j, xi[0], xi[1], xi[2], mirror_image(pi, xj[0], xj[1], xj[2]), h, aoh, fi);
    // j from i's image across j's mirror
    image_pressure_force(m_j, m_i, a_j, a_i, xj[0], xj[1], xj[2], mirror_image(pj, xi[0], xi[1], xi[2]), h, aoh, fj);
    for (int d = 0; d < 3; ++d) {
      force[d] = masked_add(force[d], on_i, fi[d]);
      reaction[d] = masked_add(reaction[d], andnot(mirror_j, on_i), -fi[d]);
      second_reaction[d] = select(on_i & mirror_j, zero - fi[d], zero);
      second_force[d] = select(on_j, zero + fj[d], zero);
      reaction[d] = masked_add(reaction[d], on_j & mirror_i, -fj[d]);
      second_reaction[d] = select(andnot(mirror_i, on_j), second_reaction[d] - fj[d], second_reaction[d]);
      second_force[d].store(fs[d] + s0);  // padding slots are never read
      second_reaction[d].store(rs[d] + s0);
    }
  }
  alignas(64) double out[6][B::lanes];
  for (int d = 0; d < 3; ++d) force[d].store(out[d]), reaction[d].store(out[3 + d]);
  for (int lane = 0; lane < B::lanes && g * G + lane0 + lane < s.n_fluid(); ++lane) {
    const int i = g * G + lane0 + lane;
    w.af[i] += Vec3{out[0][lane], out[1][lane], out[2][lane]} / s.mass[i];
    w.image_reaction[i] = Vec3{out[3][lane], out[4][lane], out[5][lane]};
  }
}

/// Every fluid particle's image forces' own sums (image_force_rows), in blocks of row groups
/// holding equal shares of the slots.
void image_force_sums(const Model& m, const State& s, Workspace& w, const Team& team) {
  using B = simd::Batch<double, kSphLanesDouble, Isa>;
  for_my_rows<B::lanes>(w.lists, s.n_fluid(), team, [&](int g, int lane0) { image_force_rows<B>(m, s, w, g, lane0); });
}

/// The wall-fluid forces of every pair (law::WallFluidLJ of the fluid particle's cell), kept per
/// pair: the fluid particles add theirs, then the sites gather the opposite of theirs.
void wall_fluid(const Model& m, const State& s, Workspace& w, const Team& team) {
  const auto& L = w.lists;
  auto& fp = w.fs_pair_force;
  // on fluid particles: each pair once, kept for the sites; only the particles with pairs
  const int nrows = static_cast<int>(L.fs_rows.size());
#pragma omp for schedule(static) nowait
  for (int r = 0; r < nrows; ++r) {
    const int i = L.fs_rows[r];
    const law::WallFluidLJ& lj = w.terms[m.fluid_cell[i]].wall_fluid;
    Vec3 f{};
    for (int e = L.fs_offset[i]; e < L.fs_offset[i + 1]; ++e) {
      const Vec3 d = s.xf[i] - w.sites[L.fs[e]];
      fp[e] = d * lj.f_over_r(norm2(d));
      f += fp[e];
    }
    w.af[i] += f / s.mass[i];
  }
  team.sync();
  // on sites: the opposite of their pairs' forces, gathered in increasing fluid order; the sites
  // without pairs keep the zero they were given at the list build
  const int nsites = static_cast<int>(L.sf_rows.size());
#pragma omp for schedule(static) nowait
  for (int r = 0; r < nsites; ++r) {
    const int k = L.sf_rows[r];
    Vec3 f{};
    for (int e = L.sf_offset[k]; e < L.sf_offset[k + 1]; ++e) f -= fp[L.sf[e]];
    w.fsite[k] = f;
  }
  team.sync();
}

/// Area vector (outward normal times area) of every wall triangle, and each cell's total area.
void triangle_area_vectors(const Model& m, const State& s, Workspace& w, const Team& team) {
  const int nt = static_cast<int>(m.top.triangles.size());
  // kW at a time, then the rest one at a time: cross(b - a, c - a) * 0.5 and its norm
  const int n_blocks = nt / kW;
#pragma omp for schedule(static) nowait
  for (int block = 0; block < n_blocks; ++block) {
    const int k = kW * block;
    const int* corners = m.top.triangles[k].data();  // 3 vertices per triangle, kW triangles
    WallBatch a[3], b[3], c[3];
    WallBatch::gather_vec3(s.xw.data(), corners, 3, a);
    WallBatch::gather_vec3(s.xw.data(), corners + 1, 3, b);
    WallBatch::gather_vec3(s.xw.data(), corners + 2, 3, c);
    WallBatch e1[3], e2[3];
    for (int d = 0; d < 3; ++d) e1[d] = b[d] - a[d], e2[d] = c[d] - a[d];
    const WallBatch half = splat<WallBatch>(0.5);
    const WallBatch nx = (e1[1] * e2[2] - e1[2] * e2[1]) * half;
    const WallBatch ny = (e1[2] * e2[0] - e1[0] * e2[2]) * half;
    const WallBatch nz = (e1[0] * e2[1] - e1[1] * e2[0]) * half;
    sqrt(nx * nx + ny * ny + nz * nz).store(&w.tri_area[k]);
    alignas(64) double n[3][kW];
    nx.store(n[0]), ny.store(n[1]), nz.store(n[2]);
    for (int l = 0; l < kW; ++l) w.tri_area_vector[k + l] = Vec3{n[0][l], n[1][l], n[2][l]};
  }
#pragma omp for schedule(static) nowait
  for (int k = kW * n_blocks; k < nt; ++k) {
    const auto& t = m.top.triangles[k];
    w.tri_area_vector[k] = cross(s.xw[t[1]] - s.xw[t[0]], s.xw[t[2]] - s.xw[t[0]]) * 0.5;
    w.tri_area[k] = norm(w.tri_area_vector[k]);
  }
  team.sync();
  // each cell's total in triangle order, each thread its block in turn: the same sums for any
  // team size
  team.in_rank_order(nt, [&](int lo, int hi) {
    if (team.rank == 0) std::fill(w.wall_area.begin(), w.wall_area.end(), 0.0);
    for (int c = 0; c < m.n_cells(); ++c) {
      const int first = std::max(lo, m.cells[c].triangles.begin), last = std::min(hi, m.cells[c].triangles.end);
      double area = w.wall_area[c];
      for (int k = first; k < last; ++k) area += w.tri_area[k];
      w.wall_area[c] = area;
    }
  });
}

/// The wall's internal forces of one cell's bonds [k_begin, k_end): per bond its stiff tension,
/// contraction and dashpot, and the bending hinge on the same edge (hinges[k] starts with
/// bonds[k], so the hinge's slots 0 and 1 are the bond's ends), in one pass over the bonds, into
/// edge_force. It runs in chunks of B bonds: the chunk's edge vectors and velocities are gathered
/// into small arrays of components first, so that the arithmetic (square roots and divisions)
/// runs in `omp simd` loops without indirection, which GCC vectorises. These loops are written in
/// doubles: GCC does not vectorise an `omp simd` loop with Vec3 locals (it keeps a per-lane copy
/// of each in memory). The arrays are left uninitialised; each loop writes the first nk entries it
/// reads.
void wall_bonds(const Model& m, const State& s, Workspace& w, const ForceSwitches& sw, int cell) {
  const auto& top = m.top;
  const CellModel& cm = m.cells[cell];
  const CellTerms& terms = w.terms[cell];
  const int nb = static_cast<int>(top.bonds.size());
  const double gamma = sw.dashpot ? terms.dashpot.gamma : 0.0;
  const bool axial = terms.dashpot.axial;
  const bool one_sided = terms.drying.one_sided;
  const double factor = s.cells[cell].contraction_factor;
  const bool contraction = sw.contraction && !s.bond_ref.empty() && factor != 1.0;
  const double kb = sw.bending ? terms.bending.kb : 0.0;
  const bool metric = terms.bending.metric;
  const double stiff_scale = sw.stiff ? 1.0 : 0.0;
  const double rest = s.cells[cell].rest_factor;  // wall.hygro_shrinkage (1: the initial rest lengths)
  const bool mid_sites = !w.fsite.empty() && m.virtual_sites;
  // the site of bond k's midpoint is first_midpoint + k
  const int first_midpoint = cm.sites.begin + cm.n_wall() - cm.bonds.begin;
  constexpr int B = 32;
  const int n_chunks = (cm.bonds.size() + B - 1) / B;
  const double kc = contraction ? terms.drying.k : 0.0;
#pragma omp for schedule(static) nowait
  for (int chunk = 0; chunk < n_chunks; ++chunk) {
    const int k0 = cm.bonds.begin + chunk * B, nk = std::min(B, cm.bonds.end - k0);
    // per bond q of the chunk, hinge (a,b,c),(b,a,d): e1 = b - a, e2 = c - a, g2 = d - b, and
    // vab = va - vb; each as x, y, z rows; kW bonds at a time, then one at a time
    double e1[3][B], e2[3][B], g2[3][B], vab[3][B];
    double target[B];    // contraction target length (unused when kc = 0)
    double hinge_l0[B];  // the hinge's length scale: l0, or 1 for the metric Ln
    int q_batch = 0;
    for (; q_batch + kW <= nk; q_batch += kW) {
      const int* hg = top.hinges[k0 + q_batch].data();  // 4 vertices per hinge, kW hinges
      WallBatch xa[3], xb[3], xc[3], xd[3], va[3], vb[3];
      WallBatch::gather_vec3(s.xw.data(), hg, 4, xa), WallBatch::gather_vec3(s.xw.data(), hg + 1, 4, xb);
      WallBatch::gather_vec3(s.xw.data(), hg + 2, 4, xc), WallBatch::gather_vec3(s.xw.data(), hg + 3, 4, xd);
      WallBatch::gather_vec3(s.vw.data(), hg, 4, va), WallBatch::gather_vec3(s.vw.data(), hg + 1, 4, vb);
      for (int c = 0; c < 3; ++c) {
        (xb[c] - xa[c]).store(&e1[c][q_batch]);
        (xc[c] - xa[c]).store(&e2[c][q_batch]);
        (xd[c] - xb[c]).store(&g2[c][q_batch]);
        (va[c] - vb[c]).store(&vab[c][q_batch]);
      }
    }
    for (int q = q_batch; q < nk; ++q) {
      const auto& hg = top.hinges[k0 + q];
      const Vec3 xa = s.xw[hg[0]], xb = s.xw[hg[1]];
      const Vec3 d1 = xb - xa, d2 = s.xw[hg[2]] - xa, d3 = s.xw[hg[3]] - xb, dv = s.vw[hg[0]] - s.vw[hg[1]];
      e1[0][q] = d1.x, e1[1][q] = d1.y, e1[2][q] = d1.z;
      e2[0][q] = d2.x, e2[1][q] = d2.y, e2[2][q] = d2.z;
      g2[0][q] = d3.x, g2[1][q] = d3.y, g2[2][q] = d3.z;
      vab[0][q] = dv.x, vab[1][q] = dv.y, vab[2][q] = dv.z;
    }
    for (int q = 0; q < nk; ++q) {
      target[q] = contraction ? s.bond_ref[k0 + q] * factor : 0.0;
      hinge_l0[q] = metric ? 1.0 : top.bond_l0[k0 + q];
    }
    double fb[3][B];     // the bond's force on a (the opposite on b)
    double fh[3][4][B];  // the hinge's forces on a, b, c, d
    const law::Dashpot dashpot{gamma, axial};
    // one loop per dashpot form, chosen outside it: GCC does not vectorise the loop with the
    // choice inside
    const auto bond_forces = [&](auto axial_form) {
      constexpr bool kAxial = decltype(axial_form)::value;
#pragma omp simd
      for (int q = 0; q < nk; ++q) {
        const int k = k0 + q;
        const double ex = e1[0][q], ey = e1[1][q], ez = e1[2][q];
        const double l = std::sqrt(ex * ex + ey * ey + ez * ez);
        const double il = 1.0 / l;
        const double nx = ex * il, ny = ey * il, nz = ez * il;  // from a to b
        // stiff_scale (1 or 0) switches the term off without a branch or a select, which GCC 12
        // would not vectorise here (c * 1 is c, bit for bit)
        // (x * 1.0 is x, bit for bit: the rest factor of an unshrunk wall changes nothing)
        const double tension = law::StiffBond{m.bond_coeff[k] * stiff_scale * rest, top.bond_l0[k] * rest}.tension(l) +
                               law::Contraction{kc, target[q], one_sided}.tension(l);
        const double vx = vab[0][q], vy = vab[1][q], vz = vab[2][q];
        const double vn = dashpot.normal_rate(nx, ny, nz, vx, vy, vz);
        fb[0][q] = nx * tension + dashpot.component<kAxial>(nx, vx, vn);
        fb[1][q] = ny * tension + dashpot.component<kAxial>(ny, vy, vn);
        fb[2][q] = nz * tension + dashpot.component<kAxial>(nz, vz, vn);
      }
    };
    if (axial) {
      bond_forces(std::true_type{});
    } else {
      bond_forces(std::false_type{});
    }
    if (kb > 0) {
#pragma omp simd
      for (int q = 0; q < nk; ++q)
        law::Hinge::forces_from_components(kb, hinge_l0[q], e1[0][q], e1[1][q], e1[2][q], e2[0][q], e2[1][q],
                                           e2[2][q], g2[0][q], g2[1][q], g2[2][q], &fh[0][0][q], &fh[1][0][q],
                                           &fh[2][0][q], B);
    }
    // per bond, the forces on its hinge's four vertices: the bond's force on a and b, half of
    // its midpoint site's wall-fluid force on each, and the hinge's forces on a, b, c and d, into
    // slot s of the bond (edge_force[component][s nb + k])
    double* E[3] = {w.edge_force[0].data(), w.edge_force[1].data(), w.edge_force[2].data()};
    q_batch = 0;
    for (; q_batch + kW <= nk; q_batch += kW) {
      const int k = k0 + q_batch;
      const WallBatch zero = splat<WallBatch>(0.0);
      WallBatch half_mid[3] = {zero, zero, zero};
      if (mid_sites) {
        alignas(32) int sites_of_bonds[kW];
        for (int l = 0; l < kW; ++l) sites_of_bonds[l] = first_midpoint + k + l;
        WallBatch::gather_vec3(w.fsite.data(), sites_of_bonds, 1, half_mid);
        for (auto& h : half_mid) h = h * splat<WallBatch>(0.5);
      }
      for (int c = 0; c < 3; ++c) {
        const WallBatch bond = WallBatch::load(&fb[c][q_batch]);
        WallBatch on_a = bond + half_mid[c], on_b = -bond + half_mid[c], on_c = zero, on_d = zero;
        if (kb > 0) {
          on_a = on_a + WallBatch::load(&fh[c][0][q_batch]);
          on_b = on_b + WallBatch::load(&fh[c][1][q_batch]);
          on_c = WallBatch::load(&fh[c][2][q_batch]);
          on_d = WallBatch::load(&fh[c][3][q_batch]);
        }
        on_a.store(E[c] + k);
        on_b.store(E[c] + nb + k);
        on_c.store(E[c] + 2 * static_cast<std::ptrdiff_t>(nb) + k);
        on_d.store(E[c] + 3 * static_cast<std::ptrdiff_t>(nb) + k);
      }
    }
    for (int q = q_batch; q < nk; ++q) {
      const int k = k0 + q;
      const Vec3 half_mid = mid_sites ? w.fsite[first_midpoint + k] * 0.5 : Vec3{};
      const Vec3 bond{fb[0][q], fb[1][q], fb[2][q]};
      Vec3 ef[4];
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
      for (int slot = 0; slot < 4; ++slot) {
        const std::ptrdiff_t at = slot * static_cast<std::ptrdiff_t>(nb) + k;
        E[0][at] = ef[slot].x, E[1][at] = ef[slot].y, E[2][at] = ef[slot].z;
      }
    }
  }
}

/// The total force on every wall particle, per vertex in the fixed order of its incidence lists
/// (so the sums do not depend on the thread count): its site's wall-fluid force, its slots in the
/// bonds' edge forces, then its triangles' pressure load (law::TurgorTraction: the turgor with
/// coupling.turgor_load = wall_traction, and/or an imposed test load), then the compression
/// test's plates (law::PlateRepulsion; the plates push along z only).
void wall_vertices(const Model& m, const State& s, Workspace& w, const ImposedPressure& imposed,
                   const ForceSwitches& sw, int cell) {
  const auto& top = m.top;
  const CellModel& cm = m.cells[cell];
  const bool sites = !w.fsite.empty(), images = !w.fimage.empty();
  double pressure = imposed.active ? imposed.pressure : 0.0;
  if (sw.traction && m.p.turgor_load == TurgorLoad::wall_traction && s.n_fluid() > 0) pressure += s.cells[cell].traction;
  const law::TurgorTraction traction{pressure};
  const bool plates = sw.plates && s.plates.active;
  const int first = cm.wall.begin, last = cm.wall.end, site_shift = cm.sites.begin - cm.wall.begin;
#pragma omp for schedule(static) nowait
  for (int i = first; i < last; ++i) {
    Vec3 f = sites ? w.fsite[i + site_shift] : Vec3{};
    if (images) f += w.fimage[i];
    for (int e = top.vertex_hinge_offset[i]; e < top.vertex_hinge_offset[i + 1]; ++e)
      f += Vec3{w.edge_force[0][top.vertex_hinge_slot[e]], w.edge_force[1][top.vertex_hinge_slot[e]],
                w.edge_force[2][top.vertex_hinge_slot[e]]};
    if (pressure != 0.0) {
      Vec3 area{};
      for (int e = top.vertex_tri_offset[i]; e < top.vertex_tri_offset[i + 1]; ++e) area += w.tri_area_vector[top.vertex_tri[e]];
      f += traction.corner_force(area);
    }
    if (plates) f.z += plate_force(s.plates, s.xw[i].z, s.vw[i].z);
    w.fw[i] = f;
  }
}

void wall_internal(const Model& m, const State& s, Workspace& w, const ImposedPressure& imposed,
                   const ForceSwitches& sw, const Team& team) {
  for (int c = 0; c < m.n_cells(); ++c) wall_bonds(m, s, w, sw, c);
  team.sync();
  for (int c = 0; c < m.n_cells(); ++c) wall_vertices(m, s, w, imposed, sw, c);
  team.sync();
}

/// Mass transfer through the wall (law::MassTransfer), dm/dt = -(A_c L_p rho / n_f)(P + Pi) per
/// cell; the continuity equation gains (rho/m) dm/dt. `rate_max` (per cell) is shared by the
/// threads (0 on entry).
void mass_transfer(const Model& m, const State& s, Workspace& w, std::vector<double>& rate_max, const Team& team) {
  const bool traction = m.p.turgor_load == TurgorLoad::wall_traction;
  // not under summation: a summed density follows the neighbours' masses too, and a transfer
  // faster than the particles can move drove a particle pressed between its neighbours to a
  // negative mass (docs/model-choices.md, "The fluid's density")
  const bool faster = s.damped && m.p.relaxation_permeability_factor > 1.0 && m.p.density_method != DensityMethod::summation;
  const double* const rho = fluid_density(m, s, w);
  if (faster) {
    // The relaxation stage's faster mass transfer, capped where the explicit update of a
    // particle's pressure would lose its margin: P_i relaxes at the rate
    // k_i = (dP/drho) (rho_i / m_i) A_c L_p rho_i / n_f, with dP/drho = n (P - P_T + K) / rho
    // for the Tait law, and k_i dt is kept <= 0.5 (forward Euler is stable below 2).
    for (int c = 0; c < m.n_cells(); ++c) {
      const law::TaitEos& eos = w.terms[c].eos;
      const double base = (traction ? s.cells[c].traction : 0.0) - s.cells[c].turgor + eos.K;
      const int first = m.cells[c].fluid.begin, last = m.cells[c].fluid.end;
      double mine = 0;
#pragma omp for schedule(static) nowait
      for (int i = first; i < last; ++i) mine = std::max(mine, eos.n * (w.pressure[i] + base) * rho[i] / s.mass[i]);
#pragma omp critical(celldry_transfer_rate_max)
      rate_max[c] = std::max(rate_max[c], mine);  // a maximum: the same for any thread count and order
    }
    team.sync();
  }
  for (int c = 0; c < m.n_cells(); ++c) {
    const int first = m.cells[c].fluid.begin, last = m.cells[c].fluid.end, n = m.cells[c].n_fluid();
    double lp = w.terms[c].transfer.permeability;
    if (faster) {
      const double k_over_lp = rate_max[c] * (w.wall_area[c] / n);
      const double cap = k_over_lp > 0 ? 0.5 / (k_over_lp * lp * m.dt) : m.p.relaxation_permeability_factor;
      lp *= std::max(1.0, std::min(m.p.relaxation_permeability_factor, cap));
    }
    const double coef = law::MassTransfer::coefficient(w.wall_area[c], lp, n);
    const double gauge_offset = traction ? gauge_reference(m, s.cells[c]) : 0.0, osmotic = s.cells[c].osmotic;
    if (!w.terms[c].mass_transfer || s.cells[c].holds_water) {
#pragma omp for schedule(static) nowait
      for (int i = first; i < last; ++i) w.dmass[i] = 0.0;
      continue;
    }
#pragma omp for schedule(static) nowait
    for (int i = first; i < last; ++i) {
      const double dm = law::MassTransfer::mass_rate(coef, rho[i], w.pressure[i] + gauge_offset, osmotic);
      w.dmass[i] = dm;
      w.drho[i] += law::MassTransfer::density_rate(rho[i], s.mass[i], dm);
    }
  }
  team.sync();
}

/// Every force and rate: called by every thread of the team (compute_forces_in_team).
void force_phases(const PhaseArgs& a, const Team& team) {
  const Model& m = a.m;
  const State& s = a.s;
  Workspace& w = a.w;
  const int nf = s.n_fluid(), nv = s.n_wall();
  // thread 0 times the phases, after the barrier that ends each
  const bool timer = team.rank == 0;
  auto t0 = Clock::now();
  auto lap = [&](double& phase) {
    if (timer) {
      phase += seconds_since(t0);
      t0 = Clock::now();
    }
  };
  fluid_pressure(m, s, w, a.sph, team);
  if (!a.sph || !a.transfer) {  // the rates no phase below writes
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nf; ++i) {
      if (!a.sph) {
        w.af[i] = Vec3{};
        w.drho[i] = 0.0;
      }
      if (!a.transfer) w.dmass[i] = 0.0;
    }
    team.sync();
  }
  if (a.sph) fluid_fluid(m, s, w, team);
  if (a.images) wall_image_forces(m, s, w, team, image_force_sums);
  lap(w.times.sph);
  if (a.coupling) wall_fluid(m, s, w, team);
  lap(w.times.coupling);
  triangle_area_vectors(m, s, w, team);
  if (a.sw.wall) {
    wall_internal(m, s, w, a.imposed, a.sw, team);
  } else {
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nv; ++i) w.fw[i] = Vec3{};
    team.sync();
  }
  if (a.tissue) tissue_forces(m, s, w, a.sw, team);
  lap(w.times.wall);
  if (a.transfer) mass_transfer(m, s, w, w.team_shared.transfer_rate_max, team);
  lap(w.times.transfer);
}
