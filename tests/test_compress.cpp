// The compression test's plates (physics/plates.hpp, run/compress.hpp): the plate law on its own,
// the kernel against the reference implementation, force = -grad energy, the principal stretch's
// closed forms, the plates' measurements, the crossing check, the ramp, the sealed cell, the water
// a sealed cell loses in the timed test (law::WallDrainage) and the same bits on 1 and 2 threads.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/metrics.hpp"
#include "config/params.hpp"
#include "physics/drainage.hpp"
#include "physics/forces.hpp"
#include "physics/plates.hpp"
#include "physics/pressure.hpp"
#include "physics/reference.hpp"
#include "run/compress.hpp"
#include "run/health.hpp"
#include "run/integrator.hpp"
#include "run/setup.hpp"
#include "run/simulation.hpp"
#include "test_util.hpp"

using namespace celldry;

namespace {

/// The coarse fresh apple with its plates pressed `depth` into the wall from either side.
void pressed_apple(double depth, Model& m, State& s) {
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  Plates p = touching_plates(m, s, m.p);
  p.lower_from = p.lower_to = p.lower += depth;
  p.upper_from = p.upper_to = p.upper -= depth;
  s.plates = p;
}

/// Only the plates.
ForceSwitches plates_only() {
  ForceSwitches sw;
  sw.sph = sw.coupling = sw.transfer = sw.images = false;
  sw.stiff = sw.contraction = sw.dashpot = sw.bending = sw.traction = false;
  sw.contact = sw.lamella = false;
  return sw;
}

}  // namespace

TEST(PlateRepulsion, ForceIsMinusTheEnergyGradientAndVanishesOutOfRange) {
  const law::PlateRepulsion lower{-10e-6, +1.0, 2e-6, 500.0, 1e-4}, upper{10e-6, -1.0, 2e-6, 500.0, 1e-4};
  for (double z : {-9.9e-6, -9.0e-6, -8.2e-6}) {
    const double dU = celldry::testing::central([&](double x) { return lower.energy(x); }, z, 1e-12);
    EXPECT_NEAR(lower.force(z), -dU, 1e-9 * std::abs(lower.force(z))) << z;
    EXPECT_GT(lower.force(z), 0.0);  // the lower plate pushes up
    EXPECT_LT(upper.force(-z), 0.0);  // the upper plate pushes down
    EXPECT_DOUBLE_EQ(upper.force(-z), -lower.force(z));
  }
  // closed form: 1 um into the 2 um range
  EXPECT_NEAR(lower.force(-9e-6), 500.0 * 1e-6, 1e-12 * 500.0 * 1e-6);
  EXPECT_NEAR(lower.energy(-9e-6), 0.5 * 500.0 * 1e-12, 1e-12 * 0.5 * 500.0 * 1e-12);
  // nothing beyond the range, and continuous at its edge
  EXPECT_EQ(lower.force(-7.9e-6), 0.0);
  EXPECT_EQ(lower.energy(-7.9e-6), 0.0);
  EXPECT_NEAR(lower.force(-8.0e-6 - 1e-15), 0.0, 1e-12);
  // the dashpot acts on a particle in range only, against its velocity
  EXPECT_DOUBLE_EQ(lower.force(-9e-6, 0.5), lower.force(-9e-6) - 1e-4 * 0.5);
  EXPECT_DOUBLE_EQ(upper.force(9e-6, -0.5), upper.force(9e-6) + 1e-4 * 0.5);
  EXPECT_EQ(lower.force(-7.9e-6, 0.5), 0.0);
}

