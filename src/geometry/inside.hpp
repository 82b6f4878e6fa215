// Is a point inside a closed triangulated surface? The winding number of the surface about the
// point, counted exactly as the signed crossings of a ray from the point along +z, with a grid
// over the surface's xy shadow so that a query tests only the triangles above or below the point.
// It is the integer the solid-angle sum (analysis/metrics.hpp, winding_number) rounds to, at a
// few dozen multiplications a query instead of one arctangent per triangle.
#pragma once
#include <array>
#include <vector>

#include "core/vec3.hpp"

namespace celldry {

class SurfaceWinding {
 public:
  /// The closed surface of the triangles [begin, end) (outward-oriented, indices into x; x may
  /// hold other points too). x and the triangles are read now and not kept.
  SurfaceWinding(const std::vector<Vec3>& x, const std::array<int, 3>* begin, const std::array<int, 3>* end);

  /// The surface's winding number about p: 1 inside a closed outward surface, 0 outside (2 or -1
  /// where a folded surface wraps p twice or inside out). A ray through a shared edge is counted
  /// once: the ray's shadow point is moved by an infinitesimal (ε, ε²) in xy (simulation of
  /// simplicity), and each edge's side is computed with its vertices in index order, so both of
  /// its triangles see the same side. Only a point within rounding error of a vertex's shadow, or
  /// on the surface itself, can be miscounted, as the solid-angle sum is there.
  int winding(const Vec3& p) const;

 private:
  /// False where p lies outside the surface's bounding box (so its winding number is 0).
  bool in_box(const Vec3& p) const {
    return p.x >= lo_.x && p.x <= hi_.x && p.y >= lo_.y && p.y <= hi_.y && p.z >= lo_.z && p.z <= hi_.z;
  }
  struct Corner {
    double x, y, z;
    int index;
  };
  int bin(double v, double origin, double width, int n) const;
  std::vector<std::array<Corner, 3>> tri_;
  Vec3 lo_, hi_;
  int nx_ = 1, ny_ = 1;
  double wx_ = 1, wy_ = 1;
  std::vector<int> offset_, entries_;  // triangles of grid bin b: entries_[offset_[b] .. offset_[b+1])
};

/// The winding number of the surface of the triangles [begin, end) (indices into x) about p as
/// the sum of their solid angles seen from p (van Oosterom & Strackee 1983) over 4 pi: the
/// reference SurfaceWinding is checked against, one arctangent per triangle. Near 1 inside a
/// closed outward surface, near 0 outside, and any value between on the surface itself.
double solid_angle_winding(const Vec3& p, const std::vector<Vec3>& x, const std::array<int, 3>* begin,
                           const std::array<int, 3>* end);

}  // namespace celldry
