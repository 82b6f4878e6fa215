// Portable, seeded random deviates: the same values on every platform, compiler and library, so
// that a seed gives the same tissue everywhere (the standard library's distributions do not).
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>

namespace celldry {

/// splitmix64: a portable stream of 64-bit values.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// A uniform deviate in [0, 1) from the stream.
inline double uniform01(std::uint64_t& state) { return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53; }

/// A standard normal deviate (Box-Muller) from the stream.
inline double standard_normal(std::uint64_t& state) {
  const double u1 = (static_cast<double>(splitmix64(state) >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
  const double u2 = uniform01(state);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// `mean` times a log-normal factor of mean 1 and coefficient of variation cv (z a standard normal
/// deviate): always positive, with the mean and the coefficient of variation asked for.
inline double varied(double mean, double cv, double z) {
  if (cv == 0.0) return mean;
  const double sigma = std::sqrt(std::log1p(cv * cv));
  return mean * std::exp(sigma * z - 0.5 * sigma * sigma);
}

}  // namespace celldry
