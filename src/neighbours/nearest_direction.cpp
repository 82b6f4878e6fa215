#include "neighbours/nearest_direction.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace celldry {

namespace {

/// The first of the points point(0..n-1) (increasing indices) with the largest
/// dot(x_v - c, u) / |x_v - c|; a point at c never wins (its cosine is NaN).
template <class Point>
int first_best(const std::vector<Vec3>& x, const Vec3& c, const Vec3& u, int n, Point point) {
  int best = 0;
  double best_dot = -2;
  for (int k = 0; k < n; ++k) {
    const int v = point(k);
    const Vec3 q = x[v] - c;
    const double cd = dot(q, u) / norm(q);
    if (cd > best_dot) {
      best_dot = cd;
      best = v;
    }
  }
  return best;
}

}  // namespace

int scan_nearest_direction(const std::vector<Vec3>& x, const Vec3& c, const Vec3& u) {
  return first_best(x, c, u, static_cast<int>(x.size()), [](int k) { return k; });
}

NearestDirection::NearestDirection(const std::vector<Vec3>& x, const Vec3& c) : x_(x), c_(c) {
  const int n = static_cast<int>(x.size());
  dir_.reserve(x.size());
  index_.reserve(x.size());
  for (int v = 0; v < n; ++v) {
    const Vec3 q = x[v] - c;
    const double l = norm(q);
    if (l > 0) {
      dir_.push_back(q / l);
      index_.push_back(v);
    }
  }
  // three mean spacings of n points spread evenly over the unit sphere
  radius_ = n > 0 ? 3.0 * std::sqrt(4.0 * std::numbers::pi / n) : 1.0;
  if (!dir_.empty()) cells_.build(dir_, radius_);
}

int NearestDirection::best(const Vec3& u, std::vector<int>& candidates, bool* scanned_all) const {
  candidates.clear();
  double nearest2 = 1e300;
  if (!dir_.empty())
    cells_.for_each_within(u, radius_, dir_, [&](int k, const Vec3&, double r2) {
      candidates.push_back(index_[k]);
      nearest2 = std::min(nearest2, r2);
    });
  // The best point's chord to u is at most the nearest candidate's (up to rounding, ~1e-16), so
  // when that is within half the search chord the best point is a candidate.
  const bool all = candidates.empty() || nearest2 > 0.25 * radius_ * radius_;
  if (scanned_all) *scanned_all = all;
  if (all) return scan_nearest_direction(x_, c_, u);
  std::sort(candidates.begin(), candidates.end());  // the scan's order, for its tie-break
  return first_best(x_, c_, u, static_cast<int>(candidates.size()), [&](int k) { return candidates[k]; });
}

}  // namespace celldry
