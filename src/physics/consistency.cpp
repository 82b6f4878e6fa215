#include "physics/consistency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "analysis/metrics.hpp"
#include "neighbours/cell_list.hpp"
#include "physics/forces.hpp"
#include "physics/pressure.hpp"
#include "physics/sph_kernel.hpp"
#include "physics/stiff_bond.hpp"
#include "physics/terms.hpp"

namespace celldry {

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

FluidConsistency fluid_consistency(const Model& m, const State& s, int cell, const WallGeometry& wall) {
  const CellModel& cm = m.cells[cell];
  FluidConsistency out;
  if (cm.wall.size() == 0 || cm.fluid.size() == 0) return out;
  const Vec3 centre = wall.centroid;
  const double radius = wall.mean_radius;
  const double h = s.cells[cell].h, support = 2.0 * h;
  const double gauge = m.p.turgor_load == TurgorLoad::wall_traction ? gauge_reference(m, s.cells[cell]) : 0.0;
  const auto eos = law::TaitEos::from(cm.p);
  double rho_sum = 0, rho_model = 0, pressure = 0;
  for (int i = cm.fluid.begin; i < cm.fluid.end; ++i) {
    if (norm(s.xf[i] - centre) >= 0.5 * radius) continue;
    pressure += eos.pressure(s.rho[i], s.cells[cell].turgor) - gauge;
    double rho = 0;  // the particle's own share included
    for (int j = cm.fluid.begin; j < cm.fluid.end; ++j) {
      const double r = norm(s.xf[i] - s.xf[j]);
      if (r < support) rho += s.mass[j] * law::CubicSpline::W(r, h);
    }
    rho_sum += rho;
    rho_model += s.rho[i];
    ++out.bulk_particles;
  }
  if (out.bulk_particles > 0) {
    out.bulk_density = rho_model / out.bulk_particles;
    out.bulk_summation_density = rho_sum / out.bulk_particles;
    out.bulk_pressure = pressure / out.bulk_particles;
  }
  // the wall's force on every fluid particle: every site of the cell (its wall particles, then its
  // bond midpoints, as the force computation places them), by the wall-fluid law now
  std::vector<Vec3> system_sites;
  update_sites(m, s, system_sites);
  const std::span<const Vec3> sites(system_sites.data() + cm.sites.begin, static_cast<std::size_t>(cm.sites.size()));
  const law::WallFluidLJ law = wall_fluid_now(cm, s.cells[cell].h);
  CellList site_cells;  // only the sites within the force's range of a particle act on it
  site_cells.build(sites, law.range());
  std::vector<Vec3> on_fluid(static_cast<std::size_t>(cm.n_fluid()));
  // under coupling.pressure_boundary = mirror the wall also pushes through the images: their
  // forces as the force computation gives them, with every other term switched off
  std::vector<Vec3> image_force;
  if (m.p.pressure_boundary == PressureBoundary::mirror && m.p.density_method == DensityMethod::summation) {
    Workspace w;
    ForceSwitches only_images;
    only_images.sph = only_images.coupling = only_images.transfer = only_images.wall = false;
    compute_forces(m, s, w, only_images);
    image_force.resize(static_cast<std::size_t>(s.n_fluid()));
    for (int i = 0; i < s.n_fluid(); ++i) image_force[i] = w.af[i] * s.mass[i];
  }
  double volume = 0;
  for (int i = cm.fluid.begin; i < cm.fluid.end; ++i) {
    Vec3 f = image_force.empty() ? Vec3{} : image_force[i];
    site_cells.for_each_within(s.xf[i], law.range(), sites, [&](int, const Vec3& d, double r2) { f += d * law.f_over_r(r2); });
    on_fluid[i - cm.fluid.begin] = f;
    volume += s.mass[i] / s.rho[i];
  }
  const auto normals = plane_normals(m.p.mce_planes);
  double push = 0;
  for (const Vec3& n : normals)
    for (int i = cm.fluid.begin; i < cm.fluid.end; ++i)
      if (dot(s.xf[i] - centre, n) > 0) push -= dot(on_fluid[i - cm.fluid.begin], n);
  out.wall_push = push / static_cast<double>(normals.size());
  const double fluid_radius = std::cbrt(3.0 * volume / (4.0 * std::numbers::pi));
  out.pressure_push = out.bulk_pressure * std::numbers::pi * fluid_radius * fluid_radius;
  out.fluid_side_mce = std::abs(out.bulk_pressure) > 1e-3 * s.cells[cell].turgor ? out.wall_push / out.pressure_push - 1.0
                                                                                  : std::numeric_limits<double>::quiet_NaN();
  return out;
}

double wall_force_across(const Model& m, const State& s, int cell, const Vec3& point, const Vec3& nrm) {
  const CellModel& cm = m.cells[cell];
  const CellTerms terms = CellTerms::of(cm);
  const auto& top = m.top;
  const double factor = s.cells[cell].contraction_factor;
  const bool contraction = !s.bond_ref.empty() && factor != 1.0;
  {
    double hoop = 0;
    for (int k = cm.bonds.begin; k < cm.bonds.end; ++k) {
      const int a = top.bonds[k][0], b = top.bonds[k][1];
      const double sa = dot(s.xw[a] - point, nrm), sb = dot(s.xw[b] - point, nrm);
      if ((sa > 0) == (sb > 0)) continue;
      const Vec3 d = s.xw[b] - s.xw[a];
      const double l = norm(d);
      const Vec3 n = d / l;
      double T = law::StiffBond{m.bond_coeff[k], top.bond_l0[k]}.shrunk(s.cells[cell].rest_factor).tension(l);
      if (contraction) T += terms.drying.bond(s.bond_ref[k], factor).tension(l);
      const Vec3 fa = n * T + terms.dashpot.force(n, s.vw[a] - s.vw[b]);
      // force on the vertex above the plane, pulling it back across: hoop = -(force on upper) . n
      const Vec3 f_upper = sa > 0 ? fa : -fa;
      hoop -= dot(f_upper, nrm);
    }
    // bending hinges straddling the plane transmit force across it too
    if (m.p.mce_include_bending && terms.bending.kb > 0) {
      for (int k = cm.bonds.begin; k < cm.bonds.end; ++k) {
        const auto& hg = top.hinges[k];
        int above = 0;
        for (int v : hg) above += dot(s.xw[v] - point, nrm) > 0 ? 1 : 0;
        if (above == 0 || above == 4) continue;
        Vec3 fh[4];
        terms.bending.hinge(top.bond_l0[k]).forces(s.xw[hg[0]], s.xw[hg[1]], s.xw[hg[2]], s.xw[hg[3]], fh);
        for (int q = 0; q < 4; ++q)
          if (dot(s.xw[hg[q]] - point, nrm) > 0) hoop -= dot(fh[q], nrm);
      }
    }
    return hoop;
  }
}

Consistency model_consistency(const Model& m, const State& s, int cell) {
  Consistency c;
  const CellModel& cm = m.cells[cell];
  const auto g = wall_geometry(m, s, cell);
  const auto f = fluid_summary(m, s, cell, fluid_pressures(m, s));
  const auto normals = plane_normals(m.p.mce_planes);
  double sum = 0;
  for (const auto& nrm : normals) sum += wall_force_across(m, s, cell, g.centroid, nrm);
  c.model_hoop = sum / static_cast<double>(normals.size());
  c.pressure = f.mean_pressure;
  MceRadius mode = m.p.mce_radius;
  if (mode == MceRadius::automatic)
    mode = m.p.turgor_load == TurgorLoad::wall_traction ? MceRadius::wall : MceRadius::fluid_volume;
  const double wall_volume_radius = std::cbrt(3.0 * g.volume / (4.0 * std::numbers::pi));
  if (mode == MceRadius::wall) c.radius = wall_volume_radius;
  else if (mode == MceRadius::wall_minus_gap) c.radius = wall_volume_radius - wall_fluid_now(cm, s.cells[cell].h).r0;
  else c.radius = f.radius;
  c.theory_hoop = c.pressure * std::numbers::pi * c.radius * c.radius;
  c.mce = (c.model_hoop - c.theory_hoop) / c.theory_hoop;
  const double tw = c.pressure * std::numbers::pi * wall_volume_radius * wall_volume_radius;
  c.mce_wall_radius = (c.model_hoop - tw) / tw;
  return c;
}

double cut_area(const Model& m, const State& s, int cell, const Vec3& point, const Vec3& nrm) {
  // the cell's wall above the plane (each triangle clipped to the half-space) has the area vector
  // A n of the opening it leaves in the plane: the closed surface of the part above the plane has
  // none in all
  Vec3 cap{};
  for (int k = m.cells[cell].triangles.begin; k < m.cells[cell].triangles.end; ++k) {
    const auto& t = m.top.triangles[k];
    Vec3 poly[4];
    int n = 0;
    for (int e = 0; e < 3; ++e) {
      const Vec3 &p = s.xw[t[e]], &q = s.xw[t[(e + 1) % 3]];
      const double dp = dot(p - point, nrm), dq = dot(q - point, nrm);
      if (dp > 0) poly[n++] = p;
      if ((dp > 0) != (dq > 0)) poly[n++] = p + (q - p) * (dp / (dp - dq));
    }
    for (int v = 1; v + 1 < n; ++v) cap += cross(poly[v] - poly[0], poly[v + 1] - poly[0]) * 0.5;
  }
  return dot(cap, nrm);
}

TissueConsistency tissue_consistency(const Model& m, const State& s, const std::vector<Vec3>& ftissue) {
  TissueConsistency out;
  const int nc = m.n_cells();
  std::vector<WallGeometry> g;
  std::vector<double> pressure;
  const std::vector<double> p_all = fluid_pressures(m, s);
  for (int c = 0; c < nc; ++c) {
    g.push_back(wall_geometry(m, s, c));
    pressure.push_back(fluid_summary(m, s, c, p_all).mean_pressure);
  }
  const Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  out.largest_error = 0;
  for (int plane_cell = 0; plane_cell < nc; ++plane_cell)
    for (const Vec3& nrm : axes) {
      const Vec3 point = g[plane_cell].centroid;
      double model = 0, theory = 0;
      for (int c = 0; c < nc; ++c) {
        const double area = cut_area(m, s, c, point, nrm);
        if (area <= 0) continue;  // the plane misses the cell
        theory += pressure[c] * area;
        model += wall_force_across(m, s, c, point, nrm);
      }
      // the forces between cells on the wall particles above the plane: only the pairs and
      // bonds that cross it add up to anything
      Vec3 between{};
      if (ftissue.size() == s.xw.size())
        for (int i = 0; i < s.n_wall(); ++i)
          if (dot(s.xw[i] - point, nrm) > 0) between += ftissue[i];
      model -= dot(between, nrm);
      out.model += model;
      out.theory += theory;
      out.largest_error = std::max(out.largest_error, std::abs(model / theory - 1.0));
      ++out.planes;
    }
  out.error = out.model / out.theory - 1.0;
  return out;
}

}  // namespace celldry
