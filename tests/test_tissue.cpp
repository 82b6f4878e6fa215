// A tissue's forces between cells (physics/cell_contact.hpp, run/tissue.hpp): the contact and
// middle-lamella laws on their own, the tissue's set-up, the optimised kernel against the
// reference implementation, Newton's third law, force = -grad energy, bond breaking, the
// interpenetration check, the tissue's own damping rate and the same bits on 1 and 2 threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analysis/metrics.hpp"
#include "config/params.hpp"
#include "core/error.hpp"
#include "physics/cell_contact.hpp"
#include "physics/consistency.hpp"
#include "physics/forces.hpp"
#include "physics/reference.hpp"
#include "run/health.hpp"
#include "run/integrator.hpp"
#include "run/setup.hpp"
#include "run/simulation.hpp"
#include "run/tissue.hpp"
#include "test_util.hpp"

using namespace celldry;

namespace {

/// A coarse tissue of apple cells, spheres with the lamella formed at set-up unless `sets` names
/// other choices, with extra --set values.
void build(std::vector<std::string> sets, Model& m, State& s) {
  initialise_tissue(load_params("apple", celldry::testing::spheres(std::move(sets))), Resolution::Coarse, m, s);
}

/// Moves cell c's particles by d (to press cells together after the set-up).
void move_cell(const Model& m, State& s, int c, const Vec3& d) {
  for (int i = m.cells[c].wall.begin; i < m.cells[c].wall.end; ++i) s.xw[i] += d;
  for (int i = m.cells[c].fluid.begin; i < m.cells[c].fluid.end; ++i) s.xf[i] += d;
}

/// Only the tissue's forces.
ForceSwitches tissue_only() {
  ForceSwitches sw;
  sw.sph = sw.coupling = sw.transfer = sw.images = sw.wall = false;
  return sw;
}

double largest(const std::vector<Vec3>& v) {
  double x = 0;
  for (const Vec3& f : v) x = std::max(x, norm(f));
  return x;
}

}  // namespace

TEST(WallContact, ForceIsMinusTheEnergyGradientAndVanishesBeyondTheDistance) {
  const law::WallContact c{2e-6, 150.0};
  for (double r : {0.3e-6, 1e-6, 1.9e-6}) {
    const Vec3 d{r * 0.6, -r * 0.8, 0};
    const double dUdr = celldry::testing::central([&](double x) { return c.energy(x); }, r, 1e-12);
    EXPECT_NEAR(dot(c.force(d), d) / r, -dUdr, 1e-6 * std::abs(dUdr)) << r;  // repulsive: F along d, = -dU/dr
    EXPECT_NEAR(norm(c.force(d)), 150.0 * (2e-6 - r), 1e-12);
    const Vec3 f = c.force(d), g = c.force(-d);  // Newton's third law
    EXPECT_EQ(f.x, -g.x);
    EXPECT_EQ(f.y, -g.y);
  }
  EXPECT_EQ(norm(c.force(Vec3{2e-6, 0, 0})), 0.0);
  EXPECT_EQ(norm(c.force(Vec3{0, 3e-6, 0})), 0.0);
  EXPECT_EQ(c.energy(2.5e-6), 0.0);
}

TEST(LamellaBond, TensionIsTheEnergysDerivativeAndTheStrainIsOverTheThickness) {
  const law::LamellaBond b{10e-6, 200.0, 0.5e-6};
  for (double r : {9e-6, 10e-6, 10.2e-6, 11e-6}) {
    const double dUdr = celldry::testing::central([&](double x) { return b.energy(x); }, r, 1e-12);
    EXPECT_NEAR(b.tension(r), dUdr, 1e-6 * std::max(1e-12, std::abs(dUdr)));
    const Vec3 d{0, 0, r};
    EXPECT_NEAR(b.force(d).z, -200.0 * (r - 10e-6), 1e-15);  // pulls back when stretched
  }
  EXPECT_NEAR(b.strain(10.25e-6), 0.5, 1e-12);
}

