// The force phases: every force and rate of the model for one state (MODEL sections 4 and 5).
// This file is not compiled on its own: src/physics/forces.cpp includes it once per instruction
// set (core/isa.hpp), inside a namespace of that name: baseline, then under
// `#pragma GCC target("avx2")`, then under an AVX-512 target. It therefore includes no headers; it
// sees those of forces.cpp. In the AVX-512 copy CELLDRY_KERNEL_AVX512 is defined, and the parts
// under it (the SPH kernel's eight rows side by side, sixteen in single precision, the triangles'
// area vectors eight at a time, the wall's gather and edge-force stores) replace plain loops with
// intrinsics. All copies give the same result bits (test Forces.IdenticalForEveryKernelInstructionSet).

// The phases below are orphaned worksharing loops (`omp for` without `parallel`): force_phases (at
// the end) opens one parallel region and every thread calls each phase in turn, so a step pays for
// one fork/join instead of one per loop. The loops are `nowait`, and team.sync() (a TeamBarrier,
// which makes no system call, unlike libgomp's barriers) orders the phases wherever an `omp for`
// would have ended with its implicit barrier. Buffers are sized before the region (resizing is not
// thread-safe), and scalars the threads share are passed by reference to variables declared
// outside it.

/// Pressure (P, or the gauge pressure P - P_T when the turgor acts as a wall traction), and the
/// per-particle factors of the SPH sums, P/rho^2 and 1/rho.
void fluid_pressure(const Model& m, const State& s, Workspace& w, double gauge_offset, bool sph, const Team& team) {
  const int n = s.n_fluid();
  const bool single = sph && m.p.sph_precision == SphPrecision::single_precision;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    const double P =
        law::tait_pressure(s.rho[i], m.p.density, m.p.compression_modulus, m.p.eos_exponent, s.turgor) - gauge_offset;
    w.pressure[i] = P;
    if (single) {  // rounded to float from the double values
      const double ir = 1.0 / s.rho[i];
      const auto f = [](double x) { return static_cast<float>(x); };
      w.fluid_record_single[i] = {{f(s.xf[i].x), f(s.xf[i].y), f(s.xf[i].z), f(P * ir * ir), f(s.vf[i].x), f(s.vf[i].y),
                                   f(s.vf[i].z), f(ir)}};
      w.mass_single[i] = f(s.mass[i]);
    } else if (sph) {
      const double ir = 1.0 / s.rho[i];
#ifdef CELLDRY_KERNEL_AVX512
      w.fluid_record[i] = {{s.xf[i].x, s.xf[i].y, s.xf[i].z, P * ir * ir, s.vf[i].x, s.vf[i].y, s.vf[i].z, ir}};
#else
      w.inv_rho[i] = ir;
      w.p_over_rho2[i] = P * ir * ir;
#endif
    }
  }
  team.sync();
}

