#include "run/repack.hpp"

#include <algorithm>
#include <vector>

#include "physics/fluid_packing.hpp"
#include "physics/summation_density.hpp"

namespace celldry {

void repack_fluid(const Model& m, State& s, int iterations) {
  const std::vector<Vec3> normal_all = law::vertex_normals(s.xw, m.top);
  const std::vector<double> curvature_all = law::vertex_curvatures(s.xw, m.top, normal_all);
  for (int c = 0; c < m.n_cells(); ++c) {
    const CellModel& cm = m.cells[c];
    const double h = s.cells[c].h;
    const auto slice = [](const auto& v, Range r) {
      return std::vector<typename std::decay_t<decltype(v)>::value_type>(v.begin() + r.begin, v.begin() + r.end);
    };
    std::vector<Vec3> x = slice(s.xf, cm.fluid);
    const std::vector<Vec3> xw = slice(s.xw, cm.wall), normal = slice(normal_all, cm.wall);
    const std::vector<double> curvature = slice(curvature_all, cm.wall);
    // the lattice's volume per particle, scaled as h follows the cell's size
    const double spacing = cm.fluid_spacing * h / cm.h0;
    // no nearer than half the gap r0 to the wall, as the initial packing (run/setup.cpp)
    law::pack_fluid(x, xw, normal, curvature, h, spacing * spacing * spacing, 0.5 * cm.r0, iterations);
    const law::FluidAtDensity fluid = law::fluid_at_density(x, slice(s.mass, cm.fluid), xw, normal, curvature, h, cm.p.density);
    std::copy(x.begin(), x.end(), s.xf.begin() + cm.fluid.begin);
    std::copy(fluid.mass.begin(), fluid.mass.end(), s.mass.begin() + cm.fluid.begin);
    std::copy(fluid.rho.begin(), fluid.rho.end(), s.rho.begin() + cm.fluid.begin);
    std::fill(s.vf.begin() + cm.fluid.begin, s.vf.begin() + cm.fluid.end, Vec3{});
  }
}

}  // namespace celldry