TEST(Plates, TheKernelsPlateForcesEqualTheReferenceAndMinusTheEnergyGradient) {
  Model m;
  State s;
  pressed_apple(4e-6, m, s);
  celldry::testing::perturb(s, 0.2e-6, 0.05, 3);  // moving: the dashpot acts too
  Workspace w;
  compute_forces(m, s, w, plates_only());
  const ReferenceForces r = reference_forces(m, s);
  int pushed_up = 0, pushed_down = 0;
  for (int i = 0; i < s.n_wall(); ++i) {
    ASSERT_EQ(w.fw[i].x, 0.0);
    ASSERT_EQ(w.fw[i].y, 0.0);
    ASSERT_EQ(w.fw[i].z, r.plates[i].z) << i;
  }
  // force = -grad energy, particle by particle, at rest
  for (Vec3& v : s.vw) v = Vec3{};
  const ReferenceForces at_rest = reference_forces(m, s);
  for (int i = 0; i < s.n_wall(); ++i) {
    pushed_up += at_rest.plates[i].z > 0;
    pushed_down += at_rest.plates[i].z < 0;
    if (at_rest.plates[i].z == 0.0) continue;
    const auto energy_at = [&](double dz) {
      State t = s;
      t.xw[i].z += dz;
      return reference_plate_energy(t);
    };
    EXPECT_NEAR(at_rest.plates[i].z, -celldry::testing::central(energy_at, 0.0, 1e-10), 1e-6 * std::abs(at_rest.plates[i].z)) << i;
  }
  // the plates' measured forces are the sums of their pushes: equal here by the mirror symmetry
  // of the sphere's mesh about z = 0 only to its rounding, so compare each with its own sum
  EXPECT_GT(pushed_up, 3);
  EXPECT_GT(pushed_down, 3);
  const CompressionMeasurements c = measure_compression(m, s);
  double up = 0, down = 0;
  for (int i = 0; i < s.n_wall(); ++i) (at_rest.plates[i].z > 0 ? up : down) += at_rest.plates[i].z;
  EXPECT_DOUBLE_EQ(c.force_lower, up);
  EXPECT_DOUBLE_EQ(c.force_upper, -down);
  EXPECT_EQ(c.contacts_lower, pushed_up);
  EXPECT_EQ(c.contacts_upper, pushed_down);
}

TEST(Plates, TheContactAreaIsTheProjectedAreaOfTheParticlesPushed) {
  Model m;
  State s;
  pressed_apple(6e-6, m, s);
  // flatten the particles the plates reach onto their range's edge: a flat contact patch whose
  // projected area is the sum of its particles' vertex areas, and about pi a^2 for its radius a
  const Plates& p = s.plates;
  double a = 0;
  for (Vec3& x : s.xw) {
    if (x.z > p.upper - p.range) x.z = p.upper - p.range + 1e-9, a = std::max(a, std::hypot(x.x, x.y));
  }
  const CompressionMeasurements c = measure_compression(m, s);
  ASSERT_GT(c.contacts_upper, 5);
  double expected = 0;
  for (int i = 0; i < s.n_wall(); ++i) {
    if (s.xw[i].z <= p.upper - p.range) continue;
    double az = 0;
    for (int e = m.top.vertex_tri_offset[i]; e < m.top.vertex_tri_offset[i + 1]; ++e) {
      const auto& t = m.top.triangles[m.top.vertex_tri[e]];
      az += cross(s.xw[t[1]] - s.xw[t[0]], s.xw[t[2]] - s.xw[t[0]]).z * 0.5;
    }
    expected += std::abs(az) / 3.0;
  }
  EXPECT_DOUBLE_EQ(c.area_upper, expected);
  // the vertex areas reach half a bond beyond the outermost particle pushed
  const double l = m.top.bond_l0.front();
  EXPECT_GT(c.area_upper, M_PI * a * a);
  EXPECT_LT(c.area_upper, M_PI * (a + l) * (a + l));
}

