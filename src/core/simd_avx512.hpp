// AVX-512 batches: Batch<double, 8, Avx512> and Batch<float, 16, Avx512>, one 512-bit register
// each, with the semantics of the generic batches in core/simd.hpp lane for lane (each operation
// is the IEEE operation of the scalar code; none fuses a multiply and an add).
//
// Everything here is compiled for AVX-512 (the x86-64-v4 subset) whatever the including file's
// target, and may only run where the CPU has it: the force kernels' AVX-512 copy
// (physics/forces.cpp) is the only user, chosen at run time (core/isa.hpp).
#pragma once
#include "core/simd.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#define CELLDRY_HAVE_AVX512_BATCHES 1
#include <immintrin.h>

#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw,avx512cd")

namespace celldry::simd {

// What the AVX-512 batches add to CELLDRY_SIMD_ARITHMETIC: the comparison into a mask register
// and the masked move and add.
#define CELLDRY_AVX512_LANEWISE(T, N, SFX)                                                                 \
  CELLDRY_SIMD_ARITHMETIC(T, N, _mm512, SFX)                                                             \
  CELLDRY_INLINE friend mask_type operator<(Batch a, Batch b) {                                          \
    return {_mm512_cmp_##SFX##_mask(a.v, b.v, _CMP_LT_OQ)};                                              \
  }                                                                                                      \
  CELLDRY_INLINE friend Batch select(mask_type m, Batch a, Batch b) {                                    \
    return {_mm512_mask_mov_##SFX(b.v, m.m, a.v)};                                                       \
  }                                                                                                      \
  CELLDRY_INLINE friend Batch masked_add(Batch acc, mask_type m, Batch x) {                              \
    return {_mm512_mask_add_##SFX(acc.v, m.m, acc.v, x.v)};                                              \
  }

// The masks' and, or and and-not (!a && b), on the mask registers' bits, and whether any is set.
#define CELLDRY_AVX512_MASK_LOGIC(M, K)                                                                  \
  CELLDRY_INLINE friend M operator&(M a, M b) { return {static_cast<K>(a.m & b.m)}; }                   \
  CELLDRY_INLINE friend M operator|(M a, M b) { return {static_cast<K>(a.m | b.m)}; }                   \
  CELLDRY_INLINE friend M andnot(M a, M b) { return {static_cast<K>(~a.m & b.m)}; }                   \
  CELLDRY_INLINE friend bool any(M a) { return a.m != 0; }

template <>
struct Mask<double, 8, Avx512> {
  __mmask8 m;
  CELLDRY_INLINE bool lane(int l) const { return (m >> l) & 1; }
  CELLDRY_AVX512_MASK_LOGIC(Mask, __mmask8)
};

template <>
struct Batch<double, 8, Avx512> {
  static constexpr int lanes = 8;
  using value_type = double;
  using mask_type = Mask<double, 8, Avx512>;
  __m512d v;

  CELLDRY_AVX512_LANEWISE(double, 8, pd)
  CELLDRY_INLINE static mask_type counts_above(const int* count, int k) {
    return {_mm256_cmpgt_epi32_mask(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(count)), _mm256_set1_epi32(k))};
  }
  // eight scalar loads, not a gather instruction (docs/performance.md)
  CELLDRY_INLINE static Batch gather(const double* base, const int* index) {
    return {_mm512_setr_pd(base[index[0]], base[index[1]], base[index[2]], base[index[3]], base[index[4]],
                           base[index[5]], base[index[6]], base[index[7]])};
  }
  /// The eight records (one 64-byte line each) loaded whole and transposed with 24 shuffles.
  CELLDRY_INLINE static void gather_records(const double* records, const int* index, Batch out[8]) {
    __m512d row[8], t1[8], t2[8];
    for (int l = 0; l < 8; ++l) row[l] = _mm512_load_pd(records + 8 * static_cast<std::ptrdiff_t>(index[l]));
    // t1[p] = fields 0 2 4 6 of lanes p, p+1; t1[p+1] = fields 1 3 5 7
    for (int p = 0; p < 8; p += 2) t1[p] = _mm512_unpacklo_pd(row[p], row[p + 1]), t1[p + 1] = _mm512_unpackhi_pd(row[p], row[p + 1]);
    const __m512i lo2 = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), hi2 = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    for (int p = 0; p < 8; p += 4)
      for (int odd = 0; odd < 2; ++odd) {
        t2[p + 2 * odd] = _mm512_permutex2var_pd(t1[p + odd], lo2, t1[p + 2 + odd]);
        t2[p + 2 * odd + 1] = _mm512_permutex2var_pd(t1[p + odd], hi2, t1[p + 2 + odd]);
      }
    // t2[p + 0..3] (lanes p..p+3, in each half): fields (0,4), (2,6), (1,5), (3,7)
    const __m512i lo4 = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11), hi4 = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
    constexpr int first_field[4] = {0, 2, 1, 3};
    for (int q = 0; q < 4; ++q) {
      out[first_field[q]].v = _mm512_permutex2var_pd(t2[q], lo4, t2[q + 4]);
      out[first_field[q] + 4].v = _mm512_permutex2var_pd(t2[q], hi4, t2[q + 4]);
    }
  }
  /// Each Vec3 one masked 256-bit load (the fourth double is not read, so nothing past an
  /// array's end is), transposed with six shuffles.
  CELLDRY_INLINE static void gather_vec3(const Vec3* v, const int* index, int stride, Batch out[3]) {
    const auto two = [&](int l) {
      return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_maskz_loadu_pd(0x7, &v[index[l * stride]].x)),
                                _mm256_maskz_loadu_pd(0x7, &v[index[(l + 1) * stride]].x), 1);
    };
    const __m512d r01 = two(0), r23 = two(2), r45 = two(4), r67 = two(6);  // [x y z 0] of lanes l, l+1
    const __m512i xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13), z0 = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
    const __m512d xy03 = _mm512_permutex2var_pd(r01, xy, r23), xy47 = _mm512_permutex2var_pd(r45, xy, r67);
    const __m512d z03 = _mm512_permutex2var_pd(r01, z0, r23), z47 = _mm512_permutex2var_pd(r45, z0, r67);
    out[0].v = _mm512_shuffle_f64x2(xy03, xy47, 0x44);
    out[1].v = _mm512_shuffle_f64x2(xy03, xy47, 0xEE);
    out[2].v = _mm512_shuffle_f64x2(z03, z47, 0x44);
  }
};

