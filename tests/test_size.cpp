// The size of a system is known before it is built: the estimate's counts are the built model's,
// and its spacing and pair count are close to those of the built lattice and lists.
#include <gtest/gtest.h>

#include "run/setup.hpp"
#include "physics/forces.hpp"
#include "state/model.hpp"
#include "state/size.hpp"

using namespace celldry;

TEST(Size, CountsAreThoseOfTheBuiltModel) {
  for (const auto& name : preset_names())
    for (const Resolution res : {Resolution::Paper, Resolution::Coarse}) {
      SCOPED_TRACE(name + " at " + to_string(res));
      const Params p = load_params(name);
      const SizeEstimate e = estimate_size(p, res);
      Model m;
      State s;
      initialise(p, res, m, s);
      EXPECT_EQ(e.counts.n_fluid, s.n_fluid());
      EXPECT_EQ(e.counts.n_wall, s.n_wall());
      EXPECT_EQ(e.counts.h0, m.cells[0].h0);
      EXPECT_EQ(e.n_bonds, static_cast<long>(m.top.bonds.size()));
      EXPECT_EQ(e.n_triangles, static_cast<long>(m.top.triangles.size()));
      EXPECT_EQ(e.n_virtual_sites, static_cast<long>(m.top.bonds.size()));
      // the lattice spacing and the Verlet lists' pairs, estimated from the sphere's volume
      EXPECT_NEAR(e.fluid_spacing / m.cells[0].fluid_spacing, 1.0, 0.05);
      Workspace w;
      compute_forces(m, s, w);
      // the continuum's count less the sphere's boundary: the lattice's discrete shells and the
      // gap at the wall make the rest (0.98-1.20 for the presets)
      EXPECT_NEAR(e.fluid_pairs / static_cast<double>(w.lists.ff.size()), 1.0, 0.25);
    }
}

TEST(Size, NoVirtualSitesWithoutThem) {
  const SizeEstimate e = estimate_size(load_params("apple", {"coupling.virtual_particles=none"}), Resolution::Paper);
  EXPECT_EQ(e.n_virtual_sites, 0);
}

TEST(Size, MemoryGrowsLinearlyWithTheParticlesAtAFixedResolutionRatio) {
  // ten times the particles with h scaled to keep h/spacing: ten times the memory, but for the
  // fixed few MB of the outline's images
  const auto apple_times = [](int k) {
    const double h = 6.8 / std::cbrt(static_cast<double>(k));
    return estimate_size(load_params("apple", {"cell.n_fluid=" + std::to_string(3082 * k),
                                               "cell.n_wall=" + std::to_string(2067 * k),
                                               "cell.smoothing_length_um=" + std::to_string(h)}),
                         Resolution::Paper)
        .bytes_per_state;
  };
  EXPECT_NEAR(apple_times(100) / apple_times(10), 10.0, 0.4);
}
