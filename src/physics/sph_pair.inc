// The SPH pair formulas over an arithmetic type T: a scalar (double, float) or a batch of either
// (core/simd.hpp). Written once; included in namespace celldry::law by physics/sph_fluid.hpp (the
// scalar uses: the reference implementation, the tests) and inside each force-kernel copy's own
// namespace and instruction-set target by physics/forces.cpp, so that the batch instantiations
// are compiled for the batch's instruction set (see core/simd.hpp). No include guard, no headers:
// the includer provides <cmath>, core/simd.hpp and physics/sph_kernel.hpp.

/// x in every lane of T, rounded to T's precision.
template <class T>
CELLDRY_INLINE T splat(double x) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(x);
  } else {
    return T::broadcast(static_cast<typename T::value_type>(x));
  }
}

/// (dW/dr)/r of the cubic spline (law::CubicSpline) for one h, the inner function of every SPH
/// pair. Without branches: with t = max(0, 2 - q) and u = max(0, 1 - q), q = r/h,
/// dW/dr = (alpha/h)(2 u^2 - t^2/2) on [0, 2h) (W = alpha (t^3 - 4 u^3) / 6), and exactly 0 from
/// r = 2h on.
template <class T>
struct SplineDerivative {
  T inv_h, c, support2;  // 1/h, alpha(h)/h, (2h)^2

  static SplineDerivative of(double h) {
    return {splat<T>(1.0 / h), splat<T>(law::CubicSpline::alpha(h) / h), splat<T>(4.0 * h * h)};
  }
  CELLDRY_INLINE T over_r(T r2) const {
    using simd::max, simd::select, simd::sqrt;
    const T zero = splat<T>(0.0), one = splat<T>(1.0), two = splat<T>(2.0), half = splat<T>(0.5);
    const T r = sqrt(r2);
    const T q = r * inv_h;
    const T t = max(two - q, zero), u = max(one - q, zero);
    const T f = c * (two * u * u - half * t * t) / r;
    return select(r2 < support2, f, zero);
  }
};

/// What one fluid-fluid pair (i, j) adds to the rates: with gradW = r_ij F (F = (dW/dr)/r),
/// v_ij = v_i - v_j,
///   C = -gradW (P_i/rho_i^2 + P_j/rho_j^2) + v_ij 2 mu F / (rho_i rho_j),   S = v_ij . gradW,
/// and dv_i/dt += m_j C, dv_j/dt -= m_i C (pressure, Morris viscosity), drho_i/dt += m_j S,
/// drho_j/dt += m_i S (continuity).
template <class T>
struct SphPairRates {
  T cx, cy, cz, s;
};

/// C and S of pairs: (dx, dy, dz) = x_i - x_j, (vx, vy, vz) = v_i - v_j, F = (dW/dr)/r,
/// visc_i = 2 mu / rho_i, inv_rho_j = 1 / rho_j, p_i = P_i / rho_i^2, p_j = P_j / rho_j^2.
template <class T>
CELLDRY_INLINE SphPairRates<T> sph_pair(T dx, T dy, T dz, T vx, T vy, T vz, T F, T visc_i, T inv_rho_j, T p_i, T p_j) {
  const T gx = dx * F, gy = dy * F, gz = dz * F;
  const T a = visc_i * inv_rho_j * F;
  const T b = p_i + p_j;
  return {vx * a - gx * b, vy * a - gy * b, vz * a - gz * b, vx * gx + vy * gy + vz * gz};
}
