// Helpers shared by the tests: central differences, and a perturbed state.
#pragma once
#include <functional>
#include <random>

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

}  // namespace celldry::testing
