#include "physics/summation_density.hpp"

#include <algorithm>
#include <cmath>


namespace celldry::law {

namespace {
std::vector<double> sums(const CellList& cells, std::span<const Vec3> x, std::span<const double> mass,
                         std::span<const WallPlane> planes, double h) {
  std::vector<double> rho(x.size());
  const auto K = CubicSplineAt::of(h);
  const long n = static_cast<long>(x.size());
  // each point's sum reads only the others: the same bits for any thread count
#pragma omp parallel for schedule(static)
  for (long ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    double sum = SummationDensity::self(mass[i], x[i], planes[i], K);
    cells.for_each_within(x[i], 2.0 * h, x, [&](int j, const Vec3&, double r2) {
      if (static_cast<std::size_t>(j) != i)
        sum += mass[j] * SummationDensity::weight(K.W(std::sqrt(r2)), x[i], x[j], planes[i], K);
    });
    rho[i] = sum;
  }
  return rho;
}
}  // namespace

std::vector<double> summation_density(std::span<const Vec3> x, std::span<const double> mass,
                                      std::span<const WallPlane> planes, double h) {
  CellList cells;
  cells.build(x, 2.0 * h);
  return sums(cells, x, mass, planes, h);
}

WallPlane nearest_wall_plane(const Vec3& x, const CellList& wall_cells, std::span<const Vec3> xw,
                             std::span<const Vec3> normal, std::span<const double> curvature, double h,
                             std::vector<int>& scratch) {
  scratch.clear();
  wall_cells.for_each_within(x, 2.0 * h, xw, [&](int k, const Vec3&, double) { scratch.push_back(k); });
  return nearest_wall_plane(x, scratch, xw.data(), normal.data(), curvature.empty() ? nullptr : curvature.data(), h);
}

std::vector<WallPlane> wall_planes(std::span<const Vec3> x, std::span<const Vec3> xw, std::span<const Vec3> normal,
                                   std::span<const double> curvature, double h) {
  CellList cells;
  cells.build(xw, 2.0 * h);
  std::vector<WallPlane> planes(x.size());
  const long n = static_cast<long>(x.size());
#pragma omp parallel
  {
    std::vector<int> scratch;
#pragma omp for schedule(static)
    for (long i = 0; i < n; ++i)
      planes[static_cast<std::size_t>(i)] = nearest_wall_plane(x[static_cast<std::size_t>(i)], cells, xw, normal, curvature, h, scratch);
  }
  return planes;
}

std::vector<double> masses_for_density(std::span<const Vec3> x, std::vector<double> mass,
                                       std::span<const WallPlane> planes, double h, double rho0, double tolerance,
                                       int max_iterations) {
  CellList cells;
  cells.build(x, 2.0 * h);
  for (int it = 0; it < max_iterations; ++it) {
    const std::vector<double> rho = sums(cells, x, mass, planes, h);
    double worst = 0;
    for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(rho[i] / rho0 - 1.0));
    if (worst < tolerance) break;
    for (std::size_t i = 0; i < x.size(); ++i) mass[i] *= rho0 / rho[i];
  }
  return mass;
}

FluidAtDensity fluid_at_density(std::span<const Vec3> x, std::vector<double> mass, std::span<const Vec3> xw,
                                std::span<const Vec3> normal, std::span<const double> curvature, double h, double rho0) {
  const std::vector<WallPlane> planes = wall_planes(x, xw, normal, curvature, h);
  FluidAtDensity out;
  out.mass = masses_for_density(x, std::move(mass), planes, h, rho0, 1e-9, 1000);
  out.rho = summation_density(x, out.mass, planes, h);
  return out;
}

}  // namespace celldry::law
