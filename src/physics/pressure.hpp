// Every fluid particle's absolute pressure, by its cell's equation of state at its cell's turgor:
// the field that measurements and particle files report.
#pragma once
#include <vector>

#include "physics/sph_fluid.hpp"
#include "state/model.hpp"

namespace celldry {

inline std::vector<double> fluid_pressures(const Model& m, const State& s) {
  std::vector<double> p(static_cast<std::size_t>(s.n_fluid()));
  for (int c = 0; c < m.n_cells(); ++c) {
    const auto eos = law::TaitEos::from(m.cells[c].p);
    for (int i = m.cells[c].fluid.begin; i < m.cells[c].fluid.end; ++i) p[i] = eos.pressure(s.rho[i], s.cells[c].turgor);
  }
  return p;
}

}  // namespace celldry
