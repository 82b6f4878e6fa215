#include "geometry/voronoi.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "geometry/initial.hpp"
#include "neighbours/cell_list.hpp"

namespace celldry {

double RoundedPolytope::level(const Vec3& x) const {
  double top = -1e300;
  for (const HalfSpace& h : planes) top = std::max(top, dot(h.n, x) - h.d);
  if (softness <= 0) return top;
  double sum = 0;
  for (const HalfSpace& h : planes) sum += std::exp((dot(h.n, x) - h.d - top) / softness);
  return top + softness * std::log(sum);
}

Vec3 RoundedPolytope::gradient(const Vec3& x) const {
  double top = -1e300;
  for (const HalfSpace& h : planes) top = std::max(top, dot(h.n, x) - h.d);
  Vec3 g{};
  double sum = 0;
  for (const HalfSpace& h : planes) {
    const double w = softness > 0 ? std::exp((dot(h.n, x) - h.d - top) / softness) : (dot(h.n, x) - h.d == top ? 1.0 : 0.0);
    g += h.n * w;
    sum += w;
  }
  return g / sum;
}

double RoundedPolytope::distance_along(const Vec3& from, const Vec3& u) const {
  if (!(level(from) < 0)) throw std::runtime_error("the point a cell's surface is cast from lies outside it");
  // f(t) = phi(from + t u) is convex, negative at 0; the rounded surface lies inside the polytope,
  // so f >= 0 where u first leaves a plane's half-space. Newton's method from there moves
  // monotonically down to the root (a convex f lies above its tangents).
  double t = 0;
  for (const HalfSpace& h : planes) {
    const double nu = dot(h.n, u);
    if (nu > 0) {
      const double leave = (h.d - dot(h.n, from)) / nu;
      t = t == 0 ? leave : std::min(t, leave);
    }
  }
  if (!(t > 0)) throw std::runtime_error("a direction leaves the cell through no face (the cell is not bounded)");
  for (int it = 0; it < 100; ++it) {
    const Vec3 x = from + u * t;
    const double f = level(x), slope = dot(gradient(x), u);
    if (!(f > 0) || !(slope > 0)) break;
    const double step = f / slope;
    t -= step;
    if (step <= 1e-14 * t) break;
  }
  return t;
}

Vec3 central_point(const std::vector<HalfSpace>& planes) {
  // gradient descent with backtracking on the convex phi of softness length/20 (length the planes'
  // mean distance from the seed), from the seed
  double length = 0;
  for (const HalfSpace& h : planes) length += h.d;
  length /= static_cast<double>(planes.size());
  RoundedPolytope soft{planes, length / 20.0};
  Vec3 x{};
  double f = soft.level(x), step = 0.1 * length;
  for (int it = 0; it < 500 && step > 1e-9 * length; ++it) {
    const Vec3 g = soft.gradient(x);
    const Vec3 trial = x - g * (step / std::max(norm(g), 1e-300));
    const double ft = soft.level(trial);
    if (ft < f) {
      x = trial, f = ft, step *= 1.2;
    } else {
      step *= 0.5;
    }
  }
  return x;
}

std::vector<std::vector<HalfSpace>> voronoi_cells(const std::vector<Vec3>& seeds, const Vec3& lo, const Vec3& hi,
                                                  double gap, const std::vector<double>& power_radii) {
  if (!power_radii.empty() && power_radii.size() != seeds.size())
    throw std::invalid_argument("voronoi_cells: one power radius per seed");
  std::vector<std::vector<HalfSpace>> cells(seeds.size());
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const Vec3 s = seeds[i];
    std::vector<HalfSpace> all;
    for (std::size_t j = 0; j < seeds.size(); ++j) {
      if (j == i) continue;
      const Vec3 e = seeds[j] - s;
      const double r = norm(e);
      if (!(r > 0)) throw std::runtime_error(fmt::format("seeds {} and {} of the Voronoi tissue coincide", i, j));
      const double w = power_radii.empty() ? 0.0 : power_radii[i] * power_radii[i] - power_radii[j] * power_radii[j];
      all.push_back({e / r, (w == 0.0 ? 0.5 * r : 0.5 * (r + w / r)) - 0.5 * gap});
    }
    all.push_back({{-1, 0, 0}, s.x - lo.x});
    all.push_back({{1, 0, 0}, hi.x - s.x});
    all.push_back({{0, -1, 0}, s.y - lo.y});
    all.push_back({{0, 1, 0}, hi.y - s.y});
    all.push_back({{0, 0, -1}, s.z - lo.z});
    all.push_back({{0, 0, 1}, hi.z - s.z});
    for (const HalfSpace& h : all)
      if (!(h.d > 0))
        throw std::runtime_error(fmt::format("seed {} of the Voronoi tissue lies outside its own shrunk cell", i));
    // Qhull's half-space intersection (n.x + offset <= 0) about the seed, a feasible point; the
    // non-redundant half-spaces are the vertices of the dual hull
    std::vector<coordT> coords(4 * all.size());
    for (std::size_t k = 0; k < all.size(); ++k) {
      coords[4 * k] = all[k].n.x, coords[4 * k + 1] = all[k].n.y, coords[4 * k + 2] = all[k].n.z;
      coords[4 * k + 3] = -all[k].d;
    }
    qhT qh_qh;
    qhT* qh = &qh_qh;
    QHULL_LIB_CHECK
    qh_zero(qh, stderr);
    char cmd[] = "qhull H0,0,0";
    int code = qh_new_qhull(qh, 4, static_cast<int>(all.size()), coords.data(), False, cmd, nullptr, stderr);
    std::vector<int> kept;
    if (code == 0) {
      vertexT* vertex;
      FORALLvertices { kept.push_back(qh_pointid(qh, vertex->point)); }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong, totlong;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (code != 0) throw std::runtime_error(fmt::format("Qhull failed on Voronoi cell {} (code {})", i, code));
    std::sort(kept.begin(), kept.end());  // in the input's order, independent of Qhull's
    for (int k : kept) cells[i].push_back(all[static_cast<std::size_t>(k)]);
  }
  return cells;
}

std::array<double, 2> mesh_volume_area(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles) {
  double v = 0, a = 0;
  for (const auto& t : triangles) {
    const Vec3 c = cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]);
    v += dot(x[t[0]], c) / 6.0;
    a += 0.5 * norm(c);
  }
  return {v, a};
}