#ifdef CELLDRY_KERNEL_AVX512
/// The pairs of one group of rows (NeighbourLists::ff_slot_j) side by side, one row per lane of
/// an AVX-512 vector: step k takes the k-th pair of each row. Each lane does, in the same order,
/// the IEEE operations of the scalar code below (no contraction into FMA: -ffp-contract=off, and
/// no intrinsic here fuses), and adds its pair to its own row's sums in list order; lanes past a
/// row's end are masked out. So the results equal those of one row at a time, bit for bit.
void fluid_fluid_group(int g, int n, const law::CubicSpline::Derivative& dW, double two_mu, const State& s,
                       Workspace& w) {
  constexpr int G = NeighbourLists::kLanes;
  static_assert(G == 8, "one AVX-512 vector of doubles per group");
  const auto& L = w.lists;
  const double* X = &s.xf[0].x;
  const double* V = &s.vf[0].x;
  const int base = L.ff_group_offset[g], longest = (L.ff_group_offset[g + 1] - base) / G;
  alignas(64) double xi[3][G], vi[3][G], pi_rho2[G], visc_i[G], mi[G];
  alignas(32) int length[G];
  for (int lane = 0; lane < G; ++lane) {
    const int i = std::min(g * G + lane, n - 1);  // lanes past the last row repeat it, with no pairs
    for (int c = 0; c < 3; ++c) xi[c][lane] = X[3 * i + c], vi[c][lane] = V[3 * i + c];
    pi_rho2[lane] = w.fluid_record[i].v[3];  // P/rho^2 (FluidRecord's fields)
    visc_i[lane] = two_mu * w.fluid_record[i].v[7];  // 1/rho
    mi[lane] = s.mass[i];
    length[lane] = g * G + lane < n ? L.ff_offset[i + 1] - L.ff_offset[i] : 0;
  }
  const __m512d xix = _mm512_load_pd(xi[0]), xiy = _mm512_load_pd(xi[1]), xiz = _mm512_load_pd(xi[2]);
  const __m512d vix = _mm512_load_pd(vi[0]), viy = _mm512_load_pd(vi[1]), viz = _mm512_load_pd(vi[2]);
  const __m512d pi = _mm512_load_pd(pi_rho2), visc = _mm512_load_pd(visc_i), m_i = _mm512_load_pd(mi);
  const __m256i len = _mm256_load_si256(reinterpret_cast<const __m256i*>(length));
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0), two = _mm512_set1_pd(2.0),
                half = _mm512_set1_pd(0.5), inv_h = _mm512_set1_pd(dW.inv_h), coef = _mm512_set1_pd(dW.c),
                support2 = _mm512_set1_pd(dW.support2);
  __m512d ax = zero, ay = zero, az = zero, drho = zero;
  // per step, the eight second particles' records (FluidRecord), one vector each, are transposed
  // into one vector per field: lane l of field c is field c of lane l's particle; the masses are
  // eight scalar loads (a gather instruction was slower here: 0.319 against 0.329 ms per step)
  const __m512i lo2 = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), hi2 = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512i lo4 = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11), hi4 = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  const double* rec = w.fluid_record[0].v;
  for (int k = 0; k < longest; ++k) {
    const int s0 = base + k * G;
    const __mmask8 pair = _mm256_cmpgt_epi32_mask(len, _mm256_set1_epi32(k));
    const int* js = &L.ff_slot_j[s0];
    __m512d row[G];
    for (int lane = 0; lane < G; ++lane) row[lane] = _mm512_load_pd(rec + 8 * static_cast<std::ptrdiff_t>(js[lane]));
    __m512d t1[G], t2[G];
    for (int p = 0; p < G; p += 2) t1[p] = _mm512_unpacklo_pd(row[p], row[p + 1]), t1[p + 1] = _mm512_unpackhi_pd(row[p], row[p + 1]);
    // t1[p] = fields 0 2 4 6 of lanes p, p+1; t1[p+1] = fields 1 3 5 7
    for (int p = 0; p < G; p += 4)
      for (int odd = 0; odd < 2; ++odd) {
        t2[p + 2 * odd] = _mm512_permutex2var_pd(t1[p + odd], lo2, t1[p + 2 + odd]);
        t2[p + 2 * odd + 1] = _mm512_permutex2var_pd(t1[p + odd], hi2, t1[p + 2 + odd]);
      }
    // t2[p + 0..3] (lanes p..p+3, in each half): fields (0,4), (2,6), (1,5), (3,7)
    const __m512d xj = _mm512_permutex2var_pd(t2[0], lo4, t2[4]), vxj = _mm512_permutex2var_pd(t2[0], hi4, t2[4]);
    const __m512d zj = _mm512_permutex2var_pd(t2[1], lo4, t2[5]), vzj = _mm512_permutex2var_pd(t2[1], hi4, t2[5]);
    const __m512d yj = _mm512_permutex2var_pd(t2[2], lo4, t2[6]), vyj = _mm512_permutex2var_pd(t2[2], hi4, t2[6]);
    const __m512d pr2j = _mm512_permutex2var_pd(t2[3], lo4, t2[7]), irj = _mm512_permutex2var_pd(t2[3], hi4, t2[7]);
    const __m512d dx = _mm512_sub_pd(xix, xj), dy = _mm512_sub_pd(xiy, yj), dz = _mm512_sub_pd(xiz, zj);
    // padding lanes (the row's own particle: r^2 = 0) take r^2 = (2h)^2 instead, so that they
    // compute F = 0 and form no 0/0 (a run with floating-point exceptions trapped would stop there)
    const __m512d r2 = _mm512_mask_mov_pd(
        support2, pair,
        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz)));
    // F = dW.over_r(r2)
    const __m512d r = _mm512_sqrt_pd(r2);
    const __m512d q = _mm512_mul_pd(r, inv_h);
    const __m512d t = _mm512_max_pd(_mm512_sub_pd(two, q), zero), u = _mm512_max_pd(_mm512_sub_pd(one, q), zero);
    const __m512d f = _mm512_div_pd(
        _mm512_mul_pd(coef, _mm512_sub_pd(_mm512_mul_pd(_mm512_mul_pd(two, u), u), _mm512_mul_pd(_mm512_mul_pd(half, t), t))), r);
    const __m512d F = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(r2, support2, _CMP_LT_OQ), f);
    const __m512d gx = _mm512_mul_pd(dx, F), gy = _mm512_mul_pd(dy, F), gz = _mm512_mul_pd(dz, F);
    const __m512d vx = _mm512_sub_pd(vix, vxj), vy = _mm512_sub_pd(viy, vyj), vz = _mm512_sub_pd(viz, vzj);
    const __m512d a = _mm512_mul_pd(_mm512_mul_pd(visc, irj), F);
    const __m512d b = _mm512_add_pd(pi, pr2j);
    const __m512d cx = _mm512_sub_pd(_mm512_mul_pd(vx, a), _mm512_mul_pd(gx, b));
    const __m512d cy = _mm512_sub_pd(_mm512_mul_pd(vy, a), _mm512_mul_pd(gy, b));
    const __m512d cz = _mm512_sub_pd(_mm512_mul_pd(vz, a), _mm512_mul_pd(gz, b));
    const __m512d sv = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(vx, gx), _mm512_mul_pd(vy, gy)), _mm512_mul_pd(vz, gz));
    const auto mass_of = [&](int lane) { return s.mass[js[lane]]; };
    const __m512d mj = _mm512_setr_pd(mass_of(0), mass_of(1), mass_of(2), mass_of(3), mass_of(4), mass_of(5), mass_of(6), mass_of(7));
    ax = _mm512_mask_add_pd(ax, pair, ax, _mm512_mul_pd(cx, mj));
    ay = _mm512_mask_add_pd(ay, pair, ay, _mm512_mul_pd(cy, mj));
    az = _mm512_mask_add_pd(az, pair, az, _mm512_mul_pd(cz, mj));
    drho = _mm512_mask_add_pd(drho, pair, drho, _mm512_mul_pd(sv, mj));
    // kept for the pair's second particle (padding slots are never read)
    _mm512_storeu_pd(&w.ff_second_acc[0][s0], _mm512_mul_pd(cx, m_i));
    _mm512_storeu_pd(&w.ff_second_acc[1][s0], _mm512_mul_pd(cy, m_i));
    _mm512_storeu_pd(&w.ff_second_acc[2][s0], _mm512_mul_pd(cz, m_i));
    _mm512_storeu_pd(&w.ff_second_drho[s0], _mm512_mul_pd(sv, m_i));
  }
  alignas(64) double out[4][G];
  _mm512_store_pd(out[0], ax);
  _mm512_store_pd(out[1], ay);
  _mm512_store_pd(out[2], az);
  _mm512_store_pd(out[3], drho);
  for (int lane = 0; lane < G && g * G + lane < n; ++lane) {
    w.af[g * G + lane] = Vec3{out[0][lane], out[1][lane], out[2][lane]};
    w.drho[g * G + lane] = out[3][lane];
  }
}

