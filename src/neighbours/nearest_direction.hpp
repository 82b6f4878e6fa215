// The point of a set whose direction from a centre is closest to a given direction: the leak test's
// search (run/simulation.cpp) for the wall vertex whose triangles a ray from the wall's centroid
// crosses first.
#pragma once
#include <vector>

#include "core/vec3.hpp"
#include "neighbours/cell_list.hpp"

namespace celldry {

/// The first point v (lowest index) with the largest dot(x_v - c, u) / |x_v - c| for a unit
/// direction u, by scanning every point (the reference; a point at c never wins).
int scan_nearest_direction(const std::vector<Vec3>& x, const Vec3& c, const Vec3& u);

/// The same answer as scan_nearest_direction, from O(1) candidates: a cell list of the points' unit
/// directions (x_v - c) / |x_v - c|, searched within a chord of three mean spacings around u. The
/// candidates' answer is taken when the nearest of them lies within half that chord, where the
/// best point is certainly among them whatever the rounding; otherwise every point is scanned.
/// Holds a reference to x, which must outlive it and not change.
class NearestDirection {
 public:
  NearestDirection(const std::vector<Vec3>& x, const Vec3& c);
  /// `candidates` is scratch, one per thread; `scanned_all`, where given, tells whether every
  /// point had to be scanned.
  int best(const Vec3& u, std::vector<int>& candidates, bool* scanned_all = nullptr) const;

 private:
  const std::vector<Vec3>& x_;
  Vec3 c_;
  std::vector<Vec3> dir_;
  std::vector<int> index_;
  double radius_ = 1;
  CellList cells_;
};

}  // namespace celldry
