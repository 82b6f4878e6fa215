// AVX2 batches: Batch<double, 4, Avx2> and Batch<float, 8, Avx2>, one 256-bit register each, with
// the semantics of the generic batches in core/simd.hpp lane for lane (each operation is the IEEE
// operation of the scalar code; none fuses a multiply and an add). A mask is a register of
// all-ones and all-zeros lanes.
//
// Everything here is compiled for AVX2 whatever the including file's target, and may only run
// where the CPU has it: the force kernels' AVX2 copy (physics/forces.cpp) is the only user, chosen
// at run time (core/isa.hpp).
#pragma once
#include "core/simd.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#define CELLDRY_HAVE_AVX2_BATCHES 1
#include <immintrin.h>

#pragma GCC push_options
#pragma GCC target("avx2")

namespace celldry::simd {

// What the AVX2 batches add to CELLDRY_SIMD_ARITHMETIC: the comparison into an all-ones lane
// mask, and the blend, which takes its second operand where the mask is set.
#define CELLDRY_AVX2_LANEWISE(T, N, SFX)                                                                   \
  CELLDRY_SIMD_ARITHMETIC(T, N, _mm256, SFX)                                                             \
  CELLDRY_INLINE friend mask_type operator<(Batch a, Batch b) { return {_mm256_cmp_##SFX(a.v, b.v, _CMP_LT_OQ)}; } \
  CELLDRY_INLINE friend Batch select(mask_type m, Batch a, Batch b) { return {_mm256_blendv_##SFX(b.v, a.v, m.m)}; } \
  CELLDRY_INLINE friend Batch masked_add(Batch acc, mask_type m, Batch x) {                              \
    return {_mm256_blendv_##SFX(acc.v, _mm256_add_##SFX(acc.v, x.v), m.m)};                              \
  }

// The masks' and, or and and-not (!a && b), bitwise on the all-ones lanes, and whether any is set.
#define CELLDRY_AVX2_MASK_LOGIC(M, SFX)                                                                  \
  CELLDRY_INLINE friend M operator&(M a, M b) { return {_mm256_and_##SFX(a.m, b.m)}; }                  \
  CELLDRY_INLINE friend M operator|(M a, M b) { return {_mm256_or_##SFX(a.m, b.m)}; }                   \
  CELLDRY_INLINE friend M andnot(M a, M b) { return {_mm256_andnot_##SFX(a.m, b.m)}; }                \
  CELLDRY_INLINE friend bool any(M a) { return _mm256_movemask_##SFX(a.m) != 0; }

template <>
struct Mask<double, 4, Avx2> {
  __m256d m;
  CELLDRY_INLINE bool lane(int l) const { return (_mm256_movemask_pd(m) >> l) & 1; }
  CELLDRY_AVX2_MASK_LOGIC(Mask, pd)
};

template <>
struct Batch<double, 4, Avx2> {
  static constexpr int lanes = 4;
  using value_type = double;
  using mask_type = Mask<double, 4, Avx2>;
  __m256d v;

  CELLDRY_AVX2_LANEWISE(double, 4, pd)
  CELLDRY_INLINE static mask_type counts_above(const int* count, int k) {
    const __m128i above = _mm_cmpgt_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(count)), _mm_set1_epi32(k));
    return {_mm256_castsi256_pd(_mm256_cvtepi32_epi64(above))};  // each 32-bit answer widened to its lane
  }
  CELLDRY_INLINE static Batch gather(const double* base, const int* index) {
    return {_mm256_setr_pd(base[index[0]], base[index[1]], base[index[2]], base[index[3]])};
  }
  /// The four records (two 32-byte halves each) loaded whole and transposed as two 4 x 4 blocks.
  CELLDRY_INLINE static void gather_records(const double* records, const int* index, Batch out[8]) {
    for (int half = 0; half < 2; ++half) {
      __m256d r[4];
      for (int l = 0; l < 4; ++l) r[l] = _mm256_load_pd(records + 8 * static_cast<std::ptrdiff_t>(index[l]) + 4 * half);
      const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]), t1 = _mm256_unpackhi_pd(r[0], r[1]);
      const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]), t3 = _mm256_unpackhi_pd(r[2], r[3]);
      out[4 * half + 0].v = _mm256_permute2f128_pd(t0, t2, 0x20);
      out[4 * half + 1].v = _mm256_permute2f128_pd(t1, t3, 0x20);
      out[4 * half + 2].v = _mm256_permute2f128_pd(t0, t2, 0x31);
      out[4 * half + 3].v = _mm256_permute2f128_pd(t1, t3, 0x31);
    }
  }
  CELLDRY_INLINE static void gather_vec3(const Vec3* v, const int* index, int stride, Batch out[3]) {
    const Vec3 &a = v[index[0]], &b = v[index[stride]], &c = v[index[2 * stride]], &d = v[index[3 * stride]];
    out[0].v = _mm256_setr_pd(a.x, b.x, c.x, d.x);
    out[1].v = _mm256_setr_pd(a.y, b.y, c.y, d.y);
    out[2].v = _mm256_setr_pd(a.z, b.z, c.z, d.z);
  }
};

template <>
struct Mask<float, 8, Avx2> {
  __m256 m;
  CELLDRY_INLINE bool lane(int l) const { return (_mm256_movemask_ps(m) >> l) & 1; }
  CELLDRY_AVX2_MASK_LOGIC(Mask, ps)
};

template <>
struct Batch<float, 8, Avx2> {
  static constexpr int lanes = 8;
  using value_type = float;
  using mask_type = Mask<float, 8, Avx2>;
  __m256 v;

  CELLDRY_AVX2_LANEWISE(float, 8, ps)
  CELLDRY_INLINE static mask_type counts_above(const int* count, int k) {
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(count));
    return {_mm256_castsi256_ps(_mm256_cmpgt_epi32(c, _mm256_set1_epi32(k)))};
  }
  CELLDRY_INLINE static Batch gather(const float* base, const int* index) {
    return {_mm256_setr_ps(base[index[0]], base[index[1]], base[index[2]], base[index[3]], base[index[4]],
                           base[index[5]], base[index[6]], base[index[7]])};
  }
  /// The eight 32-byte records loaded whole and transposed as one 8 x 8 block.
  CELLDRY_INLINE static void gather_records(const float* records, const int* index, Batch out[8]) {
    __m256 r[8], t[8], u[8];
    for (int l = 0; l < 8; ++l) r[l] = _mm256_load_ps(records + 8 * static_cast<std::ptrdiff_t>(index[l]));
    for (int p = 0; p < 8; p += 2) t[p] = _mm256_unpacklo_ps(r[p], r[p + 1]), t[p + 1] = _mm256_unpackhi_ps(r[p], r[p + 1]);
    for (int p = 0; p < 8; p += 4) {
      u[p] = _mm256_shuffle_ps(t[p], t[p + 2], 0x44);      // fields 0, 4 of lanes p..p+3
      u[p + 1] = _mm256_shuffle_ps(t[p], t[p + 2], 0xEE);  // fields 1, 5
      u[p + 2] = _mm256_shuffle_ps(t[p + 1], t[p + 3], 0x44);  // fields 2, 6
      u[p + 3] = _mm256_shuffle_ps(t[p + 1], t[p + 3], 0xEE);  // fields 3, 7
    }
    for (int f = 0; f < 4; ++f) {
      out[f].v = _mm256_permute2f128_ps(u[f], u[f + 4], 0x20);
      out[f + 4].v = _mm256_permute2f128_ps(u[f], u[f + 4], 0x31);
    }
  }
};

#undef CELLDRY_AVX2_LANEWISE
#undef CELLDRY_AVX2_MASK_LOGIC

}  // namespace celldry::simd

#pragma GCC pop_options
#endif