TEST(WallDrainage, TheWaterMovedIsTheFluxIntegratedAlongTheRelaxation) {
  // a fresh coarse apple's order of magnitude: rho0 L_p A = 1000 * 1e-13 * 7e-8, C = 3e-19 m^3/Pa
  const law::WallDrainage d{1000.0 * 1e-13 * 7e-8, 3e-19, 1000.0};
  EXPECT_NEAR(d.tau(), 3e-19 * 1000.0 / (1000.0 * 1e-13 * 7e-8), 1e-12);
  const double y0 = 40e3, rate = 500.0;  // an overpressure [Pa], the plates' loading rate [Pa/s]
  for (double dt : {0.01 * d.tau(), 0.5 * d.tau(), 3.0 * d.tau()}) {
    // the ODE dy/dt = rate - y / tau and dM/dt = -rho0 L_p A y, by RK4 in small steps
    const int n = 20000;
    const double h = dt / n;
    double y = y0, mass = 0;
    const auto f = [&](double yy) { return rate - yy / d.tau(); };
    for (int i = 0; i < n; ++i) {
      const double k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2), k4 = f(y + h * k3);
      // the mass: the integral of y over the step, by Simpson's rule on the RK4 stages
      mass -= d.rho_lp_area * h * (y + 2.0 * (y + 0.5 * h * k1) + 2.0 * (y + 0.5 * h * k2) + (y + h * k3)) / 6.0;
      y += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
    }
    EXPECT_NEAR(d.overpressure(y0, rate, dt), y, 1e-9 * y0) << dt;
    EXPECT_NEAR(d.mass_moved(y0, rate, dt), mass, 1e-8 * std::abs(mass)) << dt;
    // the books close: the pressure after is the one before, plus the plates' rise, plus the
    // water's part, dM / (rho0 C)
    EXPECT_NEAR(y0 + rate * dt + d.mass_moved(y0, rate, dt) / (d.rho0 * d.compliance), d.overpressure(y0, rate, dt),
                1e-9 * y0)
        << dt;
  }
  // the limits: a short interval moves the explicit flux, a long hold all the water of the
  // overpressure, rho0 C y0, and a cell at its turgor moves none
  EXPECT_NEAR(d.mass_moved(y0, 0.0, 1e-6 * d.tau()), -d.rho_lp_area * y0 * 1e-6 * d.tau(), 1e-5 * d.rho_lp_area * y0 * 1e-6 * d.tau());
  EXPECT_NEAR(d.mass_moved(y0, 0.0, 50.0 * d.tau()), -d.rho0 * d.compliance * y0, 1e-12 * d.rho0 * d.compliance * y0);
  EXPECT_EQ(d.mass_moved(0.0, 0.0, d.tau()), 0.0);
  // an underpressure draws water in
  EXPECT_GT(d.mass_moved(-y0, 0.0, d.tau()), 0.0);
}

TEST(PrincipalStretch, ClosedFormsOfUniaxialEquibiaxialAndRigidMotions) {
  const double l = 2e-6, h = l * std::sqrt(3.0) / 2;
  const Vec3 a{0, 0, 0}, b{l, 0, 0}, c{l / 2, h, 0};
  EXPECT_NEAR(largest_principal_stretch(l, l, l, a, b, c), 1.0, 1e-12);
  // uniaxial along x by 1.2
  EXPECT_NEAR(largest_principal_stretch(l, l, l, a, b * 1.2, Vec3{c.x * 1.2, c.y, 0}), 1.2, 1e-12);
  // uniaxial along y by 1.3, which the edges see only in part
  EXPECT_NEAR(largest_principal_stretch(l, l, l, a, b, Vec3{c.x, c.y * 1.3, 0}), 1.3, 1e-12);
  // equibiaxial 1.1, rotated out of the plane and moved
  const Vec3 shift{3e-6, -1e-6, 5e-6};
  const auto rot = [](const Vec3& v) { return Vec3{v.x, 0.6 * v.y - 0.8 * v.z, 0.8 * v.y + 0.6 * v.z}; };
  EXPECT_NEAR(largest_principal_stretch(l, l, l, rot(a * 1.1) + shift, rot(b * 1.1) + shift, rot(c * 1.1) + shift), 1.1, 1e-12);
  // simple shear gamma: the largest stretch is gamma/2 + sqrt(1 + gamma^2/4)
  const double g = 0.3;
  const auto shear = [&](const Vec3& v) { return Vec3{v.x + g * v.y, v.y, 0}; };
  EXPECT_NEAR(largest_principal_stretch(l, l, l, shear(a), shear(b), shear(c)), g / 2 + std::sqrt(1 + g * g / 4), 1e-12);
  // the smallest stretches of the same motions: the shear keeps the area, so it is 1 / largest
  EXPECT_NEAR(principal_stretches(l, l, l, a, b * 1.2, Vec3{c.x * 1.2, c.y, 0}).smallest, 1.0, 1e-12);
  EXPECT_NEAR(principal_stretches(l, l, l, rot(a * 1.1) + shift, rot(b * 1.1) + shift, rot(c * 1.1) + shift).smallest, 1.1,
              1e-12);
  EXPECT_NEAR(principal_stretches(l, l, l, shear(a), shear(b), shear(c)).smallest, -g / 2 + std::sqrt(1 + g * g / 4), 1e-12);
  // a compression along y by 0.9 under a stretch along x by 1.05
  const PrincipalStretches both = principal_stretches(l, l, l, a, b * 1.05, Vec3{c.x * 1.05, c.y * 0.9, 0});
  EXPECT_NEAR(both.largest, 1.05, 1e-12);
  EXPECT_NEAR(both.smallest, 0.9, 1e-12);
}

