// Force laws of the model as small evaluators (no loops): one pair, bond or hinge at a time.
// Each returns energy and force consistently, so tests can check force = -grad(energy).
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/vec3.hpp"

namespace celldry::law {

// ---------------------------------------------------------------------------------------------
// Cubic-spline SPH kernel (MODEL 4), support 2h, alpha = 3 / (2 pi h^3) in 3-D.
struct CubicSpline {
  static double alpha(double h) { return 3.0 / (2.0 * std::numbers::pi * h * h * h); }
  static double W(double r, double h) {
    const double s = r / h;
    if (s < 1.0) return alpha(h) * (2.0 / 3.0 - s * s + 0.5 * s * s * s);
    if (s < 2.0) { const double t = 2.0 - s; return alpha(h) * t * t * t / 6.0; }
    return 0.0;
  }
  /// (dW/dr)/r for one h, with the constants computed once (the inner loop of the SPH sums).
  struct Derivative {
    double inv_h, c, support2;  // 1/h, alpha(h)/h, (2h)^2
    explicit Derivative(double h) : inv_h(1.0 / h), c(alpha(h) / h), support2(4.0 * h * h) {}
    /// (dW/dr) / r from r^2, without branches so that a loop over pairs vectorises: with
    /// t = max(0, 2 - q) and u = max(0, 1 - q), dW/dr = (alpha/h)(2 u^2 - t^2/2) on [0, 2h)
    /// (W = alpha (t^3 - 4 u^3) / 6); exactly 0 from r = 2h on.
    double over_r(double r2) const {
      const double r = std::sqrt(r2);
      const double q = r * inv_h;
      const double t = std::max(0.0, 2.0 - q), u = std::max(0.0, 1.0 - q);
      const double f = c * (2.0 * u * u - 0.5 * t * t) / r;
      return r2 < support2 ? f : 0.0;
    }
  };
  /// dW/dr
  static double dW(double r, double h) {
    const double s = r / h;
    if (s < 1.0) return alpha(h) / h * (-2.0 * s + 1.5 * s * s);
    if (s < 2.0) { const double t = 2.0 - s; return -alpha(h) / h * 0.5 * t * t; }
    return 0.0;
  }
};

/// Tait-like equation of state P = P_T + K ((rho/rho0)^n - 1).
inline double tait_pressure(double rho, double rho0, double K, double n, double turgor) {
  const double x = rho / rho0;
  if (n == 7.0) {  // the usual exponent: multiplications instead of pow (same value to rounding)
    const double x2 = x * x, x4 = x2 * x2;
    return turgor + K * (x4 * x2 * x - 1.0);
  }
  return turgor + K * (std::pow(x, n) - 1.0);
}

// ---------------------------------------------------------------------------------------------
// Stiff bond (MODEL 5.1): tension T = c (lambda - lambda^-5), c = G l0 t0 / sqrt(3) (paper) or
// 2 G t0 A_b / l0 (area weighted). Energy U = c l0 (lambda^2/2 + lambda^-4/4) (up to a constant).
struct StiffBond {
  double c;   // prefactor [N]
  double l0;  // initial length [m]
  double tension(double l) const {
    const double lam = l / l0, lam2 = lam * lam;
    return c * (lam - 1.0 / (lam2 * lam2 * lam));
  }
  double energy(double l) const { const double lam = l / l0; return c * l0 * (0.5 * lam * lam + 0.25 * std::pow(lam, -4)); }
};

/// Wall contraction (MODEL 5.5): tension T = k (L - L_target); one-sided: only when L > L_target.
struct Contraction {
  double k;       // k_wc [N/m]
  double target;  // target length [m]
  bool one_sided;
  double tension(double l) const { const double d = l - target; return (one_sided & (d < 0)) ? 0.0 : k * d; }  // & (not &&): no branch
  double energy(double l) const { const double d = l - target; return (one_sided && d < 0) ? 0.0 : 0.5 * k * d * d; }
};

// ---------------------------------------------------------------------------------------------
// Wall-fluid Lennard-Jones-type force (MODEL 5.3). For separation r the force on the fluid particle
// is F = f(r) * r_vec (r_vec from wall site to fluid particle), f = f0 [(r0/r)^8 - (r0/r)^4] / r^2,
// with f0 = f0_rep for r < r0 and f0_att for r0 <= r < r_cut, zero beyond.
struct WallFluidLJ {
  double r0, rcut, f0_rep, f0_att;
  /// Distance beyond which the force is zero: r_cut with attraction, r0 without.
  double range() const { return f0_att != 0.0 ? rcut : r0; }
  /// f(r): multiply by r_vec to get the force on the fluid particle.
  double f_over_r(double r2) const {
    if (r2 >= rcut * rcut) return 0.0;
    const double inv_r2 = 1.0 / r2;
    const double q2 = r0 * r0 * inv_r2, q4 = q2 * q2;
    return (r2 < r0 * r0 ? f0_rep : f0_att) * (q4 * q4 - q4) * inv_r2;
  }
  /// Potential whose -dU/dr equals |F| (continuous at r0 when f0_rep == f0_att; zero at r_cut).
  double energy(double r) const {
    if (r >= rcut) return 0.0;
    auto prim = [&](double f0v, double x) {  // U with -dU/dr = f0 [(r0/x)^8-(r0/x)^4]/x
      return f0v * (std::pow(r0 / x, 8) / 8.0 - std::pow(r0 / x, 4) / 4.0);
    };
    if (r >= r0) return prim(f0_att, r) - prim(f0_att, rcut);
    return prim(f0_rep, r) - prim(f0_rep, r0) + prim(f0_att, r0) - prim(f0_att, rcut);
  }
};

// ---------------------------------------------------------------------------------------------
// Bending hinge (MODEL 5.4): E = (kb/2) Ln (1 - n1.n2)/(1 + n1.n2) for triangles (a,b,c) and
// (b,a,d) sharing edge a-b; Ln = |b-a|/l0 (relative) or |b-a| (metric: l0 = 1).
struct Hinge {
  double kb;
  double l0;  // initial edge length for relative Ln; 1 for metric Ln
  double energy(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const {
    Vec3 n1 = cross(b - a, c - a), n2 = cross(a - b, d - b);
    double cth = dot(n1, n2) / (norm(n1) * norm(n2));
    return 0.5 * kb * norm(b - a) / l0 * (1.0 - cth) / (1.0 + cth);
  }
  /// Forces (-grad E) on a, b, c, d.
  void forces(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, Vec3 f[4]) const {
    forces_from_edges(kb, l0, b - a, c - a, d - b, f);
  }
  /// The same from the edges e1 = b - a, e2 = c - a and g2 = d - b, as a function of kb and l0
  /// (what the vectorised loop over the hinges calls: a Hinge object built inside an `omp simd`
  /// loop keeps GCC from vectorising it). The step's most frequent wall evaluation, one per bond,
  /// written with two square roots and two divisions. With N1 = e1 x e2, N2 = (-e1) x g2,
  /// s = |N1| |N2| and c = N1.N2 / s:
  ///   dc/dN1 = N2/s - c N1/|N1|^2,  dc/dN2 = N1/s - c N2/|N2|^2.
  static void forces_from_edges(double kb, double l0, const Vec3& e1, const Vec3& e2, const Vec3& g2, Vec3 f[4]) {
    const Vec3 g1 = -e1;                // triangle 2 (b, a, d): N2 = g1 x g2
    const Vec3 N1 = cross(e1, e2), N2 = cross(g1, g2);
    const double q1 = norm2(N1), q2 = norm2(N2);
    const double inv_s = 1.0 / std::sqrt(q1 * q2);
    const double cth = dot(N1, N2) * inv_s;
    const double L = std::sqrt(norm2(e1));
    const double inv_1pc = 1.0 / (1.0 + cth);
    const double t = (1.0 - cth) * inv_1pc;  // (1 - c)/(1 + c)
    // dE = (kb/2) [ t dLn + Ln dt/dc dc ], dt/dc = -2/(1 + c)^2, Ln = L/l0
    const double A = -kb * (L / l0) * inv_1pc * inv_1pc;
    // 1/|N1|^2 = |N2|^2/s^2 and 1/|N2|^2 = |N1|^2/s^2
    const double inv_s2 = inv_s * inv_s;
    const Vec3 u1 = N2 * inv_s - N1 * (cth * q2 * inv_s2), u2 = N1 * inv_s - N2 * (cth * q1 * inv_s2);
    // grad of u.N for N = p x q: d/dp = q x u, d/dq = u x p
    // triangle 1: p = e1 = b - a, q = e2 = c - a; triangle 2: p = g1 = a - b, q = g2 = d - b
    const Vec3 dp1 = cross(e2, u1), dq1 = cross(u1, e1);
    const Vec3 dp2 = cross(g2, u2), dq2 = cross(u2, g1);
    // length term: dLn/db = e1/(L l0) = -dLn/da
    const Vec3 gl = e1 * (0.5 * kb * t / (L * l0));
    const Vec3 gb = (dp1 - dp2 - dq2) * A + gl;
    const Vec3 gc = dq1 * A, gd = dq2 * A;
    f[1] = -gb;
    f[2] = -gc;
    f[3] = -gd;
    f[0] = gb + gc + gd;  // -ga: the forces of an internal energy sum to zero
  }
};

}  // namespace celldry::law
