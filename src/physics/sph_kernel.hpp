// The SPH smoothing kernel: the cubic spline of support 2h (docs/model.md, "Cell fluid").
#pragma once
#include <cmath>
#include <numbers>


namespace celldry::law {

/// The cubic spline at one smoothing length h, its constants computed once: the scalar loops that
/// evaluate it for many pairs of one cell (the summed density, the mirror's images) take one of
/// these per row instead of computing the normalisation at every pair. CubicSpline's static
/// functions are these at one call each, so both give the same bits.
struct CubicSplineAt {
  double h, alpha, alpha_over_h;
  static CubicSplineAt of(double h) {
    const double alpha = 3.0 / (2.0 * std::numbers::pi * h * h * h);
    return {h, alpha, alpha / h};
  }
  double W(double r) const {
    const double s = r / h;
    if (s < 1.0) return alpha * (2.0 / 3.0 - s * s + 0.5 * s * s * s);
    if (s < 2.0) { const double t = 2.0 - s; return alpha * t * t * t / 6.0; }
    return 0.0;
  }
  /// dW/dr
  double dW(double r) const {
    const double s = r / h;
    if (s < 1.0) return alpha_over_h * (-2.0 * s + 1.5 * s * s);
    if (s < 2.0) { const double t = 2.0 - s; return -alpha_over_h * 0.5 * t * t; }
    return 0.0;
  }
};

/// W(r, h) = alpha f(r/h), alpha = 3 / (2 pi h^3) in 3-D, f(s) = 2/3 - s^2 + s^3/2 on [0, 1),
/// (2 - s)^3 / 6 on [1, 2), 0 beyond; it integrates to one over space (the paper's printed
/// 2 / (3 pi h^3) does not).
struct CubicSpline {
  static double alpha(double h) { return CubicSplineAt::of(h).alpha; }
  static double W(double r, double h) { return CubicSplineAt::of(h).W(r); }
  /// dW/dr
  static double dW(double r, double h) { return CubicSplineAt::of(h).dW(r); }
};

/// The kernel-gradient moment of one neighbour at distance r of volume V: V r |dW/dr| / 3. Summed
/// over a particle's neighbours it is gamma_i = -(1/3) sum_j V_j (x_i - x_j) . grad_i W_ij, which
/// is 1 for the continuous kernel and measures how much of a pressure difference the particle
/// approximation passes (fluid.renormalised_pressure_gradient).
inline double gradient_moment(double volume, double r, const CubicSplineAt& K) { return volume * r * -K.dW(r) / 3.0; }
inline double gradient_moment(double volume, double r, double h) { return gradient_moment(volume, r, CubicSplineAt::of(h)); }

}  // namespace celldry::law
