// Cell-linked list equals brute force; Verlet lists give the same forces as freshly built ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "run/setup.hpp"
#include "core/error.hpp"
#include "neighbours/cell_list.hpp"
#include "neighbours/nearest_direction.hpp"
#include "physics/forces.hpp"

using namespace celldry;

TEST(CellList, EqualsBruteForceOnRandomPoints) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> x(800);
  for (auto& p : x) p = {u(rng), 0.5 * u(rng), 2.0 * u(rng)};
  for (double radius : {0.05, 0.17, 0.4}) {
    CellList cl;
    cl.build(x, radius);
    for (std::size_t i = 0; i < x.size(); i += 7) {
      std::vector<int> got, want;
      cl.for_each_within(x[i], radius, x, [&](int j, const Vec3&, double) { got.push_back(j); });
      for (std::size_t j = 0; j < x.size(); ++j)
        if (norm(x[i] - x[j]) < radius) want.push_back(static_cast<int>(j));
      std::sort(got.begin(), got.end());
      EXPECT_EQ(got, want) << "point " << i << " radius " << radius;
    }
    // a query point outside the binned box still finds its neighbours
    const Vec3 q{1.02, 0.0, 0.0};
    std::vector<int> got, want;
    cl.for_each_within(q, radius, x, [&](int j, const Vec3&, double) { got.push_back(j); });
    for (std::size_t j = 0; j < x.size(); ++j)
      if (norm(q - x[j]) < radius) want.push_back(static_cast<int>(j));
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, want);
  }
}

// The leak test's search: the same vertex as the scan of every vertex, on shells from a sphere to
// a dented, stretched one, for directions at random and straight at vertices (and a near tie: a
// vertex repeated further out along its direction).
TEST(NearestDirection, EqualsTheScanOfEveryPoint) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto random_unit = [&] {
    for (;;) {
      const Vec3 d{u(rng), u(rng), u(rng)};
      if (norm2(d) > 1e-4 && norm2(d) <= 1.0) return d / norm(d);
    }
  };
  for (int shape = 0; shape < 3; ++shape) {
    std::vector<Vec3> x(2000);
    for (auto& p : x) {
      const Vec3 d = random_unit();
      double r = 75e-6;
      if (shape >= 1) r *= 1.0 + 0.05 * u(rng);                   // rough
      if (shape == 2) r *= d.z > 0.6 ? 0.5 : 1.0;                  // a deep dent
      p = Vec3{d.x * 1.4, d.y, d.z * 0.8} * r + Vec3{3e-6, -1e-6, 2e-6};  // stretched, off centre
    }
    const Vec3 c{3e-6, -1e-6, 2e-6};
    x.push_back(c + (x[17] - c) * 1.5);
    const NearestDirection nd(x, c);
    std::vector<int> scratch;
    int fast = 0;
    for (int k = 0; k < 3000; ++k) {
      const Vec3 dir = k % 3 == 0 ? (x[k % x.size()] - c) / norm(x[k % x.size()] - c) : random_unit();
      bool all = true;
      EXPECT_EQ(nd.best(dir, scratch, &all), scan_nearest_direction(x, c, dir)) << "shape " << shape << " direction " << k;
      fast += all ? 0 : 1;
    }
    EXPECT_GT(fast, 2500) << "shape " << shape << ": the candidates should answer most queries";
  }
}

TEST(NearestDirection, FallsBackToTheScanWhereThePointsAreSparse) {
  // points in a cap around +x only, and one at the centre: a query towards -x finds no candidate
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Vec3> x;
  for (int k = 0; k < 1000; ++k) x.push_back(Vec3{1.0, u(rng), u(rng)});
  x.push_back(Vec3{});
  const NearestDirection nd(x, Vec3{});
  std::vector<int> scratch;
  bool all = false;
  const Vec3 back{-1, 0, 0};
  EXPECT_EQ(nd.best(back, scratch, &all), scan_nearest_direction(x, Vec3{}, back));
  EXPECT_TRUE(all);
  const Vec3 ahead{1, 0, 0};
  EXPECT_EQ(nd.best(ahead, scratch, &all), scan_nearest_direction(x, Vec3{}, ahead));
  EXPECT_FALSE(all);
  EXPECT_NE(nd.best(ahead, scratch), 1000);  // the point at the centre never wins
}