/// x, y and z (out[0..2], lane l) of the eight Vec3 v[index[l * stride]], l = 0..7. Each is one
/// masked 256-bit load (the fourth double is not read, so nothing past an array's end is), and
/// the eight are transposed with six shuffles.
inline void load_eight_vec3(const Vec3* v, const int* index, int stride, __m512d out[3]) {
  const auto two = [&](int l) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_maskz_loadu_pd(0x7, &v[index[l * stride]].x)),
                              _mm256_maskz_loadu_pd(0x7, &v[index[(l + 1) * stride]].x), 1);
  };
  const __m512d r01 = two(0), r23 = two(2), r45 = two(4), r67 = two(6);  // [x y z 0] of lanes l, l+1
  const __m512i xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13), z0 = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
  const __m512d xy03 = _mm512_permutex2var_pd(r01, xy, r23), xy47 = _mm512_permutex2var_pd(r45, xy, r67);  // x of 4 lanes, y of 4
  const __m512d z03 = _mm512_permutex2var_pd(r01, z0, r23), z47 = _mm512_permutex2var_pd(r45, z0, r67);
  out[0] = _mm512_shuffle_f64x2(xy03, xy47, 0x44);
  out[1] = _mm512_shuffle_f64x2(xy03, xy47, 0xEE);
  out[2] = _mm512_shuffle_f64x2(z03, z47, 0x44);
}
#endif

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

