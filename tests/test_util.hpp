// Helpers shared by the tests: central differences, a perturbed state, steps on a given number of
// threads, and the keys of a block of spheres.
#pragma once
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <omp.h>

#include "run/integrator.hpp"
#include "state/state.hpp"

namespace celldry::testing {

/// dU/dx at x by central differences with step h.
inline double central(const std::function<double(double)>& U, double x, double h) { return (U(x + h) - U(x - h)) / (2 * h); }

/// Moves every particle by a normal deviate of dx per component, gives it a velocity of dv per
/// component and its density a relative deviation of 1e-4, from `seed`.
inline void perturb(State& s, double dx, double dv, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& x : s.xf) x += Vec3{g(rng), g(rng), g(rng)} * dx;
  for (auto& x : s.xw) x += Vec3{g(rng), g(rng), g(rng)} * dx;
  for (auto& v : s.vf) v = Vec3{g(rng), g(rng), g(rng)} * dv;
  for (auto& v : s.vw) v = Vec3{g(rng), g(rng), g(rng)} * dv;
  for (auto& r : s.rho) r *= 1.0 + 1e-4 * g(rng);
}

/// The state after `steps` integrator steps from s on `threads` OpenMP threads (the thread count
/// is restored after).
inline State steps_on_threads(const Model& m, const State& s, int steps, int threads) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  Integrator it(m, s);
  for (int k = 0; k < steps; ++k) it.step();
  omp_set_num_threads(before);
  return it.state();
}

/// Whether two particle arrays hold the same bits.
inline bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(Vec3) * a.size()) == 0;
}

/// `sets` for a block of spheres with the lamella formed at set-up, whose symmetric cells and bonds
/// many tests build on (the default tissue is Voronoi cells): tissue.geometry = spheres and
/// tissue.lamella_formed = set_up, each unless `sets` names it.
inline std::vector<std::string> spheres(std::vector<std::string> sets) {
  const auto names = [&](const std::string& key) {
    for (const auto& s : sets)
      if (s.rfind(key + "=", 0) == 0) return true;
    return false;
  };
  if (!names("tissue.geometry")) sets.push_back("tissue.geometry=spheres");
  if (!names("tissue.lamella_formed")) sets.push_back("tissue.lamella_formed=set_up");
  return sets;
}

}  // namespace celldry::testing
