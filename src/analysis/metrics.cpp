#include "analysis/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <omp.h>

#include "geometry/inside.hpp"

namespace celldry {

namespace {

using P2 = std::array<double, 2>;

Outline finish(double area, double perimeter) {
  Outline o;
  o.area = area;
  o.perimeter = perimeter;
  o.diameter = std::sqrt(4.0 * area / std::numbers::pi);
  o.roundness = perimeter > 0 ? 4.0 * std::numbers::pi * area / (perimeter * perimeter) : 0.0;
  return o;
}

Outline convex_hull_outline(std::vector<P2> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return Outline{};
  auto turn = [](const P2& o_, const P2& a, const P2& b) {
    return (a[0] - o_[0]) * (b[1] - o_[1]) - (a[1] - o_[1]) * (b[0] - o_[0]);
  };
  // Andrew's monotone chain
  std::vector<P2> hull(2 * p.size());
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
  double area = 0, perimeter = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
    perimeter += std::hypot(b[0] - a[0], b[1] - a[1]);
  }
  return finish(area, perimeter);
}

/// Coverage image of the union of projected triangles, then the 0.5 iso-contour's length.
Outline raster_outline(const std::vector<P2>& p, const std::vector<std::array<int, 3>>& tris, double pixel, int ss) {
  if (p.empty() || tris.empty() || !(pixel > 0) || ss < 1) return Outline{};
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& q : p)
    for (int d = 0; d < 2; ++d) { lo[d] = std::min(lo[d], q[d]); hi[d] = std::max(hi[d], q[d]); }
  // five empty pixels of margin on each side so the blurred contour closes inside the image
  const double width = std::ceil((hi[0] - lo[0]) / pixel) + 10, height = std::ceil((hi[1] - lo[1]) / pixel) + 10;
  // a wall spread over many times its size (the last state of a run that blew up, measured for its
  // report) would need more memory than the machine has: its outline is left empty instead
  if (!(width * ss * height * ss <= 2.5e8)) return Outline{};
  const int nx = static_cast<int>(width), ny = static_cast<int>(height);
  const double ox = lo[0] - 5 * pixel, oy = lo[1] - 5 * pixel;
  const double sub = pixel / ss;
  const int sx = nx * ss, sy = ny * ss;
  std::vector<unsigned char> covered(static_cast<std::size_t>(sx) * sy, 0);
  // each thread fills its own band of rows, testing every triangle there: the same image for any
  // thread count
#pragma omp parallel
  {
    const int nt = omp_get_num_threads(), th = omp_get_thread_num();
    const int band_lo = static_cast<int>(static_cast<long>(sy) * th / nt);
    const int band_hi = static_cast<int>(static_cast<long>(sy) * (th + 1) / nt);
    for (const auto& t : tris) {
      const P2 &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
      const double det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      if (std::abs(det) < 1e-300) continue;  // edge-on triangle covers no area
      const double xmin = std::min({a[0], b[0], c[0]}), xmax = std::max({a[0], b[0], c[0]});
      const double ymin = std::min({a[1], b[1], c[1]}), ymax = std::max({a[1], b[1], c[1]});
      const int i0 = std::max(0, static_cast<int>(std::floor((xmin - ox) / sub - 0.5)));
      const int i1 = std::min(sx - 1, static_cast<int>(std::ceil((xmax - ox) / sub - 0.5)));
      const int j0 = std::max(band_lo, static_cast<int>(std::floor((ymin - oy) / sub - 0.5)));
      const int j1 = std::min(band_hi - 1, static_cast<int>(std::ceil((ymax - oy) / sub - 0.5)));
      for (int j = j0; j <= j1; ++j) {
        const double y = oy + (j + 0.5) * sub;
        for (int i = i0; i <= i1; ++i) {
          const double x = ox + (i + 0.5) * sub;
          // barycentric sign test, either orientation (the far side of the cell faces the other way)
          const double w0 = (b[0] - x) * (c[1] - y) - (b[1] - y) * (c[0] - x);
          const double w1 = (c[0] - x) * (a[1] - y) - (c[1] - y) * (a[0] - x);
          const double w2 = (a[0] - x) * (b[1] - y) - (a[1] - y) * (b[0] - x);
          if ((w0 >= 0 && w1 >= 0 && w2 >= 0) || (w0 <= 0 && w1 <= 0 && w2 <= 0))
            covered[static_cast<std::size_t>(j) * sx + i] = 1;
        }
      }
    }
  }
  std::vector<double> cov(static_cast<std::size_t>(nx) * ny, 0.0);
  std::size_t count = 0;
  for (int j = 0; j < sy; ++j)
    for (int i = 0; i < sx; ++i)
      if (covered[static_cast<std::size_t>(j) * sx + i]) {
        cov[static_cast<std::size_t>(j / ss) * nx + i / ss] += 1.0 / (ss * ss);
        ++count;
      }
  const double area = static_cast<double>(count) * sub * sub;
  // Gaussian blur (sigma = 1 pixel, separable, 7 taps) before tracing: the box-filtered coverage of
  // an oblique edge is not linear across the edge, so interpolated crossings wobble with the
  // sub-pixel phase and the contour's length would be ~0.3% too long at any pixel size; a smooth
  // symmetric profile puts the 0.5 level on the edge.
  {
    const double w[4] = {1.0, std::exp(-0.5), std::exp(-2.0), std::exp(-4.5)};
    const double norm_w = w[0] + 2 * (w[1] + w[2] + w[3]);
    // one 1-D pass along x (dx = 1) or y (dy = 1), from `in` to `out`
    auto pass = [&](const std::vector<double>& in, std::vector<double>& out, int dx, int dy) {
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          double acc = 0;
          for (int d = -3; d <= 3; ++d) {
            const int ii = i + d * dx, jj = j + d * dy;
            if (ii >= 0 && ii < nx && jj >= 0 && jj < ny) acc += w[std::abs(d)] * in[static_cast<std::size_t>(jj) * nx + ii];
          }
          out[static_cast<std::size_t>(j) * nx + i] = acc / norm_w;
        }
    };
    std::vector<double> tmp(cov.size(), 0.0);
    pass(cov, tmp, 1, 0);
    pass(tmp, cov, 0, 1);
  }
  // marching squares on the pixel-centre grid at iso-level 0.5
  auto val = [&](int i, int j) { return cov[static_cast<std::size_t>(j) * nx + i]; };
  double perimeter = 0;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const double v[4] = {val(i, j), val(i + 1, j), val(i + 1, j + 1), val(i, j + 1)};
      const P2 corner[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      P2 cut[4];
      int n = 0;
      for (int e = 0; e < 4; ++e) {
        const double va = v[e], vb = v[(e + 1) % 4];
        if ((va >= 0.5) == (vb >= 0.5)) continue;
        const double t = (0.5 - va) / (vb - va);
        const P2& ca = corner[e];
        const P2& cb = corner[(e + 1) % 4];
        cut[n++] = {ca[0] + t * (cb[0] - ca[0]), ca[1] + t * (cb[1] - ca[1])};
      }
      auto len = [&](const P2& q, const P2& r) { return pixel * std::hypot(q[0] - r[0], q[1] - r[1]); };
      if (n == 2) {
        perimeter += len(cut[0], cut[1]);
      } else if (n == 4) {
        // saddle: decide by the centre value which pairs of crossings are joined
        const double centre = 0.25 * (v[0] + v[1] + v[2] + v[3]);
        const bool joined_03 = (centre >= 0.5) == (v[0] >= 0.5);
        if (joined_03) perimeter += len(cut[0], cut[1]) + len(cut[2], cut[3]);
        else perimeter += len(cut[0], cut[3]) + len(cut[1], cut[2]);
      }
    }
  return finish(area, perimeter);
}

}  // namespace

