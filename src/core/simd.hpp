// Fixed-width batches of floating-point values, so that a force formula is written once, as a
// template over its arithmetic type, and runs one pair at a time or N pairs side by side.
//
// `Batch<T, N, Isa>` holds N lanes of T (double or float). Every operation acts lane by lane with
// the IEEE operation of the same name (no fused multiply-add, no reordering), so a lane of a batch
// computes the very bits the scalar code computes: results do not depend on the batch width, the
// instruction set or the number of threads. The generic batches (Isa = Generic) are plain arrays
// with loops over the lanes, which the compiler vectorises for whatever target the including code
// is compiled for. core/simd_sse2.hpp specialises Batch<double, 2, Sse2> and Batch<float, 4, Sse2>,
// core/simd_avx2.hpp Batch<double, 4, Avx2> and Batch<float, 8, Avx2>,
// core/simd_avx512.hpp Batch<double, 8, Avx512> and Batch<float, 16, Avx512>, with intrinsics; no
// other file uses intrinsics.
//
// Code that computes with AVX-512 batches must itself be compiled for AVX-512: a function template
// defined outside the AVX-512 region keeps the baseline target even when instantiated for an
// AVX-512 batch, and GCC then refuses to inline the batch's operations into it. So the formulas
// that take batches are written in .inc files (physics/sph_pair.inc) that each kernel copy
// includes inside its own namespace and target (physics/forces.cpp), as well as once for scalars.
//
// Semantics that the specialisations must keep:
//   max(a, b)            a > b ? a : b per lane (so max(x, 0) is 0 for a NaN or -0 x)
//   select(m, a, b)      m ? a : b per lane
//   masked_add(acc, m, x) m ? acc + x : acc per lane
//   a & b, a | b, andnot(a, b)   the masks' and, or, and (!a && b), per lane
//   any(m)               whether any lane of m is set
#pragma once
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "core/vec3.hpp"

#define CELLDRY_INLINE [[gnu::always_inline]] inline

