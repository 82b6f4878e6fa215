// The optimised force kernels against the reference implementation (physics/reference.hpp),
// term by term and particle by particle: for every instruction set, both SPH precisions and 1, 2
// and 3 threads, on a perturbed coarse apple (contraction and wall-fluid attraction on) and on a
// system of two different cells. A failure names the term, the particle and both values.
//
// Tolerances, relative to the scale of what is summed (so that a sum that cancels to nearly zero
// is not asked for more digits than its terms carry):
//  - double precision: 1e-11 of the scale. Kernel and reference evaluate the same formulas and
//    differ only in the order of the sums (pairs in list order and gathered from slots, against
//    one pass over j) and in P/rho^2 (P (1/rho)^2 against P / rho^2): rounding of order 1e-16 per
//    term, over tens of terms.
//  - single precision (numerics.sph_precision = single, SPH only): 1e-5 of the scale, the float
//    rounding (6e-8) of the positions' differences and of each term, over tens of terms.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include <fmt/format.h>

#include "core/isa.hpp"
#include "physics/forces.hpp"
#include "physics/pressure.hpp"
#include "physics/reference.hpp"
#include "run/setup.hpp"
#include "run/tissue.hpp"
#include "test_util.hpp"

using namespace celldry;
using celldry::testing::perturb;

namespace {

struct System {
  std::string name;
  Model m;
  State s;
};

/// A system with every term active: perturbed positions, velocities and densities, a
/// contraction target below the bond lengths (two-sided, so every bond pulls) and attraction.
System prepared(std::string name, const std::vector<CellSpec>& cells, Resolution res) {
  System sys{std::move(name), {}, {}};
  initialise(cells, res, sys.m, sys.s);
  perturb(sys.s, 0.02 * sys.m.cells[0].fluid_spacing, 1e-3, 17);
  sys.s.bond_ref = sys.m.top.bond_l0;
  for (auto& c : sys.s.cells) c.contraction_factor = 0.95;
  return sys;
}

std::vector<System> systems(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"wall.contraction_mode=two_sided", "coupling.attraction_ratio=0.05"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  std::vector<System> out;
  out.push_back(prepared("coarse apple", {{load_params("apple", sets), Vec3{}}}, Resolution::Coarse));
  // two different cells side by side, apart
  out.push_back(prepared("apple and grape",
                         {{load_params("apple", sets), Vec3{}}, {load_params("grape", sets), Vec3{200e-6, 30e-6, -10e-6}}},
                         Resolution::Coarse));
  return out;
}

/// The switches that evaluate one term alone.
ForceSwitches only(const std::string& term) {
  ForceSwitches sw;
  sw.sph = term == "sph";
  sw.coupling = term == "wall-fluid";
  sw.transfer = term == "mass transfer";
  sw.images = term == "wall images";
  sw.wall = true;
  sw.stiff = term == "stiff bond";
  sw.contraction = term == "contraction";
  sw.dashpot = term == "dashpot";
  sw.bending = term == "bending";
  sw.traction = term == "turgor traction";
  sw.contact = term == "contact";
  sw.lamella = term == "middle lamella";
  return sw;
}

/// Every entry of `got` within tol * scale(i) of `want`: the first that is not, named.
template <class T>
void expect_close(const std::vector<T>& got, const std::vector<T>& want, const std::function<double(int)>& scale, double tol,
                  const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  const auto diff = [](const T& a, const T& b) {
    if constexpr (std::is_same_v<T, Vec3>) return norm(a - b);
    else return std::abs(a - b);
  };
  const auto size = [](const T& a) {
    if constexpr (std::is_same_v<T, Vec3>) return norm(a);
    else return std::abs(a);
  };
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double d = diff(got[i], want[i]), limit = tol * scale(static_cast<int>(i));
    if (!(d <= limit)) {
      ADD_FAILURE() << what << ": particle " << i << " differs from the reference by " << d << " (allowed " << limit
                    << "; |reference| = " << size(want[i]) << ", |kernel| = " << size(got[i]) << ")";
      return;  // one per term and run
    }
  }
}

/// The largest entry's magnitude: the scale of terms that are not sums over pairs.
template <class T>
double largest(const std::vector<T>& v) {
  double out = 0;
  for (const auto& x : v) {
    if constexpr (std::is_same_v<T, Vec3>) out = std::max(out, norm(x));
    else out = std::max(out, std::abs(x));
  }
  return out;
}

