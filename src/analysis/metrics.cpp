#include "analysis/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "physics/laws.hpp"

namespace celldry {

Outline projected_outline(const std::vector<Vec3>& points, int axis) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  std::vector<std::array<double, 2>> p(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) p[i] = {points[i][u], points[i][v]};
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  Outline o;
  if (p.size() < 3) return o;
  auto turn = [](const std::array<double, 2>& o_, const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return (a[0] - o_[0]) * (b[1] - o_[1]) - (a[1] - o_[1]) * (b[0] - o_[0]);
  };
  // Andrew's monotone chain
  std::vector<std::array<double, 2>> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && turn(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    o.area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
    o.perimeter += std::hypot(b[0] - a[0], b[1] - a[1]);
  }
  o.diameter = std::sqrt(4.0 * o.area / std::numbers::pi);
  o.roundness = 4.0 * std::numbers::pi * o.area / (o.perimeter * o.perimeter);
  return o;
}

ProjectedMetrics projected_metrics(const std::vector<Vec3>& points) {
  ProjectedMetrics pm;
  double dmin = 1e300, dmax = -1e300;
  for (int a = 0; a < 3; ++a) {
    pm.views[a] = projected_outline(points, a);
    pm.mean.area += pm.views[a].area / 3.0;
    pm.mean.perimeter += pm.views[a].perimeter / 3.0;
    pm.mean.diameter += pm.views[a].diameter / 3.0;
    pm.mean.roundness += pm.views[a].roundness / 3.0;
    dmin = std::min(dmin, pm.views[a].diameter);
    dmax = std::max(dmax, pm.views[a].diameter);
  }
  pm.diameter_spread = dmax - dmin;
  return pm;
}

WallGeometry wall_geometry(const Model& m, const State& s) {
  WallGeometry g;
  const int nv = s.n_wall();
  for (const auto& x : s.xw) g.centroid += x;
  g.centroid = g.centroid / nv;
  for (const auto& x : s.xw) g.mean_radius += norm(x - g.centroid);
  g.mean_radius /= nv;
  for (const auto& t : m.top.triangles) {
    const Vec3 a = s.xw[t[0]] - g.centroid, b = s.xw[t[1]] - g.centroid, c = s.xw[t[2]] - g.centroid;
    g.volume += dot(a, cross(b, c)) / 6.0;
    g.area += 0.5 * norm(cross(b - a, c - a));
  }
  return g;
}

FluidSummary fluid_summary(const Model& m, const State& s) {
  FluidSummary f;
  const int n = s.n_fluid();
  // centre-of-mass velocity of the whole cell: a rigid drift is not deformation
  Vec3 mom{};
  double mtot = 0;
  for (int i = 0; i < n; ++i) { mom += s.vf[i] * s.mass[i]; mtot += s.mass[i]; }
  for (const auto& v : s.vw) { mom += v * s.wall_mass; mtot += s.wall_mass; }
  const Vec3 vcm = mtot > 0 ? mom / mtot : Vec3{};
  double v2 = 0;
  f.min_density = 1e300;
  f.max_density = -1e300;
  for (int i = 0; i < n; ++i) {
    f.mean_pressure += law::tait_pressure(s.rho[i], m.p.density, m.p.compression_modulus, m.p.eos_exponent, s.turgor);
    f.volume += s.mass[i] / s.rho[i];
    f.total_mass += s.mass[i];
    v2 += norm2(s.vf[i] - vcm);
    f.kinetic_energy += 0.5 * s.mass[i] * norm2(s.vf[i]);
    f.min_density = std::min(f.min_density, s.rho[i]);
    f.max_density = std::max(f.max_density, s.rho[i]);
  }
  for (const auto& v : s.vw) f.kinetic_energy += 0.5 * s.wall_mass * norm2(v);
  if (n > 0) {
    f.mean_pressure /= n;
    f.rms_speed = std::sqrt(v2 / n);
  }
  f.radius = std::cbrt(3.0 * f.volume / (4.0 * std::numbers::pi));
  return f;
}