Outline projected_outline(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles, int axis,
                          const OutlineOptions& opt) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  std::vector<P2> p(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) p[i] = {x[i][u], x[i][v]};
  if (opt.method == OutlineMethod::convex_hull) return convex_hull_outline(std::move(p));
  return raster_outline(p, triangles, opt.pixel, opt.supersample);
}

ProjectedMetrics projected_metrics(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles,
                                   const OutlineOptions& opt) {
  ProjectedMetrics pm;
  Outline lo, hi;
  lo.area = lo.perimeter = lo.diameter = lo.roundness = 1e300;
  hi.area = hi.perimeter = hi.diameter = hi.roundness = -1e300;
  for (int a = 0; a < 3; ++a) {
    const Outline o = projected_outline(x, triangles, a, opt);
    pm.views[a] = o;
    pm.mean.area += o.area / 3.0;
    pm.mean.perimeter += o.perimeter / 3.0;
    pm.mean.diameter += o.diameter / 3.0;
    pm.mean.roundness += o.roundness / 3.0;
    lo.area = std::min(lo.area, o.area); hi.area = std::max(hi.area, o.area);
    lo.perimeter = std::min(lo.perimeter, o.perimeter); hi.perimeter = std::max(hi.perimeter, o.perimeter);
    lo.diameter = std::min(lo.diameter, o.diameter); hi.diameter = std::max(hi.diameter, o.diameter);
    lo.roundness = std::min(lo.roundness, o.roundness); hi.roundness = std::max(hi.roundness, o.roundness);
  }
  pm.spread = Outline{hi.area - lo.area, hi.perimeter - lo.perimeter, hi.diameter - lo.diameter,
                      hi.roundness - lo.roundness};
  return pm;
}