void compare_every_term(const System& sys, double sph_tol, const std::string& label) {
  const ReferenceForces ref = reference_forces(sys.m, sys.s);
  const auto& s = sys.s;
  const int nf = s.n_fluid();
  std::vector<std::string> terms = {"sph", "wall-fluid", "stiff bond", "contraction", "dashpot", "bending",
                                    "turgor traction", "mass transfer"};
  if (sys.m.p.pressure_boundary == PressureBoundary::mirror) terms.push_back("wall images");
  if (sys.m.tissue.active()) terms.insert(terms.end(), {"contact", "middle lamella"});
  for (const std::string& term : terms) {
    const std::string what = label + ", " + term;
    Workspace w;
    compute_forces(sys.m, s, w, only(term));
    if (term == "sph") {
      expect_close(w.af, ref.sph_acceleration, [&](int i) { return ref.sph_acceleration_scale[i]; }, sph_tol,
                   what + " acceleration");
      expect_close(w.drho, ref.sph_drho, [&](int i) { return ref.sph_drho_scale[i]; }, sph_tol, what + " drho/dt");
    } else if (term == "wall-fluid" || term == "wall images") {
      // a force between the fluid and the wall: on each fluid particle and on each wall particle
      const bool coupling = term == "wall-fluid";
      const std::vector<Vec3>& on_fluid_ref = coupling ? ref.coupling_on_fluid : ref.images_on_fluid;
      const std::vector<Vec3>& on_wall_ref = coupling ? ref.coupling_on_wall : ref.images_on_wall;
      std::vector<Vec3> on_fluid(nf);
      for (int i = 0; i < nf; ++i) on_fluid[i] = w.af[i] * s.mass[i];
      const double fscale = largest(on_fluid_ref), wscale = largest(on_wall_ref);
      ASSERT_GT(fscale, 0.0) << what << (coupling ? ": no fluid particle within the wall-fluid range"
                                                  : ": no fluid particle has an image");
      expect_close(on_fluid, on_fluid_ref, [&](int) { return fscale; }, 1e-11, what + " on fluid");
      expect_close(w.fw, on_wall_ref, [&](int) { return wscale; }, 1e-11, what + " on wall");
    } else if (term == "mass transfer") {
      const double mscale = largest(ref.transfer_dmass), dscale = largest(ref.transfer_drho);
      if (std::all_of(s.cells.begin(), s.cells.end(), [](const CellState& c) { return c.holds_water; })) {
        // a cell that holds its water exchanges none
        for (int i = 0; i < nf; ++i) ASSERT_EQ(w.dmass[i], 0.0) << what << ", particle " << i;
        ASSERT_EQ(mscale, 0.0) << what << ": the reference moves mass";
        continue;
      }
      ASSERT_GT(mscale, 0.0) << what;
      expect_close(w.dmass, ref.transfer_dmass, [&](int) { return mscale; }, 1e-11, what + " dm/dt");
      expect_close(w.drho, ref.transfer_drho, [&](int) { return dscale; }, 1e-11, what + " drho/dt");
    } else {
      const std::vector<Vec3>& want = term == "stiff bond"    ? ref.stiff
                                      : term == "contraction" ? ref.contraction
                                      : term == "dashpot"     ? ref.dashpot
                                      : term == "bending"     ? ref.bending
                                      : term == "contact"     ? ref.contact
                                      : term == "middle lamella" ? ref.lamella
                                                              : ref.traction;
      const double scale = largest(want);
      ASSERT_GT(scale, 0.0) << what << ": the term is zero in this state";
      expect_close(w.fw, want, [&](int) { return scale; }, 1e-11, what);
    }
  }
}

}  // namespace

TEST(Reference, EveryKernelEqualsTheReferenceTermByTerm) {
  const KernelIsa before_isa = kernel_isa();
  const int before_threads = omp_get_max_threads();
  for (const char* precision : {"double", "single"}) {
    const double sph_tol = std::string(precision) == "double" ? 1e-11 : 1e-5;
    for (const System& sys : systems({std::string("numerics.sph_precision=") + precision}))
      for (const KernelIsa isa : supported_isas())
        for (const int threads : {1, 2, 3}) {
          set_kernel_isa(isa);
          omp_set_num_threads(threads);
          compare_every_term(sys, sph_tol,
                             fmt::format("{}, SPH in {}, {} kernels, {} thread{}", sys.name, precision, isa_name(isa),
                                         threads, threads > 1 ? "s" : ""));
        }
  }
  set_kernel_isa(before_isa);
  omp_set_num_threads(before_threads);
}

