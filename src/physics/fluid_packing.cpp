#include "physics/fluid_packing.hpp"

#include <algorithm>
#include <cmath>

#include "neighbours/cell_list.hpp"
#include "physics/sph_kernel.hpp"
#include "physics/summation_density.hpp"

namespace celldry::law {

namespace {

struct Sums {
  std::vector<double> c;
  std::vector<Vec3> grad;
};

/// Each point's concentration C_i = V sum_j W_ij with the images across its wall plane
/// (law::SummationDensity), and its gradient with respect to x_i. A point whose plane is known
/// (`known[i]`, found at its position now by the last move) takes it from `planes`.
Sums sums(std::span<const Vec3> x, const CellList& fluid_cells, const CellList& wall_cells, std::span<const Vec3> xw,
          std::span<const Vec3> normal, std::span<const double> curvature, double h, double volume,
          const std::vector<WallPlane>& planes, const std::vector<char>& known) {
  Sums out{std::vector<double>(x.size()), std::vector<Vec3>(x.size())};
  const auto K = CubicSplineAt::of(h);
  const auto point = [&](std::size_t i, std::vector<int>& scratch) {
    const WallPlane plane = known[i] ? planes[i] : nearest_wall_plane(x[i], wall_cells, xw, normal, curvature, h, scratch);
    double c = SummationDensity::self(volume, x[i], plane, K);
    Vec3 g{};
    // factor x the gradient of W(|r|), r = x_i - y at distance d = |r|
    const auto add_gradient = [&](const Vec3& r, double d, double factor) {
      if (d > 0) g += r * (factor * volume * K.dW(d) / d);
    };
    // the own image moves with x_i, twice as fast along the normal: d|x_i - x_i'|/dx_i = 2 (x_i - x_i')/|x_i - x_i'|
    if (plane.found) {
      const Image own = plane.mirror(x[i]);
      add_gradient(x[i] - own.x, norm(x[i] - own.x), 2.0 * own.weight);
    }
    fluid_cells.for_each_within(x[i], 2.0 * h, x, [&](int j, const Vec3& r, double r2) {
      if (static_cast<std::size_t>(j) == i) return;
      const double d = std::sqrt(r2), W = K.W(d);  // d = |r|: r2 is r's squared norm
      add_gradient(r, d, 1.0);
      if (!plane.found) {
        c += volume * W;
        return;
      }
      // SummationDensity::weight, with the image kept for its gradient
      const Image im = plane.mirror(x[j]);
      const Vec3 ri = x[i] - im.x;
      const double di = norm(ri);
      c += volume * SummationDensity::with_image(W, im.weight, di, K);
      add_gradient(ri, di, im.weight);
    });
    out.c[i] = c;
    out.grad[i] = g;
  };
  // each point's sums read only the positions: the same bits for any thread count
  const long n = static_cast<long>(x.size());
#pragma omp parallel
  {
    std::vector<int> scratch;
#pragma omp for schedule(static)
    for (long i = 0; i < n; ++i) point(static_cast<std::size_t>(i), scratch);
  }
  return out;
}

/// The rms and largest relative deviation of the concentrations from their mean: the packing
/// makes the concentration uniform, and its level is the particles' number over the cell's volume.
void deviations(const std::vector<double>& c, double& rms, double& worst) {
  double mean = 0;
  for (double v : c) mean += v;
  mean /= static_cast<double>(std::max<std::size_t>(1, c.size()));
  double sum = 0;
  worst = 0;
  for (double v : c) {
    sum += (v / mean - 1.0) * (v / mean - 1.0);
    worst = std::max(worst, std::abs(v / mean - 1.0));
  }
  rms = c.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(c.size()));
}

}  // namespace

PackingResult pack_fluid(std::vector<Vec3>& x, std::span<const Vec3> xw, std::span<const Vec3> normal,
                         std::span<const double> curvature, double h,
                         double volume, double gap, int iterations) {
  PackingResult res;
  CellList fluid_cells, wall_cells;
  wall_cells.build(xw, 2.0 * h);
  const double spacing = std::cbrt(volume);
  // the shift -D grad C, D = 0.1 h^2 (stable for the cubic spline at h/spacing about 1), each
  // shift capped at a tenth of the spacing
  const double D = 0.1 * h * h, cap = 0.1 * spacing;
  const long n = static_cast<long>(x.size());
  // each point's plane where its move found it at the point's position now (not pushed off the wall)
  std::vector<WallPlane> planes(x.size());
  std::vector<char> known(x.size(), 0);
  for (int it = 0; it <= iterations; ++it) {
    fluid_cells.build(x, 2.0 * h);
    const Sums s = sums(x, fluid_cells, wall_cells, xw, normal, curvature, h, volume, planes, known);
    if (it == 0) deviations(s.c, res.rms_deviation_start, res.max_deviation_start);
    deviations(s.c, res.rms_deviation, res.max_deviation);
    if (it == iterations) break;
    // each point moves by its own gradient, then off the wall alone: the same bits for any thread count
    const auto move = [&](std::size_t i, std::vector<int>& scratch) {
      Vec3 shift = s.grad[i] * -D;
      const double len = norm(shift);
      if (len > cap) shift = shift * (cap / len);
      x[i] += shift;
      // no closer than `gap` to the wall's tangent plane at the nearest wall point
      const WallPlane plane = nearest_wall_plane(x[i], wall_cells, xw, normal, curvature, h, scratch);
      known[i] = !(plane.found && plane.signed_depth(x[i]) < gap);
      if (known[i]) {
        planes[i] = plane;
      } else {
        x[i] -= plane.normal * (gap - plane.signed_depth(x[i]));
      }
    };
#pragma omp parallel
    {
      std::vector<int> scratch;
#pragma omp for schedule(static)
      for (long i = 0; i < n; ++i) move(static_cast<std::size_t>(i), scratch);
    }
  }
  return res;
}

}  // namespace celldry::law