namespace celldry::simd {

// The scalar forms of the batch operations, so that one formula serves both.
CELLDRY_INLINE double max(double a, double b) { return a > b ? a : b; }
CELLDRY_INLINE float max(float a, float b) { return a > b ? a : b; }
CELLDRY_INLINE double select(bool m, double a, double b) { return m ? a : b; }
CELLDRY_INLINE float select(bool m, float a, float b) { return m ? a : b; }
CELLDRY_INLINE double sqrt(double a) { return std::sqrt(a); }
CELLDRY_INLINE float sqrt(float a) { return std::sqrt(a); }

/// The lane-wise arithmetic every intrinsics batch has, by the intrinsics' prefix (_mm, _mm256,
/// _mm512) and suffix (pd, ps), expanded inside a specialisation `Batch` of N values of type T in
/// member `v` (core/simd_sse2.hpp, simd_avx2.hpp, simd_avx512.hpp add their comparison, selection
/// and gathers). max(a, b) = a > b ? a : b: maxpd/maxps return their second operand unless the
/// first is greater, as the generic batches; negation flips the sign bit.
#define CELLDRY_SIMD_ARITHMETIC(T, N, PREFIX, SFX)                                                        \
  CELLDRY_INLINE static Batch broadcast(T x) { return {PREFIX##_set1_##SFX(x)}; }                        \
  CELLDRY_INLINE static Batch load(const T* p) { return {PREFIX##_loadu_##SFX(p)}; }                     \
  CELLDRY_INLINE void store(T* p) const { PREFIX##_storeu_##SFX(p, v); }                                 \
  CELLDRY_INLINE T lane(int l) const {                                                                   \
    alignas(64) T out[N];                                                                                \
    PREFIX##_store_##SFX(out, v);                                                                        \
    return out[l];                                                                                       \
  }                                                                                                      \
  CELLDRY_INLINE friend Batch operator+(Batch a, Batch b) { return {PREFIX##_add_##SFX(a.v, b.v)}; }     \
  CELLDRY_INLINE friend Batch operator-(Batch a, Batch b) { return {PREFIX##_sub_##SFX(a.v, b.v)}; }     \
  CELLDRY_INLINE friend Batch operator*(Batch a, Batch b) { return {PREFIX##_mul_##SFX(a.v, b.v)}; }     \
  CELLDRY_INLINE friend Batch operator/(Batch a, Batch b) { return {PREFIX##_div_##SFX(a.v, b.v)}; }     \
  CELLDRY_INLINE friend Batch operator-(Batch a) { return {PREFIX##_xor_##SFX(a.v, PREFIX##_set1_##SFX(-0.0))}; } \
  CELLDRY_INLINE friend Batch sqrt(Batch a) { return {PREFIX##_sqrt_##SFX(a.v)}; }                       \
  CELLDRY_INLINE friend Batch max(Batch a, Batch b) { return {PREFIX##_max_##SFX(a.v, b.v)}; }

/// Instruction-set tags: which implementation a Batch uses.
struct Generic {};
struct Sse2 {};
struct Avx2 {};
struct Avx512 {};

template <class T, int N, class Isa = Generic>
struct Batch;
template <class T, int N, class Isa = Generic>
struct Mask;

template <class T, int N>
struct Mask<T, N, Generic> {
  bool m[N];
  CELLDRY_INLINE bool lane(int l) const { return m[l]; }
  CELLDRY_INLINE friend Mask operator&(Mask a, Mask b) {
    Mask r;
    for (int l = 0; l < N; ++l) r.m[l] = a.m[l] && b.m[l];
    return r;
  }
  CELLDRY_INLINE friend Mask operator|(Mask a, Mask b) {
    Mask r;
    for (int l = 0; l < N; ++l) r.m[l] = a.m[l] || b.m[l];
    return r;
  }
  /// !a && b per lane
  CELLDRY_INLINE friend Mask andnot(Mask a, Mask b) {
    Mask r;
    for (int l = 0; l < N; ++l) r.m[l] = !a.m[l] && b.m[l];
    return r;
  }
  /// whether any lane is set
  CELLDRY_INLINE friend bool any(Mask a) {
    bool r = false;
    for (int l = 0; l < N; ++l) r = r || a.m[l];
    return r;
  }
};

template <class T, int N>
struct Batch<T, N, Generic> {
  static constexpr int lanes = N;
  using value_type = T;
  using mask_type = Mask<T, N, Generic>;
  T v[N];

  CELLDRY_INLINE static Batch broadcast(T x) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = x;
    return r;
  }
  CELLDRY_INLINE static Batch load(const T* p) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = p[l];
    return r;
  }
  CELLDRY_INLINE void store(T* p) const {
    for (int l = 0; l < N; ++l) p[l] = v[l];
  }
  CELLDRY_INLINE T lane(int l) const { return v[l]; }

#define CELLDRY_LANEWISE(op)                                   \
  CELLDRY_INLINE friend Batch operator op(Batch a, Batch b) {  \
    Batch r;                                                   \
    for (int l = 0; l < N; ++l) r.v[l] = a.v[l] op b.v[l];     \
    return r;                                                  \
  }
  CELLDRY_LANEWISE(+)
  CELLDRY_LANEWISE(-)
  CELLDRY_LANEWISE(*)
  CELLDRY_LANEWISE(/)
#undef CELLDRY_LANEWISE
  CELLDRY_INLINE friend Batch operator-(Batch a) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = -a.v[l];
    return r;
  }
  CELLDRY_INLINE friend mask_type operator<(Batch a, Batch b) {
    mask_type r;
    for (int l = 0; l < N; ++l) r.m[l] = a.v[l] < b.v[l];
    return r;
  }
  CELLDRY_INLINE friend Batch sqrt(Batch a) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = std::sqrt(a.v[l]);
    return r;
  }
  CELLDRY_INLINE friend Batch max(Batch a, Batch b) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = a.v[l] > b.v[l] ? a.v[l] : b.v[l];
    return r;
  }
  CELLDRY_INLINE friend Batch select(mask_type m, Batch a, Batch b) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = m.m[l] ? a.v[l] : b.v[l];
    return r;
  }
  CELLDRY_INLINE friend Batch masked_add(Batch acc, mask_type m, Batch x) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = m.m[l] ? acc.v[l] + x.v[l] : acc.v[l];
    return r;
  }
  /// Lanes whose count is above k: lane l is on when count[l] > k.
  CELLDRY_INLINE static mask_type counts_above(const int* count, int k) {
    mask_type r;
    for (int l = 0; l < N; ++l) r.m[l] = count[l] > k;
    return r;
  }
  /// Lane l = base[index[l]].
  CELLDRY_INLINE static Batch gather(const T* base, const int* index) {
    Batch r;
    for (int l = 0; l < N; ++l) r.v[l] = base[index[l]];
    return r;
  }
  /// Field f of the records (8 values of T each) numbered index[0..N-1], one batch per field:
  /// out[f] lane l = records[8 index[l] + f]. The records' array must be aligned to 8 T.
  CELLDRY_INLINE static void gather_records(const T* records, const int* index, Batch out[8]) {
    for (int f = 0; f < 8; ++f)
      for (int l = 0; l < N; ++l) out[f].v[l] = records[8 * static_cast<std::ptrdiff_t>(index[l]) + f];
  }
  /// x, y, z of the Vec3s v[index[l * stride]], one batch each (T = double).
  CELLDRY_INLINE static void gather_vec3(const Vec3* v, const int* index, int stride, Batch out[3]) {
    for (int l = 0; l < N; ++l) {
      const Vec3& p = v[index[l * stride]];
      out[0].v[l] = p.x, out[1].v[l] = p.y, out[2].v[l] = p.z;
    }
  }
};

}  // namespace celldry::simd