TEST(Tissue, TheBlockHasItsCellsOnTheLatticeWithMirroredNeighbours) {
  const Params p = load_params("apple", celldry::testing::spheres({"tissue.cells_x=3", "tissue.cells_y=2", "tissue.cells_z=1"}));
  const auto cells = tissue_cells(p, Resolution::Coarse);
  ASSERT_EQ(cells.size(), 6u);
  const double spacing = 2 * p.radius + contact_distance(p, Resolution::Coarse);
  EXPECT_EQ(cells[0].centre.x, 0.0);
  EXPECT_NEAR(cells[1].centre.x, spacing, 1e-18);
  EXPECT_NEAR(cells[3].centre.y, spacing, 1e-18);
  EXPECT_TRUE(cells[1].mirror[0]);
  EXPECT_FALSE(cells[2].mirror[0]);
  EXPECT_TRUE(cells[4].mirror[1] && cells[4].mirror[0]);
  // hexagonal: every neighbour at the same distance
  const Params h = load_params("apple", celldry::testing::spheres({"tissue.lattice=hexagonal", "tissue.cells_x=2", "tissue.cells_y=2", "tissue.cells_z=2"}));
  const auto hc = tissue_cells(h, Resolution::Coarse);
  for (std::size_t a = 0; a < hc.size(); ++a)
    for (std::size_t b = a + 1; b < hc.size(); ++b) EXPECT_GE(norm(hc[a].centre - hc[b].centre), spacing * (1 - 1e-12));
  EXPECT_NEAR(norm(hc[0].centre - hc[1].centre), spacing, 1e-12 * spacing);
  EXPECT_NEAR(norm(hc[0].centre - hc[4].centre), spacing, 1e-12 * spacing);  // the next layer
}

