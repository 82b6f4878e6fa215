// Helpers of the per-term tests (test_<term>.cpp): central differences.
#pragma once
#include <functional>

namespace celldry::testing {

/// dU/dx at x by central differences with step h.
inline double central(const std::function<double(double)>& U, double x, double h) { return (U(x + h) - U(x - h)) / (2 * h); }

}  // namespace celldry::testing
