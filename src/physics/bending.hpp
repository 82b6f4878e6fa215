// Bending of the wall (docs/model.md, "Bending"): one element per edge, the two triangles that
// share it.
#pragma once
#include <cmath>

#include "config/params.hpp"
#include "core/vec3.hpp"

namespace celldry::law {

/// E = (kb/2) Ln (1 - n1.n2)/(1 + n1.n2) for triangles (a,b,c) and (b,a,d) sharing edge a-b;
/// Ln = |b-a|/l0 (relative) or |b-a| (metric: l0 = 1).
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
  /// The same from the components of the edges e1 = b - a, e2 = c - a and g2 = d - b; the force on
  /// vertex v (a, b, c, d for v = 0..3) goes to (fx, fy, fz)[v * stride]. Written in doubles, with
  /// no Vec3, so that the wall's loop over hinges, which calls it in an `omp simd` loop on arrays
  /// of components, vectorises (GCC keeps a per-lane copy in memory of each Vec3 local in such a
  /// loop). With N1 = e1 x e2, N2 = (-e1) x g2, s = |N1| |N2| and c = N1.N2 / s:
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

/// The bending of a wall: k_b and the meaning of L_n.
struct Bending {
  double kb;    // k_b [J] (relative L_n) or [N] (metric L_n)
  bool metric;  // L_n the edge length in m (k_b in N) instead of relative to its initial length

  static Bending from(const Params& p) { return {p.bending_stiffness, p.bending_length == BendingLength::metric}; }
  /// The hinge on an edge of initial length l0.
  Hinge hinge(double l0) const { return {kb, metric ? 1.0 : l0}; }
};

}  // namespace celldry::law
