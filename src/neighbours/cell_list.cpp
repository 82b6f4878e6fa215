#include "neighbours/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"

namespace celldry {

void CellList::cell_of(const Vec3& p, int c[3]) const {
  const double q[3] = {(p.x - origin_.x) * inv_, (p.y - origin_.y) * inv_, (p.z - origin_.z) * inv_};
  for (int d = 0; d < 3; ++d) {
    int v = static_cast<int>(std::floor(q[d]));
    c[d] = std::clamp(v, -1, n_[d]);  // -1 / n are outside; neighbours of outside points are still found
  }
}

void CellList::build(std::span<const Vec3> x, double cell_size) {
  size_ = cell_size;
  inv_ = 1.0 / cell_size;
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (const auto& p : x) {
    if (!finite(p)) throw NumericalFailure("non_finite", "non-finite particle positions reached the neighbour search");
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  if (x.empty()) lo = hi = Vec3{};
  // a blown-up run spreads its particles over a box with more cells than memory can hold
  const double max_cells = std::max(1e7, 64.0 * static_cast<double>(x.size()));
  double cells = 1;
  for (int d = 0; d < 3; ++d) cells *= std::floor((hi[d] - lo[d]) * inv_) + 1;
  if (cells > max_cells)
    throw NumericalFailure("particles_escaped",
                           fmt::format("the particles spread over a box of {:.3g} x {:.3g} x {:.3g} m ({:.3g} cells of {:.3g} m): "
                                       "the simulation blew up",
                                       hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, cells, cell_size));
  origin_ = lo;
  for (int d = 0; d < 3; ++d) n_[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) * inv_)) + 1);
  const int ncell = n_[0] * n_[1] * n_[2];
  start_.assign(static_cast<std::size_t>(ncell) + 1, 0);
  cell_index_.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    int c[3];
    cell_of(x[i], c);
    int cell = (c[2] * n_[1] + c[1]) * n_[0] + c[0];
    cell_index_[i] = cell;
    ++start_[cell + 1];
  }
  for (int c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  order_.resize(x.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < x.size(); ++i) order_[fill[cell_index_[i]]++] = static_cast<int>(i);
}

}  // namespace celldry