/// The second half of the SPH sums: each particle adds, in list order and in double, the rates
/// its pairs left in their slots for it as the second particle (per slot: mi C as x, y, z, and
/// mi S; double or float, by the kernel's precision).
template <class T>
void add_second_particle_rates(const NeighbourLists& L, int n, const T* cx, const T* cy, const T* cz, const T* s,
                               Workspace& w) {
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

/// The cubic spline's (dW/dr)/r and the viscosity factor in float (numerics.sph_precision = single).
struct SingleSph {
  float inv_h, coef, support2, two_mu;
};

#ifdef CELLDRY_KERNEL_AVX512
/// fluid_fluid_group in float, sixteen rows side by side (NeighbourLists::kLanesSingle): each lane
/// does, in the same order, the IEEE float operations of the scalar code in fluid_fluid_single.
/// The sixteen second particles' records (FluidRecordSingle, 32 bytes) are loaded in pairs into
/// one vector each and transposed as two 8 x 8 blocks side by side.
void fluid_fluid_group_single(int g, int n, const SingleSph& k, Workspace& w) {
  constexpr int G = NeighbourLists::kLanesSingle;
  static_assert(G == 16, "one AVX-512 vector of floats per group");
  const auto& L = w.lists;
  const int base = L.ff_group_offset[g], longest = (L.ff_group_offset[g + 1] - base) / G;
  const float* rec = w.fluid_record_single[0].v;
  const float* M = w.mass_single.data();
  alignas(64) float xi[3][G], vi[3][G], pi_rho2[G], visc_i[G], mi[G];
  alignas(64) int length[G];
  for (int lane = 0; lane < G; ++lane) {
    const int i = std::min(g * G + lane, n - 1);  // lanes past the last row repeat it, with no pairs
    const float* r = rec + 8 * static_cast<std::ptrdiff_t>(i);
    for (int c = 0; c < 3; ++c) xi[c][lane] = r[c], vi[c][lane] = r[4 + c];
    pi_rho2[lane] = r[3];
    visc_i[lane] = k.two_mu * r[7];
    mi[lane] = M[i];
    length[lane] = g * G + lane < n ? L.ff_offset[i + 1] - L.ff_offset[i] : 0;
  }
  const __m512 xix = _mm512_load_ps(xi[0]), xiy = _mm512_load_ps(xi[1]), xiz = _mm512_load_ps(xi[2]);
  const __m512 vix = _mm512_load_ps(vi[0]), viy = _mm512_load_ps(vi[1]), viz = _mm512_load_ps(vi[2]);
  const __m512 pi = _mm512_load_ps(pi_rho2), visc = _mm512_load_ps(visc_i), m_i = _mm512_load_ps(mi);
  const __m512i len = _mm512_load_si512(length);
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f), two = _mm512_set1_ps(2.0f),
               half = _mm512_set1_ps(0.5f), inv_h = _mm512_set1_ps(k.inv_h), coef = _mm512_set1_ps(k.coef),
               support2 = _mm512_set1_ps(k.support2);
  __m512 ax = zero, ay = zero, az = zero, drho = zero;
  // the last step of the transposes: 128-bit quarters (u0 q0, u4 q0, u0 q2, u4 q2) and (q1, q3)
  const __m512i lo = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
  const __m512i hi = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
  for (int step = 0; step < longest; ++step) {
    const int s0 = base + step * G;
    const __mmask16 pair = _mm512_cmpgt_epi32_mask(len, _mm512_set1_epi32(step));
    const int* js = &L.ff_slot_j[s0];
    // r[l]: lane l's record in the low half, lane l + 8's in the high half
    __m512 r[8], t[8], u[8];
    for (int l = 0; l < 8; ++l)
      r[l] = _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_load_ps(rec + 8 * static_cast<std::ptrdiff_t>(js[l]))),
                                _mm256_load_ps(rec + 8 * static_cast<std::ptrdiff_t>(js[l + 8])), 1);
    for (int p = 0; p < 8; p += 2) t[p] = _mm512_unpacklo_ps(r[p], r[p + 1]), t[p + 1] = _mm512_unpackhi_ps(r[p], r[p + 1]);
    for (int p = 0; p < 8; p += 4) {
      u[p] = _mm512_shuffle_ps(t[p], t[p + 2], 0x44);
      u[p + 1] = _mm512_shuffle_ps(t[p], t[p + 2], 0xEE);
      u[p + 2] = _mm512_shuffle_ps(t[p + 1], t[p + 3], 0x44);
      u[p + 3] = _mm512_shuffle_ps(t[p + 1], t[p + 3], 0xEE);
    }
    // u[p] (p < 4, of lanes 0-3 and 8-11; p + 4: lanes 4-7 and 12-15) holds fields p and p + 4
    const __m512 xj = _mm512_permutex2var_ps(u[0], lo, u[4]), vxj = _mm512_permutex2var_ps(u[0], hi, u[4]);
    const __m512 yj = _mm512_permutex2var_ps(u[1], lo, u[5]), vyj = _mm512_permutex2var_ps(u[1], hi, u[5]);
    const __m512 zj = _mm512_permutex2var_ps(u[2], lo, u[6]), vzj = _mm512_permutex2var_ps(u[2], hi, u[6]);
    const __m512 pr2j = _mm512_permutex2var_ps(u[3], lo, u[7]), irj = _mm512_permutex2var_ps(u[3], hi, u[7]);
    const __m512 dx = _mm512_sub_ps(xix, xj), dy = _mm512_sub_ps(xiy, yj), dz = _mm512_sub_ps(xiz, zj);
    // padding lanes take r^2 = (2h)^2: F = 0, and no 0/0
    const __m512 r2 = _mm512_mask_mov_ps(
        support2, pair, _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)), _mm512_mul_ps(dz, dz)));
    const __m512 rr = _mm512_sqrt_ps(r2);
    const __m512 q = _mm512_mul_ps(rr, inv_h);
    const __m512 tq = _mm512_max_ps(_mm512_sub_ps(two, q), zero), uq = _mm512_max_ps(_mm512_sub_ps(one, q), zero);
    const __m512 f = _mm512_div_ps(
        _mm512_mul_ps(coef, _mm512_sub_ps(_mm512_mul_ps(_mm512_mul_ps(two, uq), uq), _mm512_mul_ps(_mm512_mul_ps(half, tq), tq))),
        rr);
    const __m512 F = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(r2, support2, _CMP_LT_OQ), f);
    const __m512 gx = _mm512_mul_ps(dx, F), gy = _mm512_mul_ps(dy, F), gz = _mm512_mul_ps(dz, F);
    const __m512 vx = _mm512_sub_ps(vix, vxj), vy = _mm512_sub_ps(viy, vyj), vz = _mm512_sub_ps(viz, vzj);
    const __m512 a = _mm512_mul_ps(_mm512_mul_ps(visc, irj), F);
    const __m512 b = _mm512_add_ps(pi, pr2j);
    const __m512 cx = _mm512_sub_ps(_mm512_mul_ps(vx, a), _mm512_mul_ps(gx, b));
    const __m512 cy = _mm512_sub_ps(_mm512_mul_ps(vy, a), _mm512_mul_ps(gy, b));
    const __m512 cz = _mm512_sub_ps(_mm512_mul_ps(vz, a), _mm512_mul_ps(gz, b));
    const __m512 sv = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(vx, gx), _mm512_mul_ps(vy, gy)), _mm512_mul_ps(vz, gz));
    const __m512 mj = _mm512_setr_ps(M[js[0]], M[js[1]], M[js[2]], M[js[3]], M[js[4]], M[js[5]], M[js[6]], M[js[7]],
                                     M[js[8]], M[js[9]], M[js[10]], M[js[11]], M[js[12]], M[js[13]], M[js[14]], M[js[15]]);
    ax = _mm512_mask_add_ps(ax, pair, ax, _mm512_mul_ps(cx, mj));
    ay = _mm512_mask_add_ps(ay, pair, ay, _mm512_mul_ps(cy, mj));
    az = _mm512_mask_add_ps(az, pair, az, _mm512_mul_ps(cz, mj));
    drho = _mm512_mask_add_ps(drho, pair, drho, _mm512_mul_ps(sv, mj));
    _mm512_storeu_ps(&w.ff_second_single[0][s0], _mm512_mul_ps(cx, m_i));
    _mm512_storeu_ps(&w.ff_second_single[1][s0], _mm512_mul_ps(cy, m_i));
    _mm512_storeu_ps(&w.ff_second_single[2][s0], _mm512_mul_ps(cz, m_i));
    _mm512_storeu_ps(&w.ff_second_single[3][s0], _mm512_mul_ps(sv, m_i));
  }
  alignas(64) float out[4][G];
  _mm512_store_ps(out[0], ax);
  _mm512_store_ps(out[1], ay);
  _mm512_store_ps(out[2], az);
  _mm512_store_ps(out[3], drho);
  for (int lane = 0; lane < G && g * G + lane < n; ++lane) {
    w.af[g * G + lane] = Vec3{out[0][lane], out[1][lane], out[2][lane]};
    w.drho[g * G + lane] = out[3][lane];
  }
}
#endif