TEST(VerletLists, ReusedListsGiveTheSameForcesAsFreshOnes) {
  Model m;
  State s;
  initialise(load_params("apple"), Resolution::Coarse, m, s);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& v : s.vf) v = {g(rng) * 0.01, g(rng) * 0.01, g(rng) * 0.01};
  Workspace w;
  compute_forces(m, s, w);
  const long builds = w.lists.builds;
  // move particles by less than half the skin: the lists are kept
  const double step = 0.2 * m.p.neighbour_skin * m.cells[0].h0;
  for (auto& x : s.xf) x += Vec3{g(rng), g(rng), g(rng)} * (step / 3.0);
  compute_forces(m, s, w);
  EXPECT_EQ(w.lists.builds, builds);
  Workspace fresh;
  compute_forces(m, s, fresh);
  for (int i = 0; i < s.n_fluid(); ++i) {
    EXPECT_NEAR(norm(w.af[i] - fresh.af[i]), 0.0, 1e-9 * (norm(fresh.af[i]) + 1.0)) << i;
    EXPECT_NEAR(w.drho[i], fresh.drho[i], 1e-9 * (std::abs(fresh.drho[i]) + 1.0));
  }
  for (int i = 0; i < s.n_wall(); ++i) EXPECT_NEAR(norm(w.fw[i] - fresh.fw[i]), 0.0, 1e-12 + 1e-9 * norm(fresh.fw[i]));
}

// The SPH kernel's slots (NeighbourLists::ff_slot_j): the k-th pair of row i sits in slot
// ff_group_offset[i / G] + k G + i % G, every pair has exactly one slot, padding repeats the row's
// own particle, and the transpose lists for each j the slots of its pairs in increasing first
// particle. Checked on a coarse apple whose fluid count is not a multiple of G, with G = 8 (the
// SPH pair forces in double) and 16 (numerics.sph_precision = single).
TEST(VerletLists, EveryFluidPairHasOneSlotAndTheTransposeListsItsSlots) {
  for (const auto& [precision, G] :
       {std::pair{"double", NeighbourLists::kLanes}, std::pair{"single", NeighbourLists::kLanesSingle}}) {
    SCOPED_TRACE(precision);
    Model m;
    State s;
    initialise(load_params("apple", {std::string("numerics.sph_precision=") + precision}), Resolution::Coarse, m, s);
    Workspace w;
    compute_forces(m, s, w);
    const auto& L = w.lists;
    ASSERT_EQ(L.lanes, G);
    const int n = s.n_fluid(), n_groups = (n + G - 1) / G;
    ASSERT_NE(n % G, 0) << "the test wants a partly filled last group";
    ASSERT_EQ(static_cast<int>(L.ff_group_offset.size()), n_groups + 1);
    ASSERT_EQ(L.ff_slot_j.size(), static_cast<std::size_t>(L.ff_group_offset[n_groups]));
    std::vector<int> first_of_slot(L.ff_slot_j.size(), -1);  // the row whose pair a slot holds
    long pairs = 0;
    for (int g = 0; g < n_groups; ++g) {
      const int base = L.ff_group_offset[g], longest = (L.ff_group_offset[g + 1] - base) / G;
      ASSERT_EQ((L.ff_group_offset[g + 1] - base) % G, 0);
      int longest_row = 0;
      for (int lane = 0; lane < G; ++lane) {
        const int i = g * G + lane;
        const int length = i < n ? L.ff_offset[i + 1] - L.ff_offset[i] : 0;
        longest_row = std::max(longest_row, length);
        for (int k = 0; k < longest; ++k) {
          const int slot = base + k * G + lane;
          if (k < length) {
            EXPECT_EQ(L.ff_slot_j[slot], L.ff[L.ff_offset[i] + k]);
            first_of_slot[slot] = i;
            ++pairs;
          } else {
            EXPECT_EQ(L.ff_slot_j[slot], std::min(i, n - 1));  // padding
          }
        }
      }
      EXPECT_EQ(longest, longest_row);  // no group wider than its longest row
    }
    EXPECT_EQ(pairs, static_cast<long>(L.ff.size()));
    ASSERT_EQ(L.ff_second_pair.size(), L.ff.size());
    for (int j = 0; j < n; ++j) {
      int previous_first = -1;
      for (int e = L.ff_second_offset[j]; e < L.ff_second_offset[j + 1]; ++e) {
        const int slot = L.ff_second_pair[e];
        ASSERT_GE(first_of_slot[slot], 0) << "the transpose of " << j << " names a padding slot";
        EXPECT_EQ(L.ff_slot_j[slot], j);
        EXPECT_GT(first_of_slot[slot], previous_first);  // in increasing first particle
        previous_first = first_of_slot[slot];
      }
    }
  }
}

// A blown-up run must end as a named numerical failure, not as out-of-range cell indices.
TEST(CellList, RefusesNonFiniteOrExplodedPositions) {
  CellList c;
  std::vector<Vec3> x = {{0, 0, 0}, {1e-6, 0, 0}, {0, std::nan(""), 0}};
  try {
    c.build(x, 1e-6);
    FAIL() << "no failure for a NaN position";
  } catch (const NumericalFailure& e) {
    EXPECT_EQ(e.criterion, "non_finite");
  }
  x[2] = {1e20, -1e20, 1e20};
  try {
    c.build(x, 1e-6);
    FAIL() << "no failure for particles spread over 1e20 m";
  } catch (const NumericalFailure& e) {
    EXPECT_EQ(e.criterion, "particles_escaped");
  }
  x[2] = {3e-6, 0, 0};
  EXPECT_NO_THROW(c.build(x, 1e-6));
}
