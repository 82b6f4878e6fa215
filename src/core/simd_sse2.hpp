// SSE2 batches, the baseline x86-64 instruction set: Batch<double, 2, Sse2> and
// Batch<float, 4, Sse2>, one 128-bit register each, with the semantics of the generic batches in
// core/simd.hpp lane for lane (each operation is the IEEE operation of the scalar code; none fuses
// a multiply and an add). A mask is a register of all-ones and all-zeros lanes; SSE2 has no blend,
// so a selection is (m & a) | (~m & b), which moves bits and rounds nothing.
//
// Every x86-64 CPU has SSE2: the force kernels' baseline copy (physics/forces.cpp) uses these on
// x86-64, the generic batches elsewhere.
#pragma once
#include "core/simd.hpp"

#if defined(__x86_64__) && defined(__SSE2__)
#define CELLDRY_HAVE_SSE2_BATCHES 1
#include <emmintrin.h>

namespace celldry::simd {

// What the SSE2 batches add to CELLDRY_SIMD_ARITHMETIC: the comparison into an all-ones lane
// mask, and the selection by bitwise and, and-not and or.
#define CELLDRY_SSE2_LANEWISE(T, N, SFX)                                                                   \
  CELLDRY_SIMD_ARITHMETIC(T, N, _mm, SFX)                                                                \
  CELLDRY_INLINE friend mask_type operator<(Batch a, Batch b) { return {_mm_cmplt_##SFX(a.v, b.v)}; }    \
  CELLDRY_INLINE friend Batch select(mask_type m, Batch a, Batch b) {                                    \
    return {_mm_or_##SFX(_mm_and_##SFX(m.m, a.v), _mm_andnot_##SFX(m.m, b.v))};                          \
  }                                                                                                      \
  CELLDRY_INLINE friend Batch masked_add(Batch acc, mask_type m, Batch x) {                              \
    return select(m, acc + x, acc);                                                                      \
  }

// The masks' and, or and and-not (!a && b), bitwise on the all-ones lanes, and whether any is set.
#define CELLDRY_SSE2_MASK_LOGIC(M, SFX)                                                                  \
  CELLDRY_INLINE friend M operator&(M a, M b) { return {_mm_and_##SFX(a.m, b.m)}; }                     \
  CELLDRY_INLINE friend M operator|(M a, M b) { return {_mm_or_##SFX(a.m, b.m)}; }                      \
  CELLDRY_INLINE friend M andnot(M a, M b) { return {_mm_andnot_##SFX(a.m, b.m)}; }                   \
  CELLDRY_INLINE friend bool any(M a) { return _mm_movemask_##SFX(a.m) != 0; }

template <>
struct Mask<double, 2, Sse2> {
  __m128d m;
  CELLDRY_INLINE bool lane(int l) const { return (_mm_movemask_pd(m) >> l) & 1; }
  CELLDRY_SSE2_MASK_LOGIC(Mask, pd)
};

template <>
struct Batch<double, 2, Sse2> {
  static constexpr int lanes = 2;
  using value_type = double;
  using mask_type = Mask<double, 2, Sse2>;
  __m128d v;

  CELLDRY_SSE2_LANEWISE(double, 2, pd)
  CELLDRY_INLINE static mask_type counts_above(const int* count, int k) {
    const __m128i above = _mm_cmpgt_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(count)), _mm_set1_epi32(k));
    return {_mm_castsi128_pd(_mm_shuffle_epi32(above, _MM_SHUFFLE(1, 1, 0, 0)))};  // each answer over its 64-bit lane
  }
  CELLDRY_INLINE static Batch gather(const double* base, const int* index) {
    return {_mm_setr_pd(base[index[0]], base[index[1]])};
  }
  /// The two records loaded as four pairs of fields each and transposed pair by pair.
  CELLDRY_INLINE static void gather_records(const double* records, const int* index, Batch out[8]) {
    const double* a = records + 8 * static_cast<std::ptrdiff_t>(index[0]);
    const double* b = records + 8 * static_cast<std::ptrdiff_t>(index[1]);
    for (int f = 0; f < 8; f += 2) {
      const __m128d ra = _mm_load_pd(a + f), rb = _mm_load_pd(b + f);
      out[f].v = _mm_unpacklo_pd(ra, rb);
      out[f + 1].v = _mm_unpackhi_pd(ra, rb);
    }
  }
  CELLDRY_INLINE static void gather_vec3(const Vec3* v, const int* index, int stride, Batch out[3]) {
    const Vec3 &a = v[index[0]], &b = v[index[stride]];
    out[0].v = _mm_setr_pd(a.x, b.x);
    out[1].v = _mm_setr_pd(a.y, b.y);
    out[2].v = _mm_setr_pd(a.z, b.z);
  }
};

template <>
struct Mask<float, 4, Sse2> {
  __m128 m;
  CELLDRY_INLINE bool lane(int l) const { return (_mm_movemask_ps(m) >> l) & 1; }
  CELLDRY_SSE2_MASK_LOGIC(Mask, ps)
};

template <>
struct Batch<float, 4, Sse2> {
  static constexpr int lanes = 4;
  using value_type = float;
  using mask_type = Mask<float, 4, Sse2>;
  __m128 v;

  CELLDRY_SSE2_LANEWISE(float, 4, ps)
  CELLDRY_INLINE static mask_type counts_above(const int* count, int k) {
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(count));
    return {_mm_castsi128_ps(_mm_cmpgt_epi32(c, _mm_set1_epi32(k)))};
  }
  CELLDRY_INLINE static Batch gather(const float* base, const int* index) {
    return {_mm_setr_ps(base[index[0]], base[index[1]], base[index[2]], base[index[3]])};
  }
  /// The four 32-byte records loaded as two halves each and transposed as two 4 x 4 blocks.
  CELLDRY_INLINE static void gather_records(const float* records, const int* index, Batch out[8]) {
    for (int half = 0; half < 2; ++half) {
      __m128 r[4];
      for (int l = 0; l < 4; ++l) r[l] = _mm_load_ps(records + 8 * static_cast<std::ptrdiff_t>(index[l]) + 4 * half);
      _MM_TRANSPOSE4_PS(r[0], r[1], r[2], r[3]);
      for (int f = 0; f < 4; ++f) out[4 * half + f].v = r[f];
    }
  }
};

#undef CELLDRY_SSE2_LANEWISE
#undef CELLDRY_SSE2_MASK_LOGIC

}  // namespace celldry::simd

#endif