/// fluid_fluid for numerics.sph_precision = single: the same pair terms, each computed in float
/// from the particles' values rounded to float (FluidRecordSingle), and added up in float over a
/// row's pairs in list order; the rows' sums and the second particles' gather are then added in
/// double. The slot layout has 16 lanes for every instruction set, and every copy does the same
/// float operations in the same order, so the results are the same bits for each (and any
/// thread count).
void fluid_fluid_single(const Model& m, const State& s, Workspace& w, const Team& team) {
  const int n = s.n_fluid();
  const auto& L = w.lists;
  const law::CubicSpline::Derivative dW{s.h};
  const SingleSph k{static_cast<float>(dW.inv_h), static_cast<float>(dW.c), static_cast<float>(dW.support2),
                    static_cast<float>(2.0 * m.p.viscosity)};
  const int G = L.lanes;
  const int n_groups = (n + G - 1) / G;
  const auto [g_lo, g_hi] = my_row_groups(L, n_groups, team);
  // per slot: mi C (x, y, z), mi S
  float* const C[4] = {w.ff_second_single[0].data(), w.ff_second_single[1].data(), w.ff_second_single[2].data(),
                       w.ff_second_single[3].data()};
#ifdef CELLDRY_KERNEL_AVX512
  for (int g = g_lo; g < g_hi; ++g) fluid_fluid_group_single(g, n, k, w);
#else
  const FluidRecordSingle* rec = w.fluid_record_single.data();
  const float* M = w.mass_single.data();
  const int row_lo = std::min(n, g_lo * G), row_hi = std::min(n, g_hi * G);
  for (int i = row_lo; i < row_hi; ++i) {
    const float* ri = rec[i].v;
    const float pi = ri[3], visc = k.two_mu * ri[7], mi = M[i];
    float ax = 0, ay = 0, az = 0, drho = 0;
    const int lane = i % G, slot0 = L.ff_group_offset[i / G] + lane;  // the row's k-th pair: slot0 + k G
    for (int e = L.ff_offset[i], slot = slot0; e < L.ff_offset[i + 1]; ++e, slot += G) {
      const int j = L.ff[e];
      const float* rj = rec[j].v;
      const float dx = ri[0] - rj[0], dy = ri[1] - rj[1], dz = ri[2] - rj[2];
      const float r2 = dx * dx + dy * dy + dz * dz;
      // F = (dW/dr)/r, as law::CubicSpline::Derivative::over_r
      const float r = std::sqrt(r2);
      const float q = r * k.inv_h;
      const float t = std::max(0.0f, 2.0f - q), u = std::max(0.0f, 1.0f - q);
      const float f = k.coef * (2.0f * u * u - 0.5f * t * t) / r;
      const float F = r2 < k.support2 ? f : 0.0f;
      const float gx = dx * F, gy = dy * F, gz = dz * F;
      const float vx = ri[4] - rj[4], vy = ri[5] - rj[5], vz = ri[6] - rj[6];
      const float a = visc * rj[7] * F;
      const float b = pi + rj[3];
      const float cx = vx * a - gx * b, cy = vy * a - gy * b, cz = vz * a - gz * b;
      const float sv = vx * gx + vy * gy + vz * gz;
      const float mj = M[j];
      ax += cx * mj;
      ay += cy * mj;
      az += cz * mj;
      drho += sv * mj;
      C[0][slot] = cx * mi;
      C[1][slot] = cy * mi;
      C[2][slot] = cz * mi;
      C[3][slot] = sv * mi;
    }
    w.af[i] = Vec3{ax, ay, az};
    w.drho[i] = drho;
  }
#endif
  team.sync();
  // then those in which i is second
  add_second_particle_rates(L, n, C[0], C[1], C[2], C[3], w);
  team.sync();
}

