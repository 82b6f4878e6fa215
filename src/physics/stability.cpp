#include "physics/stability.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "physics/sph_fluid.hpp"

namespace celldry {

double TimeStepLimits::min() const { return std::min({cfl, viscous, wall_spring, wall_damped, coupling}); }

namespace {

/// Largest eigenvalue of the symmetric operator v -> sum over the cell's bonds of k_b P_b
/// (v_a - v_b) (P_b = n n^T for axial bonds, the identity otherwise), by power iteration from a
/// fixed start (vertices numbered within the cell, so every cell of a system gets the value it
/// would get alone).
double wall_operator_max_eigenvalue(const Model& m, const State& s, const CellModel& cell, const std::vector<double>& kb,
                                    bool axial) {
  const int n = cell.n_wall(), v0 = cell.wall.begin;
  std::vector<Vec3> v(static_cast<std::size_t>(n)), out(static_cast<std::size_t>(n));
  // deterministic, non-special start vector (covers the checkerboard modes)
  for (int i = 0; i < n; ++i) v[i] = Vec3{std::sin(1.0 + 3.7 * i), std::cos(2.0 + 1.3 * i), std::sin(0.5 + 2.9 * i)};
  double eig = 0;
  for (int it = 0; it < 400; ++it) {
    std::fill(out.begin(), out.end(), Vec3{});
    for (int q = 0; q < cell.bonds.size(); ++q) {
      const int k = cell.bonds.begin + q;
      const int a = m.top.bonds[k][0] - v0, b = m.top.bonds[k][1] - v0;
      const Vec3 dv = v[a] - v[b];
      Vec3 f;
      if (axial) {
        const Vec3 d = s.xw[b + v0] - s.xw[a + v0];
        const Vec3 u = d / norm(d);
        f = u * (kb[q] * dot(u, dv));
      } else {
        f = dv * kb[q];
      }
      out[a] += f;
      out[b] -= f;
    }
    double num = 0, den = 0;
    for (int i = 0; i < n; ++i) { num += dot(out[i], v[i]); den += norm2(v[i]); }
    eig = num / den;  // Rayleigh quotient
    double nn = 0;
    for (const auto& x : out) nn += norm2(x);
    nn = std::sqrt(nn);
    if (nn == 0) return 0;
    for (int i = 0; i < n; ++i) v[i] = out[i] / nn;
  }
  return eig;
}

}  // namespace

TimeStepLimits stability_limits(const Model& m, const State& s, int c) {
  const CellModel& cell = m.cells[c];
  const Params& p = cell.p;
  const int nb = cell.bonds.size();
  TimeStepLimits L;
  L.sound_speed = law::TaitEos::from(p).sound_speed();
  L.cfl = 0.25 * cell.h0 / L.sound_speed;
  L.viscous = 0.125 * cell.h0 * cell.h0 * p.density / p.viscosity;
  // Wall: largest eigenvalues of the stiffness operator (bond tangent stiffness dT/dl of the
  // stiff law plus k_wc) and of the damping operator, over the wall particle mass.
  {
    auto tangent = [&](double lambda, bool with_contraction) {
      std::vector<double> k(static_cast<std::size_t>(nb));
      for (int q = 0; q < nb; ++q) {
        const int b = cell.bonds.begin + q;
        k[q] = m.bond_coeff[b] * (1.0 + 5.0 * std::pow(lambda, -6.0)) / m.top.bond_l0[b] +
               (with_contraction ? p.contraction_stiffness : 0.0);
      }
      return k;
    };
    const double lambda_min = std::max(0.05, 1.0 - p.contraction_a / p.contraction_b);  // target as X/X0 -> 0
    const double w2_rest = wall_operator_max_eigenvalue(m, s, cell, tangent(1.0, true), true) / cell.wall_mass;
    const double w2 =
        std::max(w2_rest, wall_operator_max_eigenvalue(m, s, cell, tangent(lambda_min, true), true) / cell.wall_mass);
    const double damping_rate = wall_operator_max_eigenvalue(m, s, cell, std::vector<double>(nb, p.damping),
                                                             p.damping_mode == DampingMode::axial) /
                                cell.wall_mass;
    // 5% margin for the power iteration (it approaches the largest eigenvalue from below)
    constexpr double margin = 0.95;
    L.omega_max = std::sqrt(w2);
    L.damping_rate_max = damping_rate;
    L.wall_spring = margin * 2.0 / std::sqrt(w2_rest);
    L.wall_damped = margin * (-damping_rate + std::sqrt(damping_rate * damping_rate + 4.0 * w2)) / w2;
  }
  // repulsion stiffness |dF/dr| at 0.9 r0, times the ~6 sites a boundary fluid particle touches
  {
    const double r = 0.9 * cell.r0, q = cell.r0 / r;
    const double dFdr = cell.f0_rep * (9.0 * std::pow(q, 8) - 5.0 * std::pow(q, 4)) / (r * r);
    L.coupling = 2.0 / std::sqrt(6.0 * dFdr / cell.fluid_mass0);
  }
  return L;
}

}  // namespace celldry