namespace {

double angle_at(const Vec3& apex, const Vec3& a, const Vec3& b) {
  const Vec3 u = a - apex, v = b - apex;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

}  // namespace

int flip_to_delaunay(const std::vector<Vec3>& x, std::vector<std::array<int, 3>>& triangles, int max_sweeps) {
  int flips = 0;
  // directed edge (a, b) -> triangle in which it runs a -> b, kept up to date by every flip
  std::map<std::pair<int, int>, int> owner;
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t)
    for (int e = 0; e < 3; ++e) owner[{triangles[t][e], triangles[t][(e + 1) % 3]}] = t;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    std::vector<char> touched(triangles.size(), 0);
    int this_sweep = 0;
    for (int t = 0; t < static_cast<int>(triangles.size()); ++t) {
      for (int e = 0; e < 3 && !touched[t]; ++e) {
        const int a = triangles[t][e], b = triangles[t][(e + 1) % 3], c = triangles[t][(e + 2) % 3];
        if (a > b) continue;  // each edge once
        const auto it = owner.find({b, a});
        if (it == owner.end()) continue;
        const int u = it->second;
        if (touched[u]) continue;
        int d = -1;
        for (int v : triangles[u])
          if (v != a && v != b) d = v;
        if (angle_at(x[c], x[a], x[b]) + angle_at(x[d], x[a], x[b]) <= std::numbers::pi * (1 + 1e-12)) continue;
        if (owner.count({c, d}) || owner.count({d, c})) continue;  // c-d is already an edge
        // (a,b,c) and (b,a,d) -> (c,a,d) and (d,b,c): the quad's boundary b c a d keeps its
        // orientation; the edge map follows, so that every later flip sees the new edge
        for (int k : {t, u})
          for (int e2 = 0; e2 < 3; ++e2) owner.erase({triangles[k][e2], triangles[k][(e2 + 1) % 3]});
        triangles[t] = {c, a, d};
        triangles[u] = {d, b, c};
        for (int k : {t, u})
          for (int e2 = 0; e2 < 3; ++e2) owner[{triangles[k][e2], triangles[k][(e2 + 1) % 3]}] = k;
        touched[t] = touched[u] = 1;
        ++this_sweep;
      }
    }
    flips += this_sweep;
    if (this_sweep == 0) break;
  }
  return flips;
}