TEST(Plates, CompressedBondsPushTheContactParticlesOntoThePlatesAndStretchedOnesPullThemOff) {
  // the coarse apple's wall scaled uniformly about its centre, so that every bond is stretched
  // (or compressed) by the same factor, with the plates pressed a little into it: every bond
  // crossing the contact line then pulls its contact particle off the plate (or pushes it on),
  // and the smallest and largest principal stretches are the factor
  for (const double lambda : {0.97, 1.03}) {
    Model m;
    State s;
    initialise(load_params("apple"), Resolution::Coarse, m, s);
    Vec3 centre{};
    for (const Vec3& x : s.xw) centre += x;
    centre = centre / static_cast<double>(s.n_wall());
    for (Vec3& x : s.xw) x = centre + (x - centre) * lambda;
    Plates p = touching_plates(m, s, m.p);
    p.lower_from = p.lower_to = p.lower += 4e-6;
    p.upper_from = p.upper_to = p.upper -= 4e-6;
    s.plates = p;
    const CompressionMeasurements c = measure_compression(m, s);
    ASSERT_GT(c.contacts_lower, 3) << lambda;
    ASSERT_GT(c.contacts_upper, 3) << lambda;
    EXPECT_NEAR(c.min_stretch, lambda, 1e-9) << lambda;
    EXPECT_NEAR(c.max_stretch, lambda, 1e-9) << lambda;
    if (lambda < 1) {
      EXPECT_GT(c.membrane_force_lower, 0.0);
      EXPECT_GT(c.membrane_force_upper, 0.0);
      EXPECT_DOUBLE_EQ(c.membrane_compression_force_lower, c.membrane_force_lower);
      EXPECT_DOUBLE_EQ(c.membrane_compression_force_upper, c.membrane_force_upper);
      EXPECT_GT(c.membrane_compression_share(), 0.0);
    } else {
      EXPECT_LT(c.membrane_force_lower, 0.0);
      EXPECT_LT(c.membrane_force_upper, 0.0);
      EXPECT_EQ(c.membrane_compression_force_lower, 0.0);
      EXPECT_EQ(c.membrane_compression_force_upper, 0.0);
    }
  }
}

TEST(Plates, AWallParticleBeyondAPlatesFaceIsAHealthFailure) {
  Model m;
  State s;
  pressed_apple(0.0, m, s);
  std::vector<double> area0(m.top.triangles.size(), 0.0);
  EXPECT_TRUE(check_health(m, s, area0).ok);
  int top = 0;
  for (int i = 0; i < s.n_wall(); ++i)
    if (s.xw[i].z > s.xw[top].z) top = i;
  s.xw[top].z = s.plates.upper + 1e-9;
  const HealthReport h = check_health(m, s, area0);
  EXPECT_FALSE(h.ok);
  EXPECT_EQ(h.criterion, "plate_crossed") << h.message;
  EXPECT_EQ(h.particle_ids, std::vector<int>{top});
}

