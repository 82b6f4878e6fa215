#include "state/model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/error.hpp"
#include "geometry/initial.hpp"

namespace celldry {

double TimeStepLimits::min() const { return std::min({cfl, viscous, wall_spring, wall_damped, coupling}); }

namespace {

/// Largest eigenvalue of the symmetric wall operator v -> sum over bonds of k_b P_b (v_a - v_b)
/// (P_b = n n^T for axial bonds, the identity otherwise), by power iteration from a fixed start.
double wall_operator_max_eigenvalue(const Model& m, const State& s, const std::vector<double>& kb, bool axial) {
  const int n = m.top.n_vertices;
  std::vector<Vec3> v(static_cast<std::size_t>(n)), out(static_cast<std::size_t>(n));
  // deterministic, non-special start vector (covers the checkerboard modes)
  for (int i = 0; i < n; ++i) v[i] = Vec3{std::sin(1.0 + 3.7 * i), std::cos(2.0 + 1.3 * i), std::sin(0.5 + 2.9 * i)};
  double eig = 0;
  for (int it = 0; it < 400; ++it) {
    std::fill(out.begin(), out.end(), Vec3{});
    for (std::size_t k = 0; k < m.top.bonds.size(); ++k) {
      const int a = m.top.bonds[k][0], b = m.top.bonds[k][1];
      const Vec3 dv = v[a] - v[b];
      Vec3 f;
      if (axial) {
        const Vec3 d = s.xw[b] - s.xw[a];
        const Vec3 u = d / norm(d);
        f = u * (kb[k] * dot(u, dv));
      } else {
        f = dv * kb[k];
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

void initialise(const Params& p, Resolution res, Model& m, State& s) {
  m = Model{};
  m.p = p;
  m.resolution = res;
  m.R0 = p.radius;
  const CellCounts counts = cell_counts(p, res);
  m.n_wall = counts.n_wall;
  m.n_fluid = counts.n_fluid;
  m.h0 = counts.h0;
  // wall
  auto unit = sphere_points(m.n_wall, p.seed);
  s = State{};
  s.xw.resize(unit.size());
  for (std::size_t i = 0; i < unit.size(); ++i) s.xw[i] = unit[i] * m.R0;
  s.vw.assign(s.xw.size(), Vec3{});
  m.top = build_topology(s.xw, convex_hull_triangles(s.xw));
  m.site_area = 4.0 * std::numbers::pi * m.R0 * m.R0 / m.n_wall;
  s.wall_mass = p.wall_density * p.wall_thickness * m.site_area;
  const std::size_t nb = m.top.bonds.size();
  m.bond_coeff.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const double l0 = m.top.bond_l0[k];
    const double Gt = p.shear_modulus * p.wall_thickness;
    if (p.bond_coefficient == BondCoefficient::paper) {
      m.bond_coeff[k] = Gt * l0 / std::sqrt(3.0);
    } else if (p.bond_coefficient == BondCoefficient::area_weighted) {
      m.bond_coeff[k] = 2.0 * Gt * m.top.bond_area[k] / l0;
    } else {
      // cotangent weights: c = G t0 l0 (cot(alpha) + cot(beta)) / 2 with alpha, beta the angles
      // opposite the bond; non-negative on a Delaunay mesh
      const auto& hg = m.top.hinges[k];
      auto cot = [&](int apex) {
        const Vec3 u = s.xw[hg[0]] - s.xw[apex], v = s.xw[hg[1]] - s.xw[apex];
        return dot(u, v) / norm(cross(u, v));
      };
      m.bond_coeff[k] = Gt * l0 * 0.5 * (cot(hg[2]) + cot(hg[3]));
    }
  }
  // fluid
  auto lat = fluid_lattice(m.n_fluid, m.R0, p.gap_over_spacing, p.fluid_lattice);
  m.fluid_spacing = lat.spacing;
  m.fluid_mass0 = p.density * lat.volume_per_particle;
  s.xf = std::move(lat.points);
  s.vf.assign(s.xf.size(), Vec3{});
  s.rho.assign(s.xf.size(), p.density);
  s.mass.assign(s.xf.size(), m.fluid_mass0);
  s.h = m.h0;
  s.turgor = p.turgor;
  s.osmotic = p.osmotic_potential;
  s.turgor_from = s.turgor_to = s.turgor;
  s.osmotic_from = s.osmotic_to = s.osmotic;
  // coupling
  m.r0 = p.gap_over_spacing * m.fluid_spacing;
  m.rcut = p.cutoff_over_gap * m.r0;
  m.f0_rep = p.repulsion_strength * p.turgor * m.site_area * m.r0;
  m.f0_att = p.attraction_ratio * m.f0_rep;
  m.virtual_sites = p.virtual_particles == VirtualParticles::edge_midpoints;

  // time-step limits
  auto& L = m.limits;
  L.sound_speed = std::sqrt(p.eos_exponent * p.compression_modulus / p.density);
  L.cfl = 0.25 * m.h0 / L.sound_speed;
  L.viscous = 0.125 * m.h0 * m.h0 * p.density / p.viscosity;
  // Wall: largest eigenvalues of the stiffness operator (bond tangent stiffness dT/dl of the
  // stiff law plus k_wc) and of the damping operator, over the wall particle mass.
  {
    auto tangent = [&](double lambda, bool with_contraction) {
      std::vector<double> k(nb);
      for (std::size_t b = 0; b < nb; ++b)
        k[b] = m.bond_coeff[b] * (1.0 + 5.0 * std::pow(lambda, -6.0)) / m.top.bond_l0[b] +
               (with_contraction ? p.contraction_stiffness : 0.0);
      return k;
    };
    const double lambda_min = std::max(0.05, 1.0 - p.contraction_a / p.contraction_b);  // target as X/X0 -> 0
    const double w2_rest = wall_operator_max_eigenvalue(m, s, tangent(1.0, true), true) / s.wall_mass;
    const double w2 = std::max(w2_rest, wall_operator_max_eigenvalue(m, s, tangent(lambda_min, true), true) / s.wall_mass);
    const double c = wall_operator_max_eigenvalue(m, s, std::vector<double>(nb, p.damping), p.damping_mode == DampingMode::axial) /
                     s.wall_mass;
    // 5% margin for the power iteration (it approaches the largest eigenvalue from below)
    constexpr double margin = 0.95;
    L.omega_max = std::sqrt(w2);
    L.damping_rate_max = c;
    L.wall_spring = margin * 2.0 / std::sqrt(w2_rest);
    L.wall_damped = margin * (-c + std::sqrt(c * c + 4.0 * w2)) / w2;
  }
  // repulsion stiffness |dF/dr| at 0.9 r0, times the ~6 sites a boundary fluid particle touches
  {
    const double r = 0.9 * m.r0, q = m.r0 / r;
    const double dFdr = m.f0_rep * (9.0 * std::pow(q, 8) - 5.0 * std::pow(q, 4)) / (r * r);
    L.coupling = 2.0 / std::sqrt(6.0 * dFdr / m.fluid_mass0);
  }
  m.dt = m.relaxation() ? p.relaxation_dt_safety * L.min() : p.time_step;
  // validated under either method: it is the dynamic method's step, and a file that names an
  // unstable one is wrong even while steady.method = relaxation picks its own
  if (p.time_step > L.min())
    throw InputError(fmt::format(
        "numerics.time_step_s = {:.3g} is not allowed at {} resolution: it exceeds a stability limit "
        "(CFL 0.25 h/c0 = {:.3g} s, viscous {:.3g} s, wall spring {:.3g} s, damped contracted wall {:.3g} s, "
        "wall-fluid coupling {:.3g} s); "
        "allowed: a time step <= {:.3g} s",
        p.time_step, to_string(res), L.cfl, L.viscous, L.wall_spring, L.wall_damped, L.coupling, L.min()));
}

}  // namespace celldry
