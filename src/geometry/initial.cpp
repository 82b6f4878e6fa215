#include "geometry/initial.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "neighbours/cell_list.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace celldry {

std::vector<Vec3> sphere_points(int n, std::uint64_t seed, int relax_iterations) {
  std::vector<Vec3> p(static_cast<std::size_t>(n));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    double z = 1.0 - (2.0 * i + 1.0) / n;
    double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    p[i] = {r * std::cos(golden * i), r * std::sin(golden * i), z};
  }
  // Relaxation by short-range repulsion projected on the sphere (evens out the seam defects): each
  // point is pushed by its neighbours within 2.5 d (d the mean spacing), summed in increasing
  // neighbour index. The neighbours come from a cell list rebuilt every sweep, so a sweep costs
  // O(n); skipped for very large shells, where the Fibonacci lattice alone is used.
  if (n <= 20000) {
    const double d = std::sqrt(4.0 * std::numbers::pi / n);
    const double cut2 = 2.5 * d * 2.5 * d;
    // the cell list's radius test is a superset of r^2 < cut2; the exact test is below
    const double search = 2.5 * d * (1.0 + 1e-9);
    CellList cells;
    std::vector<Vec3> f(p.size());
    for (int it = 0; it < relax_iterations; ++it) {
      cells.build(p, search);
#pragma omp parallel
      {
        std::vector<int> near;
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
          near.clear();
          cells.for_each_within(p[i], search, p, [&](int j, const Vec3&, double r2) {
            if (j != i && r2 < cut2) near.push_back(j);
          });
          std::sort(near.begin(), near.end());
          Vec3 acc{};
          for (int j : near) {
            const Vec3 r = p[i] - p[j];
            const double r2 = norm2(r);
            acc += r * (1.0 / (r2 * std::sqrt(r2)));
          }
          f[i] = acc;
        }
      }
      for (int i = 0; i < n; ++i) {
        Vec3 t = f[i] - p[i] * dot(f[i], p[i]);  // tangential part
        Vec3 q = p[i] + t * (0.02 * d * d * d);
        p[i] = q / norm(q);
      }
    }
  }
  // Random rotation (uniform quaternion) from the seed.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  double a = std::sqrt(1 - u1) * std::sin(2 * std::numbers::pi * u2), b = std::sqrt(1 - u1) * std::cos(2 * std::numbers::pi * u2);
  double c = std::sqrt(u1) * std::sin(2 * std::numbers::pi * u3), w = std::sqrt(u1) * std::cos(2 * std::numbers::pi * u3);
  const double R[3][3] = {{1 - 2 * (b * b + c * c), 2 * (a * b - c * w), 2 * (a * c + b * w)},
                          {2 * (a * b + c * w), 1 - 2 * (a * a + c * c), 2 * (b * c - a * w)},
                          {2 * (a * c - b * w), 2 * (b * c + a * w), 1 - 2 * (a * a + b * b)}};
  for (auto& q : p) {
    Vec3 r{R[0][0] * q.x + R[0][1] * q.y + R[0][2] * q.z, R[1][0] * q.x + R[1][1] * q.y + R[1][2] * q.z,
           R[2][0] * q.x + R[2][1] * q.y + R[2][2] * q.z};
    q = r / norm(r);
  }
  return p;
}

std::vector<std::array<int, 3>> convex_hull_triangles(const std::vector<Vec3>& points) {
  const int n = static_cast<int>(points.size());
  if (n < 4) throw std::invalid_argument("convex hull needs at least 4 points");
  std::vector<coordT> coords(3 * points.size());
  for (int i = 0; i < n; ++i) {
    coords[3 * i] = points[i].x;
    coords[3 * i + 1] = points[i].y;
    coords[3 * i + 2] = points[i].z;
  }
  qhT qh_qh;
  qhT* qh = &qh_qh;
  QHULL_LIB_CHECK
  qh_zero(qh, stderr);
  char cmd[] = "qhull Qt";  // triangulated output
  int code = qh_new_qhull(qh, 3, n, coords.data(), False, cmd, nullptr, stderr);
  std::vector<std::array<int, 3>> tris;
  if (code == 0) {
    facetT* facet;
    FORALLfacets {
      std::array<int, 3> t{};
      int k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        if (k < 3) t[k] = qh_pointid(qh, vertex->point);
        ++k;
      }
      if (k != 3) { code = -1; break; }
      Vec3 nrm = cross(points[t[1]] - points[t[0]], points[t[2]] - points[t[0]]);
      Vec3 ctr = (points[t[0]] + points[t[1]] + points[t[2]]) / 3.0;
      if (dot(nrm, ctr) < 0) std::swap(t[1], t[2]);
      tris.push_back(t);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (code != 0) throw std::runtime_error(fmt::format("Qhull failed to triangulate the wall (code {})", code));
  // Deterministic order independent of Qhull internals.
  for (auto& t : tris) {
    auto m = std::min_element(t.begin(), t.end()) - t.begin();
    std::rotate(t.begin(), t.begin() + m, t.end());
  }
  std::sort(tris.begin(), tris.end());
  return tris;
}

namespace {
/// Vertex -> item incidence as CSR: `each(k, emit)` calls emit(vertex, value) for item k; the
/// values under each vertex come in increasing item order.
template <class Each>
void incidence(int nv, int n_items, Each each, std::vector<int>& offset, std::vector<int>& entries) {
  offset.assign(static_cast<std::size_t>(nv) + 1, 0);
  for (int k = 0; k < n_items; ++k) each(k, [&](int v, int) { ++offset[v + 1]; });
  for (int i = 0; i < nv; ++i) offset[i + 1] += offset[i];
  entries.resize(static_cast<std::size_t>(offset[nv]));
  std::vector<int> fill(offset.begin(), offset.end() - 1);
  for (int k = 0; k < n_items; ++k) each(k, [&](int v, int value) { entries[fill[v]++] = value; });
}
}  // namespace

WallTopology build_topology(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles) {
  WallTopology top;
  top.n_vertices = static_cast<int>(x.size());
  top.triangles = triangles;
  // edge (min,max) -> {bond id}; record the triangle in which the edge runs a->b and b->a.
  std::map<std::pair<int, int>, int> edge_id;
  std::vector<std::array<int, 2>> opposite;  // per bond: vertex opposite in the a->b triangle, in the b->a one
  for (const auto& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      int a = t[e], b = t[(e + 1) % 3], c = t[(e + 2) % 3];
      auto key = std::minmax(a, b);
      auto [it, fresh] = edge_id.try_emplace({key.first, key.second}, static_cast<int>(top.bonds.size()));
      if (fresh) {
        top.bonds.push_back({key.first, key.second});
        opposite.push_back({-1, -1});
      }
      // slot 0: triangle where the edge runs first->second; slot 1: second->first
      int slot = (a == key.first) ? 0 : 1;
      if (opposite[it->second][slot] != -1)
        throw std::runtime_error("wall mesh is not a closed oriented manifold (edge used twice in one direction)");
      opposite[it->second][slot] = c;
    }
  }
  const int nb = static_cast<int>(top.bonds.size());
  top.bond_l0.resize(nb);
  top.bond_area.assign(nb, 0.0);
  top.hinges.resize(nb);
  for (int k = 0; k < nb; ++k) {
    auto [a, b] = top.bonds[k];
    if (opposite[k][0] < 0 || opposite[k][1] < 0) throw std::runtime_error("wall mesh is not closed (open edge)");
    top.bond_l0[k] = norm(x[b] - x[a]);
    top.hinges[k] = {a, b, opposite[k][0], opposite[k][1]};  // (a,b,c) and (b,a,d) outward
  }
  for (const auto& t : triangles) {
    double area = 0.5 * norm(cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]));
    for (int e = 0; e < 3; ++e) {
      auto key = std::minmax(t[e], t[(e + 1) % 3]);
      top.bond_area[edge_id.at({key.first, key.second})] += area / 3.0;
    }
  }
  build_incidence(top);
  return top;
}