TEST(Plates, APlateMoveIsRampedAndLeavesTheDryingStateAlone) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  const Plates touching = touching_plates(sim.model(), sim.state(), m.p);
  sim.set_plates(touching);
  EXPECT_EQ(sim.state().ramp_time, 0.0);  // placed at once
  EXPECT_EQ(sim.state().plates.lower, touching.lower);
  Plates moved = touching;
  moved.lower += 2e-6;
  moved.upper -= 2e-6;
  sim.set_plates(moved);
  const double ramp = sim.state().ramp_time;
  ASSERT_GT(ramp, 0.0);
  const double turgor = sim.state().cells[0].turgor;
  while (sim.state().time < 0.5 * ramp) sim.step();
  const double f = sim.state().time / ramp;
  EXPECT_NEAR(sim.state().plates.lower, touching.lower + f * 2e-6, 1e-15);
  EXPECT_NEAR(sim.state().plates.upper, touching.upper - f * 2e-6, 1e-15);
  while (sim.state().time < ramp * 1.01) sim.step();
  EXPECT_EQ(sim.state().plates.lower, moved.lower);
  EXPECT_EQ(sim.state().plates.upper, moved.upper);
  EXPECT_EQ(sim.state().cells[0].turgor, turgor);
}

TEST(Plates, ASealedCellsTractionIsItsContentsPressure) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  const double turgor = sim.state().cells[0].turgor, B = 2.2e9;
  sim.seal(B);
  const CellState& cs = sim.state().cells[0];
  EXPECT_TRUE(cs.sealed);
  EXPECT_NEAR(cs.traction, turgor, 1e-9 * turgor);  // the present turgor at the present volume
  // the wall shrunk about its centroid by 0.1% in radius: the content's Tait law, closed form
  State t = sim.state();
  const Vec3 c = wall_geometry(m, t, 0).centroid;
  for (Vec3& x : t.xw) x = c + (x - c) * 0.999;
  const double V = wall_geometry(m, t, 0).volume, V0 = cs.sealed_mass / m.cells[0].p.density;
  const double expected = turgor + (B / 7.0) * (std::pow(V0 / (V - cs.fluid_free_volume), 7.0) - 1.0);
  EXPECT_NEAR(sealed_pressure(m, t, 0), expected, 1e-9 * expected);
  EXPECT_GT(expected, turgor + 0.5 * B * 3e-3 * (V / V0));  // about B times the content's strain
  // and the traction on the triangles is that pressure: kernel and reference agree
  sim.mutable_state() = t;
  sim.mutable_state().cells[0].traction = sealed_pressure(m, t, 0);
  Workspace w;
  ForceSwitches sw = plates_only();
  sw.traction = true;
  compute_forces(m, sim.state(), w, sw);
  const ReferenceForces r = reference_forces(m, sim.state());
  for (int i = 0; i < t.n_wall(); ++i) ASSERT_LT(norm(w.fw[i] - r.traction[i]), 1e-12 * norm(r.traction[i]) + 1e-30) << i;
  // the SPH particles' gauge pressure is relative to the traction, and their mass transfer drives
  // them towards it
  const double traction = sim.state().cells[0].traction;
  for (int i = 0; i < t.n_fluid(); ++i)
    ASSERT_NEAR(w.pressure[i], law::TaitEos::from(m.cells[0].p).pressure(t.rho[i], turgor) - traction, 1e-6);
  sim.step();
  EXPECT_EQ(sim.state().cells[0].osmotic, -sim.state().cells[0].traction);
  EXPECT_GT(sim.state().cells[0].traction, turgor);
}

