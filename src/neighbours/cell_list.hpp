// Cell-linked list built by counting sort; neighbour candidates come from the 27 cells around a point.
// The order of candidates is deterministic (by cell, then by particle index), so sums over them do
// not depend on the number of threads.
#pragma once
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace celldry {

class CellList {
 public:
  /// Bins the points in cubic cells of edge >= cell_size.
  void build(std::span<const Vec3> x, double cell_size);

  /// Calls f(j, r_vec, r2) for every point j with |p - x_j| < radius (radius <= cell size),
  /// where r_vec = p - x_j; x must be the points it was built from (j indexes them).
  template <class F>
  void for_each_within(const Vec3& p, double radius, std::span<const Vec3> x, F&& f) const {
    const double r2max = radius * radius;
    int c[3];
    cell_of(p, c);
    for (int dz = -1; dz <= 1; ++dz) {
      int z = c[2] + dz;
      if (z < 0 || z >= n_[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        int y = c[1] + dy;
        if (y < 0 || y >= n_[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          int xx = c[0] + dx;
          if (xx < 0 || xx >= n_[0]) continue;
          int cell = (z * n_[1] + y) * n_[0] + xx;
          for (int k = start_[cell]; k < start_[cell + 1]; ++k) {
            int j = order_[k];
            Vec3 r = p - x[j];
            double r2 = norm2(r);
            if (r2 < r2max) f(j, r, r2);
          }
        }
      }
    }
  }

  double cell_size() const { return size_; }

 private:
  void cell_of(const Vec3& p, int c[3]) const;
  Vec3 origin_;
  double size_ = 0, inv_ = 0;
  int n_[3] = {0, 0, 0};
  std::vector<int> start_, order_, cell_index_;
};

}  // namespace celldry