OutlineOptions outline_options(const Params& p) {
  OutlineOptions o;
  o.method = p.outline_method;
  o.pixel = p.radius / p.pixels_per_radius;
  o.supersample = p.outline_supersample;
  return o;
}

CellSurface cell_surface(const Model& m, const State& s, int cell) {
  const CellModel& c = m.cells[cell];
  CellSurface out;
  out.x.assign(s.xw.begin() + c.wall.begin, s.xw.begin() + c.wall.end);
  for (int k = c.triangles.begin; k < c.triangles.end; ++k) {
    std::array<int, 3> t = m.top.triangles[k];
    for (int& v : t) v -= c.wall.begin;
    out.triangles.push_back(t);
  }
  return out;
}

WallGeometry wall_geometry(const Model& m, const State& s, int cell) {
  const CellModel& c = m.cells[cell];
  WallGeometry g;
  const int nv = c.n_wall();
  for (int i = c.wall.begin; i < c.wall.end; ++i) g.centroid += s.xw[i];
  g.centroid = g.centroid / nv;
  for (int i = c.wall.begin; i < c.wall.end; ++i) g.mean_radius += norm(s.xw[i] - g.centroid);
  g.mean_radius /= nv;
  for (int k = c.triangles.begin; k < c.triangles.end; ++k) {
    const auto& t = m.top.triangles[k];
    const Vec3 a = s.xw[t[0]] - g.centroid, b = s.xw[t[1]] - g.centroid, cc = s.xw[t[2]] - g.centroid;
    g.volume += dot(a, cross(b, cc)) / 6.0;
    g.area += 0.5 * norm(cross(b - a, cc - a));
  }
  return g;
}