TEST(Plates, UnderTheMirrorASealedCellsFluidIsMeasuredFromTheTurgorAtTheSealing) {
  // the consistent fluid passes its gauge pressure to the wall through its images: measured from
  // the content's stiff pressure it would cancel it there, and its mass transfer would chase the
  // content's breathing (this start blew up, particles_escaped, after about 1000 steps)
  Model m;
  State s;
  initialise(load_params("apple", consistent_fluid_sets()), Resolution::Coarse, m, s);
  Simulation sim(m, s);
  sim.set_moisture(1.0);
  const double turgor = sim.state().cells[0].turgor;
  sim.seal(2.2e9);
  // the wall shrunk by 0.1% in radius: the content's pressure rises by megapascals, the fluid's
  // gauge stays relative to the turgor
  State t = sim.state();
  const Vec3 c = wall_geometry(m, t, 0).centroid;
  for (Vec3& x : t.xw) x = c + (x - c) * 0.999;
  t.cells[0].traction = sealed_pressure(m, t, 0);
  ASSERT_GT(t.cells[0].traction, turgor + 1e6);
  EXPECT_EQ(gauge_reference(m, t.cells[0]), turgor);
  Workspace w;
  compute_forces(m, t, w);
  const law::TaitEos eos = law::TaitEos::from(m.cells[0].p);
  for (int i = 0; i < t.n_fluid(); ++i) ASSERT_EQ(w.pressure[i], eos.pressure(w.density[i], turgor) - turgor) << i;
  // the mass transfer fills the fluid to the turgor, and the sealed start stays healthy
  sim.step();
  EXPECT_EQ(sim.state().cells[0].osmotic, -turgor);
  for (int k = 0; k < 2000; ++k) sim.step();
  const HealthReport health = sim.check_health();
  EXPECT_TRUE(health.ok) << health.criterion << ": " << health.message;
}

TEST(Plates, AWallCirculatingRigidlyBetweenThePlatesIsAtRest) {
  Model m;
  State s;
  pressed_apple(0.0, m, s);
  Vec3 centre{};
  for (const Vec3& x : s.xw) centre += x;
  centre = centre / static_cast<double>(s.n_wall());
  const Vec3 omega{25.0, -20.0, 3.0}, drift{1e-3, 0, 0};
  for (int i = 0; i < s.n_wall(); ++i) s.vw[i] = drift + cross(omega, s.xw[i] - centre);
  EXPECT_GT(largest_cell_rms_speed(m, s.vw), 1e-3);
  EXPECT_LT(largest_cell_rms_speed(m, s.vw, &s.xw), 1e-15);
  // a deformation on top of it is still seen, in full
  std::vector<Vec3> v = s.vw;
  double v2 = 0;
  for (int i = 0; i < s.n_wall(); ++i) {
    const Vec3 r = s.xw[i] - centre;
    const Vec3 breathe = r * (1e-3 / norm(r));  // 1 mm/s outwards
    v[i] += breathe;
    v2 += norm2(breathe);
  }
  EXPECT_NEAR(largest_cell_rms_speed(m, v, &s.xw), std::sqrt(v2 / s.n_wall()), 1e-6 * std::sqrt(v2 / s.n_wall()));
}

TEST(Plates, StepsGiveTheSameBitsOnOneAndTwoThreads) {
  Model m;
  State s;
  pressed_apple(0.3e-6, m, s);
  const State a = celldry::testing::steps_on_threads(m, s, 300, 1), b = celldry::testing::steps_on_threads(m, s, 300, 2);
  EXPECT_TRUE(celldry::testing::same_bits(a.xw, b.xw));
  EXPECT_TRUE(celldry::testing::same_bits(a.vw, b.vw));
  EXPECT_TRUE(celldry::testing::same_bits(a.xf, b.xf));
  // and the plates did push: the wall's top came down
  double top_before = -1, top_after = -1;
  for (int i = 0; i < a.n_wall(); ++i) top_before = std::max(top_before, s.xw[i].z), top_after = std::max(top_after, a.xw[i].z);
  EXPECT_LT(top_after, top_before - 0.1e-6);
}