void fluid_fluid(const Model& m, const State& s, Workspace& w, const Team& team) {
  if (m.p.sph_precision == SphPrecision::single_precision) return fluid_fluid_single(m, s, w, team);
  const int n = s.n_fluid();
  const double two_mu = 2.0 * m.p.viscosity;
  const auto& L = w.lists;
  // every pair once (half list): with gradW = rij F and vij = vi - vj,
  //   C = -gradW (Pi/rhoi^2 + Pj/rhoj^2) + vij 2 mu F / (rhoi rhoj),  S = vij . gradW;
  //   dvi/dt += mj C, dvj/dt -= mi C, drhoi/dt += mj S, drhoj/dt += mi S
  const law::CubicSpline::Derivative dW{s.h};
  auto& C = w.ff_second_acc;
  auto& S = w.ff_second_drho;
  // First the pairs in which i is first. Row i adds up its own pairs in list order, and keeps
  // mi C and mi S in the pair's slot (NeighbourLists::ff_slot_j) for the second particle. Each
  // thread takes one block of row groups holding an equal share of the slots; the pair values do
  // not depend on who computes them.
  constexpr int G = NeighbourLists::kLanes;
  const int n_groups = (n + G - 1) / G;
  const auto [g_lo, g_hi] = my_row_groups(L, n_groups, team);
#ifdef CELLDRY_KERNEL_AVX512
  for (int g = g_lo; g < g_hi; ++g) fluid_fluid_group(g, n, dW, two_mu, s, w);
#else
  const auto& pr2 = w.p_over_rho2;
  const auto& inv_rho = w.inv_rho;
  const int row_lo = std::min(n, g_lo * G), row_hi = std::min(n, g_hi * G);
  // one row at a time, in three passes over the block's pairs, so that the square root and the
  // division run in a loop without gathers, which the compiler vectorises:
  // 1. r^2 (in F)
  auto& F = w.ff_pair_scratch;
  for (int i = row_lo; i < row_hi; ++i) {
    const Vec3 xi = s.xf[i];
    for (int e = L.ff_offset[i]; e < L.ff_offset[i + 1]; ++e) F[e] = norm2(xi - s.xf[L.ff[e]]);
  }
  // 2. F = (dW/dr)/r; 0 beyond the support 2h
  {
    double* __restrict f = F.data();
    const int e_hi = L.ff_offset[row_hi];
    for (int e = L.ff_offset[row_lo]; e < e_hi; ++e) f[e] = dW.over_r(f[e]);
  }
  // 3. the pair values
  for (int i = row_lo; i < row_hi; ++i) {
    const Vec3 xi = s.xf[i];
    const double pi_rho2 = pr2[i];
    const double visc_i = two_mu * inv_rho[i];
    const Vec3 vi = s.vf[i];
    const double mi = s.mass[i];
    Vec3 acc{};
    double drho = 0;
    // the row's k-th pair is in slot base + k G + lane
    const int lane = i % G, slot0 = L.ff_group_offset[i / G] + lane;
    for (int e = L.ff_offset[i], slot = slot0; e < L.ff_offset[i + 1]; ++e, slot += G) {
      const int j = L.ff[e];
      const Vec3 gradW = (xi - s.xf[j]) * F[e];
      const Vec3 vij = vi - s.vf[j];
      const Vec3 c = vij * (visc_i * inv_rho[j] * F[e]) - gradW * (pi_rho2 + pr2[j]);
      const double sv = dot(vij, gradW);
      const double mj = s.mass[j];
      acc += c * mj;
      drho += sv * mj;
      C[0][slot] = c.x * mi;
      C[1][slot] = c.y * mi;
      C[2][slot] = c.z * mi;
      S[slot] = sv * mi;
    }
    w.af[i] = acc;
    w.drho[i] = drho;
  }
#endif
  team.sync();
  // then those in which i is second
  add_second_particle_rates(L, n, C[0].data(), C[1].data(), C[2].data(), S.data(), w);
  team.sync();
}