FluidSummary fluid_summary(const Model& m, const State& s, int cell, const std::vector<double>& pressure) {
  const CellModel& c = m.cells[cell];
  FluidSummary f;
  const int n = c.n_fluid();
  // centre-of-mass velocity of the whole cell: a rigid drift is not deformation
  Vec3 mom{};
  double mtot = 0;
  for (int i = c.fluid.begin; i < c.fluid.end; ++i) { mom += s.vf[i] * s.mass[i]; mtot += s.mass[i]; }
  for (int i = c.wall.begin; i < c.wall.end; ++i) { mom += s.vw[i] * c.wall_mass; mtot += c.wall_mass; }
  const Vec3 vcm = mtot > 0 ? mom / mtot : Vec3{};
  double v2 = 0;
  f.min_density = 1e300;
  f.max_density = -1e300;
  for (int i = c.fluid.begin; i < c.fluid.end; ++i) {
    f.mean_pressure += pressure[i];
    f.volume += s.mass[i] / s.rho[i];
    f.total_mass += s.mass[i];
    v2 += norm2(s.vf[i] - vcm);
    f.kinetic_energy += 0.5 * s.mass[i] * norm2(s.vf[i]);
    f.min_density = std::min(f.min_density, s.rho[i]);
    f.max_density = std::max(f.max_density, s.rho[i]);
  }
  for (int i = c.wall.begin; i < c.wall.end; ++i) f.kinetic_energy += 0.5 * c.wall_mass * norm2(s.vw[i]);
  if (n > 0) {
    f.mean_pressure /= n;
    f.rms_speed = std::sqrt(v2 / n);
  }
  f.radius = std::cbrt(3.0 * f.volume / (4.0 * std::numbers::pi));
  return f;
}

double winding_number(const Vec3& p, const Model& m, const State& s, int cell) {
  const Range t = m.cells[cell].triangles;
  return solid_angle_winding(p, s.xw, m.top.triangles.data() + t.begin, m.top.triangles.data() + t.end);
}

std::vector<int> wall_inside_other_cells(const Model& m, const State& s) {
  std::vector<int> inside;
  const int nc = m.n_cells();
  if (nc < 2) return inside;
  // each cell's wall as a surface whose winding number is counted along a ray (geometry/inside.hpp);
  // only the wall particles of other cells within its bounding box are tested
  std::vector<SurfaceWinding> surface;
  surface.reserve(static_cast<std::size_t>(nc));
  for (int c = 0; c < nc; ++c) {
    const Range t = m.cells[c].triangles;
    surface.emplace_back(s.xw, m.top.triangles.data() + t.begin, m.top.triangles.data() + t.end);
  }
  const int nv = s.n_wall();
  std::vector<char> flag(static_cast<std::size_t>(nv), 0);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nv; ++i)
    for (int c = 0; c < nc && !flag[i]; ++c)
      if (c != m.wall_cell[i] && surface[c].winding(s.xw[i]) > 0) flag[i] = 1;  // 0 at once outside its box
  for (int i = 0; i < nv; ++i)
    if (flag[i]) inside.push_back(i);
  return inside;
}

PrincipalStretches principal_stretches(double l01, double l02, double l12, const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  // the unstressed triangle in a plane: corner 0 at the origin, corner 1 on the first axis
  const double rx = (l01 * l01 + l02 * l02 - l12 * l12) / (2.0 * l01);
  const double ry = std::sqrt(std::max(0.0, l02 * l02 - rx * rx));
  // the current triangle in its own plane, the same way
  const Vec3 e1 = x1 - x0, e2 = x2 - x0;
  const double c1 = norm(e1);
  const Vec3 u = e1 / c1;
  const double cx = dot(e2, u), cy = norm(e2 - u * cx);
  // F maps the reference edges (l01, 0) and (rx, ry) to (c1, 0) and (cx, cy): F = [c1 f12; 0 f22]
  const double f11 = c1 / l01, f12 = (cx - f11 * rx) / ry, f22 = cy / ry;
  // C = F^T F and its eigenvalues
  const double a = f11 * f11, b = f11 * f12, d = f12 * f12 + f22 * f22;
  const double mean = 0.5 * (a + d), diff = 0.5 * (a - d), radius = std::sqrt(diff * diff + b * b);
  return {std::sqrt(mean + radius), std::sqrt(std::max(0.0, mean - radius))};
}

double largest_principal_stretch(double l01, double l02, double l12, const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  return principal_stretches(l01, l02, l12, x0, x1, x2).largest;
}

}  // namespace celldry