CellMesh mesh_rounded_polytope(const RoundedPolytope& shape, int n, std::uint64_t seed, int smoothing) {
  CellMesh m;
  const std::vector<Vec3> unit = sphere_points(n, seed);
  m.triangles = convex_hull_triangles(unit);
  const auto cast = [&](const Vec3& centre, std::vector<Vec3>& x, const std::vector<Vec3>& directions) {
    x.resize(directions.size());
    for (std::size_t i = 0; i < directions.size(); ++i) {
      const Vec3 u = directions[i] / norm(directions[i]);
      x[i] = centre + u * shape.distance_along(centre, u);
    }
  };
  // the centroid, from a first cast about a point deep inside (the cell is convex, so its
  // centroid is inside too)
  std::vector<Vec3> x;
  const Vec3 inner = central_point(shape.planes);
  cast(inner, x, unit);
  {
    Vec3 moment{};
    double volume = 0;
    for (const auto& t : m.triangles) {
      const double v = dot(x[t[0]], cross(x[t[1]], x[t[2]])) / 6.0;
      moment += (x[t[0]] + x[t[1]] + x[t[2]]) * (v / 4.0);
      volume += v;
    }
    m.centre = moment / volume;
  }
  cast(m.centre, x, unit);
  // relaxation along the surface by the sphere's short-range repulsion (sphere_points): each point
  // pushed by its neighbours within 2.5 d (d the mean spacing), the push's part along the surface
  // taken, the point cast back onto the surface from the centroid
  const double area = mesh_volume_area(x, m.triangles)[1];
  const double d = std::sqrt(area / n), cut2 = 2.5 * d * 2.5 * d, search = 2.5 * d * (1.0 + 1e-9);
  CellList cells;
  std::vector<Vec3> dir(x.size());
  std::vector<int> near;
  for (int it = 0; it < smoothing; ++it) {
    cells.build(x, search);
    for (int i = 0; i < n; ++i) {
      // summed in increasing neighbour index, so the result does not depend on the list's order
      Vec3 acc{};
      near.clear();
      cells.for_each_within(x[i], search, x, [&](int j, const Vec3&, double r2) {
        if (j != i && r2 < cut2) near.push_back(j);
      });
      std::sort(near.begin(), near.end());
      for (int j : near) {
        const Vec3 r = x[i] - x[j];
        const double r2 = norm2(r);
        acc += r * (1.0 / (r2 * std::sqrt(r2)));
      }
      Vec3 normal = shape.gradient(x[i]);
      normal = normal / norm(normal);
      const Vec3 t = acc - normal * dot(acc, normal);
      dir[i] = x[i] + t * (0.02 * d * d * d) - m.centre;
    }
    cast(m.centre, x, dir);
  }
  // the triangles: the hull of the directions from the centroid (the surface is star-shaped about
  // it, so this is a triangulation of the surface), then flipped to Delaunay on the surface
  {
    std::vector<Vec3> directions(x.size());
    for (int i = 0; i < n; ++i) directions[i] = (x[i] - m.centre) / norm(x[i] - m.centre);
    m.triangles = convex_hull_triangles(directions);
  }
  flip_to_delaunay(x, m.triangles);
  for (Vec3& v : x) v -= m.centre;
  m.x = std::move(x);
  const auto [v, a] = mesh_volume_area(m.x, m.triangles);
  m.volume = v, m.area = a;
  return m;
}

MeshQuality mesh_quality(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles) {
  MeshQuality q;
  q.shortest = 1e300, q.smallest_angle_deg = 180;
  std::map<std::pair<int, int>, double> cot;  // per undirected edge, the sum of its opposite cotangents
  double sum = 0;
  int count = 0;
  for (const auto& t : triangles)
    for (int e = 0; e < 3; ++e) {
      const int a = t[e], b = t[(e + 1) % 3], c = t[(e + 2) % 3];
      const double l = norm(x[b] - x[a]);
      q.shortest = std::min(q.shortest, l), q.longest = std::max(q.longest, l);
      sum += l, ++count;
      const double ang = angle_at(x[c], x[a], x[b]);
      q.smallest_angle_deg = std::min(q.smallest_angle_deg, ang * 180 / std::numbers::pi);
      cot[std::minmax(a, b)] += std::cos(ang) / std::sin(ang);
    }
  const double mean = sum / count;
  q.shortest /= mean, q.longest /= mean;
  for (const auto& [edge, c] : cot)
    if (c < 0) ++q.negative_cotangent;
  return q;
}

}  // namespace celldry