void wall_fluid(const Model& m, const State& s, Workspace& w, const Team& team) {
  const law::WallFluidLJ lj{m.r0, m.rcut, m.f0_rep, m.f0_att};
  const auto& L = w.lists;
  auto& fp = w.fs_pair_force;
  // on fluid particles: each pair once, kept for the sites; only the particles with pairs
  const int nrows = static_cast<int>(L.fs_rows.size());
#pragma omp for schedule(static) nowait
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

/// Area vector (outward normal times area) of every wall triangle, and their total area.
void triangle_area_vectors(const Model& m, const State& s, Workspace& w, const Team& team) {
  const int nt = static_cast<int>(m.top.triangles.size());
  int k_vector = 0;  // the triangles before it are done eight at a time
#ifdef CELLDRY_KERNEL_AVX512
  // the same operations as the loop below, lane by lane: cross(b - a, c - a) * 0.5 and its norm
  k_vector = nt / 8 * 8;
#pragma omp for schedule(static) nowait
  for (int block = 0; block < nt / 8; ++block) {
    const int k = 8 * block;
    const int* corners = m.top.triangles[k].data();  // 3 vertices per triangle, 8 triangles
    __m512d a[3], b[3], c[3];
    load_eight_vec3(s.xw.data(), corners, 3, a);
    load_eight_vec3(s.xw.data(), corners + 1, 3, b);
    load_eight_vec3(s.xw.data(), corners + 2, 3, c);
    __m512d e1[3], e2[3];
    for (int d = 0; d < 3; ++d) e1[d] = _mm512_sub_pd(b[d], a[d]), e2[d] = _mm512_sub_pd(c[d], a[d]);
    const __m512d half = _mm512_set1_pd(0.5);
    const __m512d nx = _mm512_mul_pd(_mm512_sub_pd(_mm512_mul_pd(e1[1], e2[2]), _mm512_mul_pd(e1[2], e2[1])), half);
    const __m512d ny = _mm512_mul_pd(_mm512_sub_pd(_mm512_mul_pd(e1[2], e2[0]), _mm512_mul_pd(e1[0], e2[2])), half);
    const __m512d nz = _mm512_mul_pd(_mm512_sub_pd(_mm512_mul_pd(e1[0], e2[1]), _mm512_mul_pd(e1[1], e2[0])), half);
    _mm512_storeu_pd(&w.tri_area[k], _mm512_sqrt_pd(_mm512_add_pd(
                                          _mm512_add_pd(_mm512_mul_pd(nx, nx), _mm512_mul_pd(ny, ny)), _mm512_mul_pd(nz, nz))));
    alignas(64) double n[3][8];
    _mm512_store_pd(n[0], nx), _mm512_store_pd(n[1], ny), _mm512_store_pd(n[2], nz);
    for (int l = 0; l < 8; ++l) w.tri_area_vector[k + l] = Vec3{n[0][l], n[1][l], n[2][l]};
  }
#endif
#pragma omp for schedule(static) nowait
  for (int k = k_vector; k < nt; ++k) {
    const auto& t = m.top.triangles[k];
    w.tri_area_vector[k] = cross(s.xw[t[1]] - s.xw[t[0]], s.xw[t[2]] - s.xw[t[0]]) * 0.5;
    w.tri_area[k] = norm(w.tri_area_vector[k]);
  }
  team.sync();
  // the total in triangle order, each thread its block in turn: the same sum for any team size
  team.in_rank_order(nt, [&](int lo, int hi) {
    double a = team.rank == 0 ? 0.0 : w.wall_area;
    for (int k = lo; k < hi; ++k) a += w.tri_area[k];
    w.wall_area = a;
  });
}

void wall_internal(const Model& m, const State& s, Workspace& w, const ImposedPressure& imposed, const Team& team) {
  const auto& top = m.top;
  const int nb = static_cast<int>(top.bonds.size());
  const double gamma = m.p.damping;
  const bool axial = m.p.damping_mode == DampingMode::axial;
  const bool one_sided = m.p.contraction_mode == ContractionMode::one_sided;
  const bool contraction = !s.bond_ref.empty() && s.contraction_factor != 1.0;
  const double kb = m.p.bending_stiffness;
  const bool metric = m.p.bending_length == BendingLength::metric;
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
#pragma omp for schedule(static) nowait
  for (int chunk = 0; chunk < n_chunks; ++chunk) {
    const int k0 = chunk * B, nk = std::min(B, nb - k0);
    // per bond q of the chunk, hinge (a,b,c),(b,a,d): e1 = b - a, e2 = c - a, g2 = d - b, and
    // vab = va - vb; each as x, y, z rows
    double e1[3][B], e2[3][B], g2[3][B], vab[3][B];
    double target[B];    // contraction target length (unused when kc = 0)
    double hinge_l0[B];  // the hinge's length scale: l0, or 1 for the metric Ln
    int q_vector = 0;  // the bonds before it are gathered eight at a time
#ifdef CELLDRY_KERNEL_AVX512
    for (; q_vector + 8 <= nk; q_vector += 8) {
      const int* hg = top.hinges[k0 + q_vector].data();  // 4 vertices per hinge, 8 hinges
      const auto vertices = [&](const std::vector<Vec3>& v, int slot, __m512d out[3]) {
        load_eight_vec3(v.data(), hg + slot, 4, out);
      };
      __m512d xa[3], xb[3], xc[3], xd[3], va[3], vb[3];
      vertices(s.xw, 0, xa), vertices(s.xw, 1, xb), vertices(s.xw, 2, xc), vertices(s.xw, 3, xd);
      vertices(s.vw, 0, va), vertices(s.vw, 1, vb);
      for (int c = 0; c < 3; ++c) {
        _mm512_storeu_pd(&e1[c][q_vector], _mm512_sub_pd(xb[c], xa[c]));
        _mm512_storeu_pd(&e2[c][q_vector], _mm512_sub_pd(xc[c], xa[c]));
        _mm512_storeu_pd(&g2[c][q_vector], _mm512_sub_pd(xd[c], xb[c]));
        _mm512_storeu_pd(&vab[c][q_vector], _mm512_sub_pd(va[c], vb[c]));
      }
    }
#endif
    for (int q = q_vector; q < nk; ++q) {
      const auto& hg = top.hinges[k0 + q];
      const Vec3 xa = s.xw[hg[0]], xb = s.xw[hg[1]];
      const Vec3 d1 = xb - xa, d2 = s.xw[hg[2]] - xa, d3 = s.xw[hg[3]] - xb, dv = s.vw[hg[0]] - s.vw[hg[1]];
      e1[0][q] = d1.x, e1[1][q] = d1.y, e1[2][q] = d1.z;
      e2[0][q] = d2.x, e2[1][q] = d2.y, e2[2][q] = d2.z;
      g2[0][q] = d3.x, g2[1][q] = d3.y, g2[2][q] = d3.z;
      vab[0][q] = dv.x, vab[1][q] = dv.y, vab[2][q] = dv.z;
    }
    for (int q = 0; q < nk; ++q) {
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
    // its midpoint site's wall-fluid force on each, and the hinge's forces on a, b, c and d, into
    // slot s of the bond (edge_force[component][s nb + k])
    double* E[3] = {w.edge_force[0].data(), w.edge_force[1].data(), w.edge_force[2].data()};
    q_vector = 0;
#ifdef CELLDRY_KERNEL_AVX512
    for (; q_vector + 8 <= nk; q_vector += 8) {
      const int k = k0 + q_vector;
      __m512d half_mid[3] = {_mm512_setzero_pd(), _mm512_setzero_pd(), _mm512_setzero_pd()};
      if (mid_sites) {
        alignas(32) int sites_of_bonds[8];
        for (int l = 0; l < 8; ++l) sites_of_bonds[l] = nv + k + l;
        load_eight_vec3(w.fsite.data(), sites_of_bonds, 1, half_mid);
        for (auto& h : half_mid) h = _mm512_mul_pd(h, _mm512_set1_pd(0.5));
      }
      for (int c = 0; c < 3; ++c) {
        const __m512d bond = _mm512_loadu_pd(&fb[c][q_vector]);
        __m512d on_a = _mm512_add_pd(bond, half_mid[c]);
        __m512d on_b = _mm512_add_pd(_mm512_xor_pd(bond, _mm512_set1_pd(-0.0)), half_mid[c]);  // -bond: the sign bit flipped
        __m512d on_c = _mm512_setzero_pd(), on_d = _mm512_setzero_pd();
        if (kb > 0) {
          on_a = _mm512_add_pd(on_a, _mm512_loadu_pd(&fh[c][0][q_vector]));
          on_b = _mm512_add_pd(on_b, _mm512_loadu_pd(&fh[c][1][q_vector]));
          on_c = _mm512_loadu_pd(&fh[c][2][q_vector]);
          on_d = _mm512_loadu_pd(&fh[c][3][q_vector]);
        }
        _mm512_storeu_pd(E[c] + k, on_a);
        _mm512_storeu_pd(E[c] + nb + k, on_b);
        _mm512_storeu_pd(E[c] + 2 * static_cast<std::ptrdiff_t>(nb) + k, on_c);
        _mm512_storeu_pd(E[c] + 3 * static_cast<std::ptrdiff_t>(nb) + k, on_d);
      }
    }
#endif
    for (int q = q_vector; q < nk; ++q) {
      const int k = k0 + q;
      const Vec3 half_mid = mid_sites ? w.fsite[nv + k] * 0.5 : Vec3{};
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
  team.sync();
  // uniform pressure on the triangles: the turgor (wall_traction) and/or an imposed test load;
  // each triangle pushes its vertices with P * (area vector) / 3
  double traction = imposed.active ? imposed.pressure : 0.0;
  if (m.p.turgor_load == TurgorLoad::wall_traction && s.n_fluid() > 0) traction += s.turgor;
  const double third = traction / 3.0;
  // per vertex, in the fixed order of its incidence lists (so the sums do not depend on the thread
  // count): its site's wall-fluid force, its slots in the bonds' edge forces, then its triangles'
  // pressure load
#pragma omp for schedule(static) nowait
  for (int i = 0; i < nv; ++i) {
    Vec3 f = sites ? w.fsite[i] : Vec3{};
    for (int e = top.vertex_hinge_offset[i]; e < top.vertex_hinge_offset[i + 1]; ++e)
      f += Vec3{w.edge_force[0][top.vertex_hinge_slot[e]], w.edge_force[1][top.vertex_hinge_slot[e]],
                w.edge_force[2][top.vertex_hinge_slot[e]]};
    if (traction != 0.0) {
      Vec3 p{};
      for (int e = top.vertex_tri_offset[i]; e < top.vertex_tri_offset[i + 1]; ++e) p += w.tri_area_vector[top.vertex_tri[e]];
      f += p * third;
    }
    w.fw[i] = f;
  }
  team.sync();
}

/// Mass transfer through the wall, dm/dt = -(A_c L_p rho / n_f)(P + Pi); the continuity equation
/// gains (rho/m) dm/dt. `rate_max` is shared by the threads (0 on entry).
void mass_transfer(const Model& m, const State& s, Workspace& w, double gauge_offset, double& rate_max, const Team& team) {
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
    team.sync();
    const double k_over_lp = rate_max * (w.wall_area / nf);
    const double cap = k_over_lp > 0 ? 0.5 / (k_over_lp * m.p.permeability * m.dt) : m.p.relaxation_permeability_factor;
    lp *= std::max(1.0, std::min(m.p.relaxation_permeability_factor, cap));
  }
  const double coef = w.wall_area * lp / nf;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < nf; ++i) {
    const double dm = -coef * s.rho[i] * (w.pressure[i] + gauge_offset + s.osmotic);
    w.dmass[i] = dm;
    w.drho[i] += s.rho[i] / s.mass[i] * dm;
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
  fluid_pressure(m, s, w, a.gauge_offset, a.sph, team);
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
  lap(w.times.sph);
  if (a.coupling) wall_fluid(m, s, w, team);
  lap(w.times.coupling);
  triangle_area_vectors(m, s, w, team);
  if (a.sw.wall) {
    wall_internal(m, s, w, a.imposed, team);
  } else {
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nv; ++i) w.fw[i] = Vec3{};
    team.sync();
  }
  lap(w.times.wall);
  if (a.transfer) mass_transfer(m, s, w, a.gauge_offset, w.team_shared.transfer_rate_max, team);
  lap(w.times.transfer);
}