template <>
struct Mask<float, 16, Avx512> {
  __mmask16 m;
  CELLDRY_INLINE bool lane(int l) const { return (m >> l) & 1; }
  CELLDRY_AVX512_MASK_LOGIC(Mask, __mmask16)
};

template <>
struct Batch<float, 16, Avx512> {
  static constexpr int lanes = 16;
  using value_type = float;
  using mask_type = Mask<float, 16, Avx512>;
  __m512 v;

  CELLDRY_AVX512_LANEWISE(float, 16, ps)
  CELLDRY_INLINE static mask_type counts_above(const int* count, int k) {
    return {_mm512_cmpgt_epi32_mask(_mm512_loadu_si512(count), _mm512_set1_epi32(k))};
  }
  CELLDRY_INLINE static Batch gather(const float* base, const int* index) {
    return {_mm512_setr_ps(base[index[0]], base[index[1]], base[index[2]], base[index[3]], base[index[4]], base[index[5]],
                           base[index[6]], base[index[7]], base[index[8]], base[index[9]], base[index[10]],
                           base[index[11]], base[index[12]], base[index[13]], base[index[14]], base[index[15]])};
  }
  /// Sixteen 32-byte records, loaded in pairs (lane l low, lane l + 8 high) and transposed as
  /// two 8 x 8 blocks side by side.
  CELLDRY_INLINE static void gather_records(const float* records, const int* index, Batch out[8]) {
    __m512 r[8], t[8], u[8];
    for (int l = 0; l < 8; ++l)
      r[l] = _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_load_ps(records + 8 * static_cast<std::ptrdiff_t>(index[l]))),
                                _mm256_load_ps(records + 8 * static_cast<std::ptrdiff_t>(index[l + 8])), 1);
    for (int p = 0; p < 8; p += 2) t[p] = _mm512_unpacklo_ps(r[p], r[p + 1]), t[p + 1] = _mm512_unpackhi_ps(r[p], r[p + 1]);
    for (int p = 0; p < 8; p += 4) {
      u[p] = _mm512_shuffle_ps(t[p], t[p + 2], 0x44);
      u[p + 1] = _mm512_shuffle_ps(t[p], t[p + 2], 0xEE);
      u[p + 2] = _mm512_shuffle_ps(t[p + 1], t[p + 3], 0x44);
      u[p + 3] = _mm512_shuffle_ps(t[p + 1], t[p + 3], 0xEE);
    }
    // u[p] (p < 4, of lanes 0-3 and 8-11; p + 4: lanes 4-7 and 12-15) holds fields p and p + 4;
    // the last step takes 128-bit quarters (u0 q0, u4 q0, u0 q2, u4 q2) and (q1, q3)
    const __m512i lo = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    const __m512i hi = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
    for (int f = 0; f < 4; ++f) {
      out[f].v = _mm512_permutex2var_ps(u[f], lo, u[f + 4]);
      out[f + 4].v = _mm512_permutex2var_ps(u[f], hi, u[f + 4]);
    }
  }
};

#undef CELLDRY_AVX512_LANEWISE
#undef CELLDRY_AVX512_MASK_LOGIC

}  // namespace celldry::simd

#pragma GCC pop_options
#endif