void build_incidence(WallTopology& top) {
  const int nv = top.n_vertices, nb = static_cast<int>(top.bonds.size());
  incidence(nv, nb, [&](int k, auto&& emit) { for (int s = 0; s < 4; ++s) emit(top.hinges[k][s], s * nb + k); },
            top.vertex_hinge_offset, top.vertex_hinge_slot);
  incidence(nv, static_cast<int>(top.triangles.size()), [&](int k, auto&& emit) { for (int v : top.triangles[k]) emit(v, k); },
            top.vertex_tri_offset, top.vertex_tri);
}

std::vector<Vec3> lattice_points(double s, double rmax, LatticeKind kind) {
  std::vector<Vec3> basis;
  double a;  // cubic cell edge
  if (kind == LatticeKind::fcc) {
    a = s * std::cbrt(4.0);  // four particles per cell of volume a^3 = 4 s^3
    basis = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  } else {
    a = s;
    basis = {{0, 0, 0}};
  }
  int m = static_cast<int>(std::ceil(rmax / a)) + 1;
  std::vector<Vec3> out;
  for (int i = -m; i <= m; ++i)
    for (int j = -m; j <= m; ++j)
      for (int k = -m; k <= m; ++k)
        for (const auto& b : basis) {
          Vec3 p{(i + b.x) * a, (j + b.y) * a, (k + b.z) * a};
          if (norm(p) <= rmax) out.push_back(p);
        }
  return out;
}

void sort_slab_order(std::vector<Vec3>& points) {
  std::sort(points.begin(), points.end(), [](const Vec3& p, const Vec3& q) {
    if (p.z != q.z) return p.z < q.z;
    if (p.y != q.y) return p.y < q.y;
    return p.x < q.x;
  });
}

FluidLattice fluid_lattice(int n, double radius, double gap_over_spacing, LatticeKind kind) {
  auto count = [&](double s) {
    double rmax = radius - gap_over_spacing * s;
    return rmax <= 0 ? std::size_t{0} : lattice_points(s, rmax, kind).size();
  };
  // largest s with count(s) >= n, by bisection (count falls as s grows)
  // bracket around the spacing that fills the sphere: (4/3 pi R^3 / n)^(1/3)
  const double s_fill = std::cbrt(4.0 / 3.0 * std::numbers::pi * radius * radius * radius / n);
  double lo = 0.5 * s_fill, hi = 1.5 * s_fill;
  while (count(lo) < static_cast<std::size_t>(n)) lo *= 0.9;
  while (count(hi) >= static_cast<std::size_t>(n)) hi *= 1.1;
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    (count(mid) >= static_cast<std::size_t>(n) ? lo : hi) = mid;
  }
  const double s = lo;
  auto pts = lattice_points(s, radius - gap_over_spacing * s, kind);
  // n points closest to the centre; ties broken by coordinates for a deterministic set
  std::sort(pts.begin(), pts.end(), [](const Vec3& p, const Vec3& q) {
    double a = norm2(p), b = norm2(q);
    if (std::abs(a - b) > 1e-9 * (a + b)) return a < b;
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    return p.z < q.z;
  });
  pts.resize(static_cast<std::size_t>(n));
  sort_slab_order(pts);
  FluidLattice fl;
  fl.points = std::move(pts);
  fl.spacing = s;
  fl.volume_per_particle = s * s * s;
  return fl;
}

}  // namespace celldry