// A block of Voronoi cells (tissue.geometry = voronoi): irregular meshes with flat faces and
// rounded edges, pressed together and pulled apart so that the contact and the middle lamella act
// beside every single-cell term, on 1 and 2 threads with the machine's own kernels.
TEST(Reference, AVoronoiTissuesTermsEqualTheReference) {
  const std::vector<std::string> sets = {"tissue.geometry=voronoi", "tissue.lamella_formed=set_up", "tissue.cells_x=2",
                                         "tissue.cells_y=2", "tissue.cells_z=1", "wall.contraction_mode=two_sided",
                                         "coupling.attraction_ratio=0.05"};
  const Params p = load_params("apple", sets);
  System sys = prepared("Voronoi block", voronoi_tissue(p, Resolution::Coarse).cells, Resolution::Coarse);
  add_tissue_forces(sys.m, sys.s);
  ASSERT_TRUE(sys.m.tissue.active());
  ASSERT_GT(sys.m.tissue.lamella.size(), 0u);
  // cell 1 pressed against cell 0 along x (contact), cell 2 pulled away along y (stretched bonds)
  const auto move = [&](int c, const Vec3& d) {
    for (int i = sys.m.cells[c].wall.begin; i < sys.m.cells[c].wall.end; ++i) sys.s.xw[i] += d;
    for (int i = sys.m.cells[c].fluid.begin; i < sys.m.cells[c].fluid.end; ++i) sys.s.xf[i] += d;
  };
  move(1, Vec3{-4e-6, 0, 0});
  move(2, Vec3{0, 0.2e-6, 0});
  const int before_threads = omp_get_max_threads();
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    compare_every_term(sys, 1e-11, fmt::format("Voronoi block, {} thread{}", threads, threads > 1 ? "s" : ""));
  }
  omp_set_num_threads(before_threads);
}

// fluid.density_method = summation: the summed densities (images across the wall included) and
// every term that reads them, for every instruction set and 1-3 threads; each particle's density
// has the same bits for every team size.
TEST(Reference, SummationDensityAndItsTermsEqualTheReference) {
  const KernelIsa before_isa = kernel_isa();
  const int before_threads = omp_get_max_threads();
  std::vector<System> all = systems({"fluid.density_method=summation"});
  // and the wall's mirror images with the renormalised gradient (the images carry the gauge
  // pressure of the perturbed densities)
  for (System& sys : systems({"fluid.density_method=summation", "coupling.pressure_boundary=mirror",
                              "fluid.renormalised_pressure_gradient=true"})) {
    sys.name += ", mirror";
    all.push_back(std::move(sys));
  }
  // and a cell that holds its water (procedure.drying = water_loss): the wall's traction and the
  // gauge's reference are the held fluid's pressure, which the reference computes from the
  // geometry (here 0.1% more room than the fluid's volume, so it differs from the turgor), and the
  // wall's rest lengths have shrunk
  for (System& sys : systems({"fluid.density_method=summation", "procedure.drying=water_loss"})) {
    sys.name += ", holding its water";
    for (int c = 0; c < sys.m.n_cells(); ++c) {
      CellState& cs = sys.s.cells[c];
      double fluid = 0;
      for (int i = sys.m.cells[c].fluid.begin; i < sys.m.cells[c].fluid.end; ++i) fluid += sys.s.mass[i] / sys.m.p.density;
      cs.holds_water = true;
      cs.rest_factor = 0.97;  // wall.hygro_shrinkage: the stiff bonds' rest lengths shrunk
      cs.fluid_free_volume = wall_geometry(sys.m, sys.s, c).volume - 1.001 * fluid;
      cs.traction = held_water_pressure(sys.m, sys.s, c);  // as the integrator sets it
      ASSERT_LT(cs.traction, cs.turgor - 100e3);
    }
    all.push_back(std::move(sys));
  }
  // and a sealed cell under the mirror (the undrained compression test with the consistent
  // fluid): the traction is the content's pressure, here 1e-4 of the content's volume short of
  // room and so about 220 kPa above the turgor, while the gauge's reference is the turgor at the
  // sealing (gauge_reference)
  for (System& sys : systems({"fluid.density_method=summation", "coupling.pressure_boundary=mirror"})) {
    sys.name += ", sealed";
    for (int c = 0; c < sys.m.n_cells(); ++c) {
      CellState& cs = sys.s.cells[c];
      double mass = 0;
      for (int i = sys.m.cells[c].fluid.begin; i < sys.m.cells[c].fluid.end; ++i) mass += sys.s.mass[i];
      cs.sealed = true;
      cs.sealed_mass = mass;
      cs.sealed_modulus = 2.2e9;
      cs.fluid_free_volume = wall_geometry(sys.m, sys.s, c).volume - 0.9999 * mass / sys.m.p.density;
      cs.traction = sealed_pressure(sys.m, sys.s, c);  // as the integrator sets it
      ASSERT_GT(cs.traction, cs.turgor + 100e3);
      ASSERT_EQ(gauge_reference(sys.m, cs), cs.turgor);
    }
    all.push_back(std::move(sys));
  }
  for (const System& sys : all) {
    const ReferenceForces ref = reference_forces(sys.m, sys.s);
    // the state is one where the images count: some particles lie within 2h of the wall
    int near_wall = 0;
    for (int i = 0; i < sys.s.n_fluid(); ++i) near_wall += ref.density[i] != sys.s.rho[i] ? 1 : 0;
    ASSERT_GT(near_wall, 0);
    std::vector<double> first;
    for (const KernelIsa isa : supported_isas())
      for (const int threads : {1, 2, 3}) {
        set_kernel_isa(isa);
        omp_set_num_threads(threads);
        const std::string label = fmt::format("{}, summation, {} kernels, {} thread{}", sys.name, isa_name(isa), threads,
                                              threads > 1 ? "s" : "");
        Workspace w;
        compute_forces(sys.m, sys.s, w);
        expect_close(w.density, ref.density, [&](int i) { return ref.density[i]; }, 1e-13, label + " density");
        if (first.empty()) first = w.density;
        for (int i = 0; i < sys.s.n_fluid(); ++i)
          ASSERT_EQ(w.density[i], first[i]) << label << ": particle " << i << "'s density differs from the first run's";
        compare_every_term(sys, 1e-11, label);
      }
  }
  set_kernel_isa(before_isa);
  omp_set_num_threads(before_threads);
}