TEST(Tissue, TheContactDistanceIsAShareOfTheBondLengthOrAFixedLength) {
  // by default a share of the mean bond length, so that it halves from coarse to the paper's mesh
  const Params p = load_params("apple", celldry::testing::spheres({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1"}));
  const double coarse = contact_distance(p, Resolution::Coarse), paper = contact_distance(p, Resolution::Paper);
  EXPECT_GT(coarse, 1.5 * paper);
  Model m;
  State s;
  initialise_tissue(p, Resolution::Coarse, m, s);
  ASSERT_EQ(m.tissue.contact_distance.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    double sum = 0;
    for (int k = m.cells[c].bonds.begin; k < m.cells[c].bonds.end; ++k) sum += m.top.bond_l0[k];
    EXPECT_DOUBLE_EQ(m.tissue.contact_distance[c], sum / m.cells[c].bonds.size());
  }
  // tissue.contact_distance_um: the same length at every resolution, at set-up and in the model
  const Params f =
      load_params("apple", celldry::testing::spheres({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1",
                                                      "tissue.contact_distance_um=7.5"}));
  EXPECT_DOUBLE_EQ(contact_distance(f, Resolution::Coarse), 7.5e-6);
  EXPECT_DOUBLE_EQ(contact_distance(f, Resolution::Paper), 7.5e-6);
  initialise_tissue(f, Resolution::Coarse, m, s);
  for (double d : m.tissue.contact_distance) EXPECT_DOUBLE_EQ(d, 7.5e-6);
  EXPECT_DOUBLE_EQ(m.tissue.contact_range, 7.5e-6);
  // the cells stand that much further apart than their diameters
  EXPECT_NEAR(tissue_cells(f, Resolution::Coarse)[1].centre.x, 2 * f.radius + 7.5e-6, 1e-18);
  // both keys at once are refused, naming both
  try {
    load_params("apple", {"tissue.contact_distance_um=6", "tissue.contact_distance_over_spacing=0.5"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tissue.contact_distance_um = 6"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tissue.contact_distance_over_spacing = 0.5"), std::string::npos) << e.what();
  }
}

TEST(Tissue, AMirroredCellIsTheMirrorImageOfTheCellAlone) {
  const Params p = load_params("apple");
  Model a, b;
  State sa, sb;
  initialise({CellSpec{p, Vec3{}, {}}}, Resolution::Coarse, a, sa);
  initialise({CellSpec{p, Vec3{}, {true, false, false}}}, Resolution::Coarse, b, sb);
  for (int i = 0; i < sa.n_wall(); ++i) {
    EXPECT_EQ(sb.xw[i].x, -sa.xw[i].x);
    EXPECT_EQ(sb.xw[i].y, sa.xw[i].y);
  }
  // the same triangles turned outwards: the same enclosed volume
  double va = 0, vb = 0;
  for (const auto& t : a.top.triangles) va += dot(sa.xw[t[0]], cross(sa.xw[t[1]], sa.xw[t[2]]));
  for (const auto& t : b.top.triangles) vb += dot(sb.xw[t[0]], cross(sb.xw[t[1]], sb.xw[t[2]]));
  EXPECT_GT(vb, 0);
  EXPECT_NEAR(vb, va, 1e-9 * va);
}

TEST(Tissue, MiddleLamellaBondsJoinFacingParticlesOfDifferentCellsOnceEach) {
  Model m;
  State s;
  build({"tissue.cells_x=2", "tissue.cells_y=2", "tissue.cells_z=1"}, m, s);
  const TissueModel& T = m.tissue;
  ASSERT_TRUE(T.contact);
  ASSERT_GT(T.lamella.size(), 4u * 5u);  // every face of the 2x2 block has a patch of bonds
  std::vector<int> bonds_of(static_cast<std::size_t>(s.n_wall()), 0);
  for (std::size_t b = 0; b < T.lamella.size(); ++b) {
    const auto [i, j] = T.lamella[b];
    EXPECT_NE(m.wall_cell[i], m.wall_cell[j]);
    const double r = norm(s.xw[i] - s.xw[j]);
    EXPECT_EQ(r, T.lamella_l0[b]);  // at rest at set-up
    EXPECT_LT(r, m.p.lamella_capture * T.contact_range);
    ++bonds_of[i], ++bonds_of[j];
  }
  for (int n : bonds_of) EXPECT_LE(n, 1);
  // diagonal neighbours of the 2x2 block are too far apart to bond
  for (const auto& b : T.lamella) EXPECT_FALSE((m.wall_cell[b[0]] == 0 && m.wall_cell[b[1]] == 3) ||
                                               (m.wall_cell[b[0]] == 1 && m.wall_cell[b[1]] == 2));
  for (auto at : s.lamella_broken_at) EXPECT_EQ(at, -1);
  // the same set-up again: the same bonds
  Model m2;
  State s2;
  build({"tissue.cells_x=2", "tissue.cells_y=2", "tissue.cells_z=1"}, m2, s2);
  EXPECT_EQ(m2.tissue.lamella, T.lamella);
  // no adhesion: no bonds, the contact stays
  Model m3;
  State s3;
  build({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1", "tissue.adhesion=false"}, m3, s3);
  EXPECT_TRUE(m3.tissue.lamella.empty());
  EXPECT_TRUE(m3.tissue.contact);
}

TEST(Tissue, ALamellaFormedAtTheFreshStateJoinsTheCellsWhereTheyArePullingNothing) {
  // tissue.lamella_formed = fresh_state: contact alone at set-up; the bonds form where the cells
  // are at the fresh steady state (here: cell 1 moved as the turgor might have moved it)
  const std::vector<std::string> sets = {"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1",
                                         "tissue.lamella_formed=fresh_state"};
  Model m;
  State s;
  build(sets, m, s);
  EXPECT_TRUE(m.tissue.contact);
  EXPECT_TRUE(m.tissue.lamella.empty());
  EXPECT_TRUE(s.lamella_broken_at.empty());
  move_cell(m, s, 1, Vec3{1.5e-6, 0.4e-6, -0.2e-6});
  Simulation sim(m, s);
  const int formed = sim.form_fresh_lamella();
  const TissueModel& T = sim.model().tissue;
  ASSERT_GT(formed, 5);
  ASSERT_EQ(T.lamella.size(), static_cast<std::size_t>(formed));
  EXPECT_EQ(sim.state().lamella_broken_at, std::vector<std::int64_t>(T.lamella.size(), -1));
  // the bonds the set-up would form at these positions, each at rest at its present length
  Model mu;
  State su;
  build({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1"}, mu, su);
  move_cell(mu, su, 1, Vec3{1.5e-6, 0.4e-6, -0.2e-6});
  form_lamella(mu, su, true);
  EXPECT_EQ(T.lamella, mu.tissue.lamella);
  EXPECT_EQ(T.lamella_l0, mu.tissue.lamella_l0);
  ForceSwitches lamella_only = tissue_only();
  lamella_only.contact = false;
  Workspace w;
  compute_forces(sim.model(), sim.state(), w, lamella_only);
  EXPECT_EQ(largest(w.fw), 0.0);
  // the forces the run goes on with are those it had (the bonds pull nothing yet)
  Simulation before(m, s);
  EXPECT_TRUE(celldry::testing::same_bits(sim.workspace().fw, before.workspace().fw));
  // set_up forms them at set-up, and has nothing to form at the fresh state
  Simulation set_up(mu, su);
  EXPECT_EQ(set_up.form_fresh_lamella(), -1);
}

TEST(Tissue, AOneCellTissueIsTheSingleCellBitForBit) {
  Model mt, mc;
  State st, sc;
  build({"tissue.cells_x=1", "tissue.cells_y=1", "tissue.cells_z=1"}, mt, st);
  initialise(load_params("apple", {"tissue.cells_x=1", "tissue.cells_y=1", "tissue.cells_z=1"}), Resolution::Coarse, mc, sc);
  EXPECT_FALSE(mt.tissue.active());
  Integrator a(mt, st), b(mc, sc);
  for (int k = 0; k < 200; ++k) a.step(), b.step();
  ASSERT_EQ(a.state().n_wall(), b.state().n_wall());
  EXPECT_TRUE(celldry::testing::same_bits(a.state().xw, b.state().xw));
  EXPECT_TRUE(celldry::testing::same_bits(a.state().xf, b.state().xf));
}

TEST(Tissue, TheKernelsForcesBetweenCellsEqualTheReferenceAndObeyNewtonsThirdLaw) {
  Model m;
  State s;
  build({"tissue.cells_x=2", "tissue.cells_y=2", "tissue.cells_z=1"}, m, s);
  // pressed together along x and pulled apart along y: contact and stretched bonds both act
  move_cell(m, s, 1, Vec3{-3e-6, 0.4e-6, 0});
  move_cell(m, s, 3, Vec3{-3e-6, 0.2e-6, 0});
  move_cell(m, s, 2, Vec3{0.1e-6, 0.15e-6, 0});
  celldry::testing::perturb(s, 0.05e-6, 0, 7);
  Workspace w;
  compute_forces(m, s, w, tissue_only());
  const ReferenceForces r = reference_forces(m, s);
  std::vector<Vec3> expected(s.xw.size());
  for (int i = 0; i < s.n_wall(); ++i) expected[i] = r.contact[i] + r.lamella[i];
  const double scale = largest(expected);
  ASSERT_GT(largest(r.contact), 0.0);
  ASSERT_GT(largest(r.lamella), 0.0);
  Vec3 total{}, torque{};
  for (int i = 0; i < s.n_wall(); ++i) {
    ASSERT_LT(norm(w.fw[i] - expected[i]), 1e-12 * scale) << i;
    EXPECT_EQ(w.ftissue[i].x, w.fw[i].x);
    total += w.fw[i];
    torque += cross(s.xw[i], w.fw[i]);
  }
  EXPECT_LT(norm(total), 1e-12 * scale);
  EXPECT_LT(norm(torque), 1e-12 * scale * 300e-6);
}

TEST(Tissue, TheForcesBetweenCellsAreMinusTheGradientOfTheirEnergy) {
  Model m;
  State s;
  build({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1"}, m, s);
  move_cell(m, s, 1, Vec3{-4e-6, 0.3e-6, 0});
  celldry::testing::perturb(s, 0.05e-6, 0, 3);
  Workspace w;
  compute_forces(m, s, w, tissue_only());
  // the wall particles with the largest forces (in contact, or bonded)
  std::vector<int> order(static_cast<std::size_t>(s.n_wall()));
  for (int i = 0; i < s.n_wall(); ++i) order[i] = i;
  std::partial_sort(order.begin(), order.begin() + 12, order.end(),
                    [&](int a, int b) { return norm(w.fw[a]) > norm(w.fw[b]); });
  ASSERT_GT(norm(w.fw[order[0]]), 0.0);
  for (int q = 0; q < 12; ++q) {
    const int i = order[q];
    for (int axis = 0; axis < 3; ++axis) {
      const auto U = [&](double x) {
        State t = s;
        (axis == 0 ? t.xw[i].x : axis == 1 ? t.xw[i].y : t.xw[i].z) = x;
        return reference_tissue_energy(m, t);
      };
      const double x0 = axis == 0 ? s.xw[i].x : axis == 1 ? s.xw[i].y : s.xw[i].z;
      const double f = axis == 0 ? w.fw[i].x : axis == 1 ? w.fw[i].y : w.fw[i].z;
      EXPECT_NEAR(f, -celldry::testing::central(U, x0, 1e-11), 1e-5 * norm(w.fw[order[0]])) << i << " " << axis;
    }
  }
}

TEST(Tissue, ABondBreaksPastItsBreakingStrainAndStaysBroken) {
  Model m;
  State s;
  build({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1", "tissue.lamella_breaking_strain=0.5",
         "tissue.lamella_thickness_um=0.5"},
        m, s);
  ASSERT_FALSE(m.tissue.lamella.empty());
  const auto [i, j] = m.tissue.lamella[0];
  const Vec3 axis = (s.xw[i] - s.xw[j]) / norm(s.xw[i] - s.xw[j]);
  const double l0 = m.tissue.lamella_l0[0];
  s.step = 41;
  s.xw[i] = s.xw[j] + axis * (l0 + 0.249e-6);  // strain 0.498
  EXPECT_EQ(break_stretched_lamella(m, s), 0);
  EXPECT_TRUE(s.lamella_intact(0));
  s.xw[i] = s.xw[j] + axis * (l0 + 0.251e-6);  // strain 0.502
  EXPECT_EQ(break_stretched_lamella(m, s), 1);
  EXPECT_EQ(s.lamella_broken_at[0], 41);
  for (std::size_t b = 1; b < m.tissue.lamella.size(); ++b) EXPECT_TRUE(s.lamella_intact(static_cast<int>(b)));
  // back at rest it stays broken, and exerts nothing
  s.xw[i] = s.xw[j] + axis * l0;
  EXPECT_EQ(break_stretched_lamella(m, s), 0);
  EXPECT_FALSE(s.lamella_intact(0));
  s.xw[i] = s.xw[j] + axis * (l0 + 2e-6);
  const ReferenceForces r = reference_forces(m, s);
  EXPECT_EQ(norm(r.lamella[i]), 0.0);
}

TEST(Tissue, AWallParticleInsideAnotherCellIsFoundAndReported) {
  Model m;
  State s;
  build({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1"}, m, s);
  EXPECT_TRUE(wall_inside_other_cells(m, s).empty());
  EXPECT_NEAR(winding_number(m.cells[0].centre, m, s, 0), 1.0, 1e-9);
  EXPECT_NEAR(winding_number(m.cells[1].centre, m, s, 0), 0.0, 1e-9);
  // cell 1's wall particle nearest cell 0, pushed 5 um into it
  int nearest = m.cells[1].wall.begin;
  for (int i = m.cells[1].wall.begin; i < m.cells[1].wall.end; ++i)
    if (s.xw[i].x < s.xw[nearest].x) nearest = i;
  s.xw[nearest].x -= 20e-6;
  // it is inside cell 0; and the spike its move drew in cell 1's wall encloses the particle of
  // cell 0 it faced (its mirror image, on the same line), which is inside cell 1 now
  const int facing = nearest - m.cells[1].wall.begin;
  EXPECT_EQ(wall_inside_other_cells(m, s), (std::vector<int>{facing, nearest}));
  std::vector<double> area0(m.top.triangles.size(), 1e-30);
  const HealthReport h = check_health(m, s, area0);
  EXPECT_EQ(h.criterion, "interpenetration");
  EXPECT_EQ(h.particle_ids, (std::vector<int>{facing, nearest}));
  // moved back: none
  s.xw[nearest].x += 20e-6;
  EXPECT_TRUE(wall_inside_other_cells(m, s).empty());
}

TEST(Tissue, TheContactListsHoldEveryPairInRange) {
  Model m;
  State s;
  build({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1"}, m, s);
  move_cell(m, s, 1, Vec3{-5e-6, 0, 0});
  Workspace w;
  compute_forces(m, s, w, tissue_only());
  const auto& L = w.lists;
  ASSERT_FALSE(L.ss_offset.empty());
  int in_range = 0;
  for (int k = 0; k < m.n_sites(); ++k)
    for (int j = 0; j < m.n_sites(); ++j) {
      if (m.tissue.site_cell[j] == m.tissue.site_cell[k] || norm(w.sites[k] - w.sites[j]) >= m.tissue.contact_range) continue;
      ++in_range;
      const bool listed = std::binary_search(L.ss.begin() + L.ss_offset[k], L.ss.begin() + L.ss_offset[k + 1], j);
      ASSERT_TRUE(listed) << k << " " << j;
    }
  EXPECT_GT(in_range, 10);
}

TEST(Tissue, AStepGivesTheSameBitsOnOneAndTwoThreads) {
  // spheres, and the default Voronoi cells (with their lamella at set-up, so that it is stepped too)
  for (const char* geometry : {"tissue.geometry=spheres", "tissue.geometry=voronoi"}) {
    SCOPED_TRACE(geometry);
    Model m;
    State s;
    build({"tissue.cells_x=2", "tissue.cells_y=1", "tissue.cells_z=1", geometry}, m, s);
    ASSERT_FALSE(m.tissue.lamella.empty());
    move_cell(m, s, 1, Vec3{-2e-6, 0.5e-6, 0});
    const State a = celldry::testing::steps_on_threads(m, s, 300, 1), b = celldry::testing::steps_on_threads(m, s, 300, 2);
    EXPECT_TRUE(celldry::testing::same_bits(a.xw, b.xw));
    EXPECT_TRUE(celldry::testing::same_bits(a.vw, b.vw));
    EXPECT_TRUE(celldry::testing::same_bits(a.xf, b.xf));
    EXPECT_EQ(a.lamella_broken_at, b.lamella_broken_at);
  }
}

TEST(Tissue, ATissueIsDampedAtItsOwnRateAndOneCellAtTheSingleCellsRate) {
  // the relaxation stage's damped steps from one state, with either rate changed
  const auto damped_steps = [](int cells, const std::string& change) {
    Model m;
    State s;
    std::vector<std::string> sets = {"tissue.cells_x=" + std::to_string(cells), "tissue.cells_y=1", "tissue.cells_z=1"};
    if (!change.empty()) sets.push_back(change);
    build(sets, m, s);
    if (cells > 1) move_cell(m, s, 1, Vec3{-2e-6, 0.5e-6, 0});
    s.damped = true;
    return celldry::testing::steps_on_threads(m, s, 50, 1);
  };
  for (int cells : {2, 1}) {
    const State base = damped_steps(cells, "");
    const State single_rate = damped_steps(cells, "relaxation.damping_rate_per_s=1e6");
    const State tissue_rate = damped_steps(cells, "tissue.damping_rate_per_s=1e6");
    // a block of cells follows tissue.damping_rate_per_s only; one cell, relaxation.damping_rate_per_s only
    const State& follows = cells > 1 ? tissue_rate : single_rate;
    const State& ignores = cells > 1 ? single_rate : tissue_rate;
    EXPECT_TRUE(celldry::testing::same_bits(base.vw, ignores.vw)) << cells;
    EXPECT_TRUE(celldry::testing::same_bits(base.vf, ignores.vf)) << cells;
    EXPECT_FALSE(celldry::testing::same_bits(base.vw, follows.vw)) << cells;
  }
}

TEST(Tissue, TheCutAreaIsTheWallsCrossSection) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  const double R = m.cells[0].R0;
  // through the centre: the inscribed polyhedron's section, a little inside the circle
  for (const Vec3& n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.6, 0, 0.8}}) {
    const double a = cut_area(m, s, 0, Vec3{}, n);
    EXPECT_LT(a, 3.141592653589793 * R * R);
    EXPECT_GT(a, 0.99 * 3.141592653589793 * R * R);
    // the other side's cap gives the same section
    EXPECT_NEAR(cut_area(m, s, 0, Vec3{}, n * -1.0), a, 1e-9 * a);
  }
  // off centre by R/2: pi (R^2 - R^2/4)
  EXPECT_NEAR(cut_area(m, s, 0, Vec3{0, 0, 0.5 * R}, Vec3{0, 0, 1}), 0.75 * 3.141592653589793 * R * R,
              0.015 * 3.141592653589793 * R * R);
  EXPECT_EQ(cut_area(m, s, 0, Vec3{0, 0, 1.1 * R}, Vec3{0, 0, 1}), 0.0);  // the plane misses the cell
}

TEST(Tissue, CellToCellVariationHasTheMeanAndSpreadAskedForAndIsSeeded) {
  const Params p = load_params("apple");
  const Params same = varied_cell(p, 5);
  EXPECT_EQ(params_to_json(same), params_to_json(p));  // no variation asked: every cell the tissue's
  const Params q = load_params("apple", {"tissue.shear_modulus_cv=0.2", "tissue.permeability_cv=0.5"});
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Params c = varied_cell(q, i);
    const double g = c.shear_modulus / q.shear_modulus;
    sum += g, sum2 += g * g;
    ASSERT_GT(c.permeability, 0.0);
    ASSERT_EQ(c.wall_thickness, q.wall_thickness);  // not varied
    ASSERT_EQ(c.contraction_a, q.contraction_a);
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 3 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.2, 0.01);
  // the same seed and index: the same cell; another seed: another draw
  EXPECT_EQ(varied_cell(q, 7).shear_modulus, varied_cell(q, 7).shear_modulus);
  EXPECT_NE(varied_cell(q, 7).shear_modulus, varied_cell(q, 8).shear_modulus);
  const Params other_seed = load_params("apple", {"tissue.shear_modulus_cv=0.2", "seed=2"});
  EXPECT_NE(varied_cell(other_seed, 7).shear_modulus, varied_cell(q, 7).shear_modulus);
  // each key keeps its draws whether or not another key varies
  const Params only_g = load_params("apple", {"tissue.shear_modulus_cv=0.2"});
  EXPECT_EQ(varied_cell(only_g, 3).shear_modulus, varied_cell(q, 3).shear_modulus);
  // a draw the model does not allow is refused, naming the cell and the key
  const Params wide = load_params("apple", {"tissue.contraction_a_cv=2"});
  bool refused = false;
  for (int i = 0; i < 200 && !refused; ++i) {
    try {
      varied_cell(wide, i);
    } catch (const InputError& e) {
      refused = true;
      EXPECT_NE(std::string(e.what()).find("of the tissue"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cell.contraction_a"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(refused);
}
