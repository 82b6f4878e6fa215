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
    const Vec3 e1 = b - a, e2 = c - a, g2 = d - b;
    double fx[4], fy[4], fz[4];
    forces_from_components(kb, l0, e1.x, e1.y, e1.z, e2.x, e2.y, e2.z, g2.x, g2.y, g2.z, fx, fy, fz, 1);
    for (int v = 0; v < 4; ++v) f[v] = {fx[v], fy[v], fz[v]};
  }
  /// The same from the components of the edges e1 = b - a, e2 = c - a and g2 = d - b, as a
  /// function of kb and l0; the force on vertex v (a, b, c, d for v = 0..3) goes to
  /// (fx, fy, fz)[v * stride]. It is written in doubles and takes no Vec3, so
  /// that the wall's loop over hinges, which calls it in an `omp simd` loop on arrays of
  /// components, vectorises (GCC keeps a per-lane copy in memory of each Vec3 local in such a
  /// loop, and does not vectorise it). The step's most frequent wall evaluation, one per bond,
  /// with two square roots and two divisions. With N1 = e1 x e2, N2 = (-e1) x g2,
  /// s = |N1| |N2| and c = N1.N2 / s:
  ///   dc/dN1 = N2/s - c N1/|N1|^2,  dc/dN2 = N1/s - c N2/|N2|^2.
  static void forces_from_components(double kb, double l0, double e1x, double e1y, double e1z, double e2x,
                                     double e2y, double e2z, double g2x, double g2y, double g2z, double* fx,
                                     double* fy, double* fz, int stride) {
    const double g1x = -e1x, g1y = -e1y, g1z = -e1z;  // triangle 2 (b, a, d): N2 = g1 x g2
    const double N1x = e1y * e2z - e1z * e2y, N1y = e1z * e2x - e1x * e2z, N1z = e1x * e2y - e1y * e2x;
    const double N2x = g1y * g2z - g1z * g2y, N2y = g1z * g2x - g1x * g2z, N2z = g1x * g2y - g1y * g2x;
    const double q1 = N1x * N1x + N1y * N1y + N1z * N1z, q2 = N2x * N2x + N2y * N2y + N2z * N2z;
    const double inv_s = 1.0 / std::sqrt(q1 * q2);
    const double cth = (N1x * N2x + N1y * N2y + N1z * N2z) * inv_s;
    const double L = std::sqrt(e1x * e1x + e1y * e1y + e1z * e1z);
    const double inv_1pc = 1.0 / (1.0 + cth);
    const double t = (1.0 - cth) * inv_1pc;  // (1 - c)/(1 + c)
    // dE = (kb/2) [ t dLn + Ln dt/dc dc ], dt/dc = -2/(1 + c)^2, Ln = L/l0
    const double A = -kb * (L / l0) * inv_1pc * inv_1pc;
    // 1/|N1|^2 = |N2|^2/s^2 and 1/|N2|^2 = |N1|^2/s^2
    const double inv_s2 = inv_s * inv_s;
    const double c1 = cth * q2 * inv_s2, c2 = cth * q1 * inv_s2;
    const double u1x = N2x * inv_s - N1x * c1, u1y = N2y * inv_s - N1y * c1, u1z = N2z * inv_s - N1z * c1;
    const double u2x = N1x * inv_s - N2x * c2, u2y = N1y * inv_s - N2y * c2, u2z = N1z * inv_s - N2z * c2;
    // grad of u.N for N = p x q: d/dp = q x u, d/dq = u x p
    // triangle 1: p = e1 = b - a, q = e2 = c - a; triangle 2: p = g1 = a - b, q = g2 = d - b
    const double dp1x = e2y * u1z - e2z * u1y, dp1y = e2z * u1x - e2x * u1z, dp1z = e2x * u1y - e2y * u1x;
    const double dq1x = u1y * e1z - u1z * e1y, dq1y = u1z * e1x - u1x * e1z, dq1z = u1x * e1y - u1y * e1x;
    const double dp2x = g2y * u2z - g2z * u2y, dp2y = g2z * u2x - g2x * u2z, dp2z = g2x * u2y - g2y * u2x;
    const double dq2x = u2y * g1z - u2z * g1y, dq2y = u2z * g1x - u2x * g1z, dq2z = u2x * g1y - u2y * g1x;
    // length term: dLn/db = e1/(L l0) = -dLn/da
    const double gl = 0.5 * kb * t / (L * l0);
    const double gbx = (dp1x - dp2x - dq2x) * A + e1x * gl, gby = (dp1y - dp2y - dq2y) * A + e1y * gl,
                 gbz = (dp1z - dp2z - dq2z) * A + e1z * gl;
    const double gcx = dq1x * A, gcy = dq1y * A, gcz = dq1z * A;
    const double gdx = dq2x * A, gdy = dq2y * A, gdz = dq2z * A;
    fx[stride] = -gbx, fy[stride] = -gby, fz[stride] = -gbz;
    fx[2 * stride] = -gcx, fy[2 * stride] = -gcy, fz[2 * stride] = -gcz;
    fx[3 * stride] = -gdx, fy[3 * stride] = -gdy, fz[3 * stride] = -gdz;
    // -grad a: the forces of an internal energy sum to zero
    fx[0] = gbx + gcx + gdx, fy[0] = gby + gcy + gdy, fz[0] = gbz + gcz + gdz;
  }
};

}  // namespace celldry::law