std::vector<Vec3> plane_normals(int n) {
  std::vector<Vec3> out = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const int extra = std::max(0, n - 3);
  for (int i = 0; i < extra; ++i) {
    const double z = 1.0 - (i + 0.5) / extra;  // upper hemisphere
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    out.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
  }
  out.resize(static_cast<std::size_t>(n));
  return out;
}

Consistency model_consistency(const Model& m, const State& s) {
  Consistency c;
  const auto g = wall_geometry(m, s);
  const auto f = fluid_summary(m, s);
  const auto& top = m.top;
  const bool contraction = !s.bond_ref.empty() && s.contraction_factor != 1.0;
  const bool one_sided = m.p.contraction_mode == "one_sided";
  const bool axial = m.p.damping_mode == "axial";
  const auto normals = plane_normals(m.p.mce_planes);
  double sum = 0;
  for (const auto& nrm : normals) {
    double hoop = 0;
    for (std::size_t k = 0; k < top.bonds.size(); ++k) {
      const int a = top.bonds[k][0], b = top.bonds[k][1];
      const double sa = dot(s.xw[a] - g.centroid, nrm), sb = dot(s.xw[b] - g.centroid, nrm);
      if ((sa > 0) == (sb > 0)) continue;
      const Vec3 d = s.xw[b] - s.xw[a];
      const double l = norm(d);
      const Vec3 n = d / l;
      double T = law::StiffBond{m.bond_coeff[k], top.bond_l0[k]}.tension(l);
      if (contraction)
        T += law::Contraction{m.p.contraction_stiffness, s.bond_ref[k] * s.contraction_factor, one_sided}.tension(l);
      const Vec3 vab = s.vw[a] - s.vw[b];
      const Vec3 fa = n * T + (axial ? n * (-m.p.damping * dot(vab, n)) : vab * (-m.p.damping));
      // force on the vertex above the plane, pulling it back across: hoop = -(force on upper) . n
      const Vec3 f_upper = sa > 0 ? fa : -fa;
      hoop -= dot(f_upper, nrm);
    }
    // bending hinges straddling the plane transmit force across it too
    if (m.p.mce_include_bending && m.p.bending_stiffness > 0) {
      const bool metric = m.p.bending_length == "metric";
      for (std::size_t k = 0; k < top.hinges.size(); ++k) {
        const auto& hg = top.hinges[k];
        int above = 0;
        for (int v : hg) above += dot(s.xw[v] - g.centroid, nrm) > 0 ? 1 : 0;
        if (above == 0 || above == 4) continue;
        Vec3 fh[4];
        law::Hinge{m.p.bending_stiffness, metric ? 1.0 : top.bond_l0[k]}.forces(s.xw[hg[0]], s.xw[hg[1]], s.xw[hg[2]],
                                                                                s.xw[hg[3]], fh);
        for (int q = 0; q < 4; ++q)
          if (dot(s.xw[hg[q]] - g.centroid, nrm) > 0) hoop -= dot(fh[q], nrm);
      }
    }
    sum += hoop;
  }
  c.model_hoop = sum / static_cast<double>(normals.size());
  c.pressure = f.mean_pressure;
  std::string mode = m.p.mce_radius;
  if (mode == "auto") mode = m.p.turgor_load == "wall_traction" ? "wall" : "fluid_volume";
  const double wall_volume_radius = std::cbrt(3.0 * g.volume / (4.0 * std::numbers::pi));
  if (mode == "wall") c.radius = wall_volume_radius;
  else if (mode == "wall_minus_gap") c.radius = wall_volume_radius - m.r0;
  else c.radius = f.radius;
  c.theory_hoop = c.pressure * std::numbers::pi * c.radius * c.radius;
  c.mce = (c.model_hoop - c.theory_hoop) / c.theory_hoop;
  const double tw = c.pressure * std::numbers::pi * wall_volume_radius * wall_volume_radius;
  c.mce_wall_radius = (c.model_hoop - tw) / tw;
  return c;
}

}  // namespace celldry
