#include "geometry/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/random.hpp"
#include "neighbours/cell_list.hpp"

namespace celldry {
namespace {

constexpr double Vec3::*axes[3] = {&Vec3::x, &Vec3::y, &Vec3::z};

/// Moves sphere i back inside the box along each axis; false if it is wider than the box.
bool push_inside(Vec3& x, double r, const Vec3& lo, const Vec3& hi) {
  for (const auto a : axes) {
    if (2.0 * r > hi.*a - lo.*a) return false;
    x.*a = std::clamp(x.*a, lo.*a + r, hi.*a - r);
  }
  return true;
}

/// One sweep in index order: each sphere pushed inside the box, then apart from every overlapping
/// neighbour of higher index, both moving by half the overlap (Gauss-Seidel: later spheres see the
/// moves of earlier ones). The candidates come from `list`, built from the positions at the start
/// of the sweep, searched within `reach` >= any r_i + r_j.
bool relax_sweep(std::vector<Vec3>& x, const std::vector<double>& r, const Vec3& lo, const Vec3& hi,
                 const CellList& list, double reach) {
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) {
    if (!push_inside(x[i], r[i], lo, hi)) return false;
    list.for_each_within(x[i], reach, x, [&](int j, const Vec3&, double) {
      if (j <= i) return;
      Vec3 e = x[j] - x[i];
      double d = norm(e);
      const double overlap = r[i] + r[j] - d;
      if (!(overlap > 0)) return;
      // coincident centres: apart along x, a deterministic choice
      e = d > 0 ? e / d : Vec3{1, 0, 0};
      x[i] -= e * (0.5 * overlap);
      x[j] += e * (0.5 * overlap);
    });
  }
  return true;
}

double overlap_with(const std::vector<Vec3>& x, const std::vector<double>& r, const Vec3& lo, const Vec3& hi,
                    const CellList& list, double reach) {
  double worst = 0;
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) {
    for (const auto a : axes) worst = std::max({worst, lo.*a - (x[i].*a - r[i]), (x[i].*a + r[i]) - hi.*a});
    list.for_each_within(x[i], reach, x, [&](int j, const Vec3&, double r2) {
      if (j != i) worst = std::max(worst, r[i] + r[j] - std::sqrt(r2));
    });
  }
  return worst;
}

}  // namespace

double largest_overlap(const SpherePacking& packing, const Vec3& lo, const Vec3& hi) {
  if (packing.centre.empty()) return 0;
  const double reach = 2.0 * *std::max_element(packing.radius.begin(), packing.radius.end());
  CellList list;
  list.build(packing.centre, reach);
  return overlap_with(packing.centre, packing.radius, lo, hi, list, reach);
}

SpherePacking random_sphere_packing(int n, const Vec3& lo, const Vec3& hi, double cv, std::uint64_t seed) {
  if (n < 1) throw std::invalid_argument("random_sphere_packing: no spheres");
  const Vec3 size = hi - lo;
  if (!(size.x > 0 && size.y > 0 && size.z > 0)) throw std::invalid_argument("random_sphere_packing: an empty box");
  const double box = size.x * size.y * size.z;
  // one stream: the n radius factors, then the n centres (three deviates each)
  std::uint64_t state = seed * 0xd1342543de82ef95ULL + 0x2545f4914f6cdd1dULL;
  std::vector<double> q(static_cast<std::size_t>(n));
  double q3 = 0, qmax = 0;
  for (double& v : q) {
    v = varied(1.0, cv, standard_normal(state));
    q3 += v * v * v;
    qmax = std::max(qmax, v);
  }
  std::vector<Vec3> x(static_cast<std::size_t>(n));
  for (Vec3& c : x) {
    const double u = uniform01(state), v = uniform01(state), w = uniform01(state);
    c = Vec3{lo.x + u * size.x, lo.y + v * size.y, lo.z + w * size.z};
  }
  const auto fraction_at = [&](double s) { return 4.0 / 3.0 * std::numbers::pi * s * s * s * q3 / box; };
  // the spheres at scale s relaxed from x; false if 2000 sweeps leave an overlap
  const double mean_q = [&] {
    double m = 0;
    for (double v : q) m += v;
    return m / n;
  }();
  std::vector<double> r(q.size());
  CellList list;
  const auto relax = [&](double s, std::vector<Vec3>& pos) {
    for (std::size_t i = 0; i < q.size(); ++i) r[i] = s * q[i];
    const double reach = 2.0 * s * qmax, tolerance = 1e-6 * s * mean_q;
    for (int sweep = 0;; ++sweep) {
      list.build(pos, reach);
      if (overlap_with(pos, r, lo, hi, list, reach) < tolerance) return true;
      if (sweep == 2000 || !relax_sweep(pos, r, lo, hi, list, reach)) return false;
    }
  };
  double s = std::cbrt(0.1 * box / (4.0 / 3.0 * std::numbers::pi * q3));
  if (!relax(s, x)) throw std::runtime_error("random_sphere_packing: the spheres do not fit the box at 10% of its volume");
  std::vector<Vec3> trial;
  for (double delta = 0.1; delta >= 1e-3;) {
    trial = x;
    if (relax(s * (1.0 + delta), trial)) {
      s *= 1.0 + delta;
      x.swap(trial);
    } else {
      delta *= 0.5;
    }
  }
  SpherePacking out;
  out.centre = std::move(x);
  for (double v : q) out.radius.push_back(s * v);
  out.fraction = fraction_at(s);
  return out;
}

}  // namespace celldry