// The reference implementation is itself checked where it can be: its internal forces cancel
// (Newton's third law) and every term is present in the state the comparison uses.
TEST(Reference, InternalForcesCancelAndNoTermIsZero) {
  std::vector<System> all = systems({});
  for (System& sys : systems({"fluid.density_method=summation", "coupling.pressure_boundary=mirror",
                              "fluid.renormalised_pressure_gradient=true"})) {
    sys.name += ", mirror";
    all.push_back(std::move(sys));
  }
  for (const System& sys : all) {
    const ReferenceForces r = reference_forces(sys.m, sys.s);
    Vec3 total{};
    double scale = 0;
    for (int i = 0; i < sys.s.n_fluid(); ++i) {
      total += r.sph_acceleration[i] * sys.s.mass[i] + r.coupling_on_fluid[i] + r.images_on_fluid[i];
      scale += norm(r.sph_acceleration[i] * sys.s.mass[i]) + norm(r.coupling_on_fluid[i]) + norm(r.images_on_fluid[i]);
    }
    for (int i = 0; i < sys.s.n_wall(); ++i) {
      total += r.coupling_on_wall[i] + r.images_on_wall[i] + r.stiff[i] + r.contraction[i] + r.dashpot[i] + r.bending[i];
      scale += norm(r.stiff[i]) + norm(r.contraction[i]) + norm(r.dashpot[i]) + norm(r.bending[i]);
    }
    EXPECT_LT(norm(total), 1e-12 * scale) << sys.name;
    for (const auto* term : {&r.stiff, &r.contraction, &r.dashpot, &r.bending, &r.traction, &r.coupling_on_wall})
      EXPECT_GT(largest(*term), 0.0) << sys.name;
    if (sys.m.p.pressure_boundary == PressureBoundary::mirror) {
      EXPECT_GT(largest(r.images_on_wall), 0.0) << sys.name;
      double spread = 0;  // the gradient moments are computed, near 0.9 in the bulk
      for (double g : r.gradient_moment) spread = std::max(spread, std::abs(g - 1.0));
      EXPECT_GT(spread, 0.01) << sys.name;
    }
  }
}
