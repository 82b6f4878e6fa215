// The SPH smoothing kernel: the cubic spline of support 2h (docs/model.md, "Cell fluid").
#pragma once
#include <cmath>
#include <numbers>


namespace celldry::law {

/// W(r, h) = alpha f(r/h), alpha = 3 / (2 pi h^3) in 3-D, f(s) = 2/3 - s^2 + s^3/2 on [0, 1),
/// (2 - s)^3 / 6 on [1, 2), 0 beyond; it integrates to one over space (the paper's printed
/// 2 / (3 pi h^3) does not).
struct CubicSpline {
  static double alpha(double h) { return 3.0 / (2.0 * std::numbers::pi * h * h * h); }
  static double W(double r, double h) {
    const double s = r / h;
    if (s < 1.0) return alpha(h) * (2.0 / 3.0 - s * s + 0.5 * s * s * s);
    if (s < 2.0) { const double t = 2.0 - s; return alpha(h) * t * t * t / 6.0; }
    return 0.0;
  }
  /// dW/dr
  static double dW(double r, double h) {
    const double s = r / h;
    if (s < 1.0) return alpha(h) / h * (-2.0 * s + 1.5 * s * s);
    if (s < 2.0) { const double t = 2.0 - s; return -alpha(h) / h * 0.5 * t * t; }
    return 0.0;
  }
};

/// The kernel-gradient moment of one neighbour at distance r of volume V: V r |dW/dr| / 3. Summed
/// over a particle's neighbours it is gamma_i = -(1/3) sum_j V_j (x_i - x_j) . grad_i W_ij, which
/// is 1 for the continuous kernel and measures how much of a pressure difference the particle
/// approximation passes (fluid.renormalised_pressure_gradient).
inline double gradient_moment(double volume, double r, double h) { return volume * r * -CubicSpline::dW(r, h) / 3.0; }

}  // namespace celldry::law
