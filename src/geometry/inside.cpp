#include "geometry/inside.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace celldry {
namespace {

/// Where the shadow point (px, py) lies against the edge u -> v in the xy plane: `area`, twice the
/// signed area of the shadow triangle (u, v, p), > 0 to the edge's left, and `sign`, its sign,
/// never 0 unless u and v have the same shadow. Both are computed with the edge's vertices in
/// index order (and turned for u -> v), so the two triangles on an edge see the same side. A point
/// on the edge's line is moved by (ε, ε²): to the left of an edge that runs down in y (or, if
/// level, to the right in x).
struct EdgeSide {
  int sign;
  double area;
};
EdgeSide side(const auto& u, const auto& v, double px, double py) {
  const bool reversed = v.index < u.index;
  const auto& a = reversed ? v : u;
  const auto& b = reversed ? u : v;
  const double o = (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
  int s = o > 0 ? 1 : o < 0 ? -1 : 0;
  if (s == 0) s = b.y != a.y ? (b.y < a.y ? 1 : -1) : (b.x > a.x ? 1 : b.x < a.x ? -1 : 0);
  return reversed ? EdgeSide{-s, -o} : EdgeSide{s, o};
}

}  // namespace

SurfaceWinding::SurfaceWinding(const std::vector<Vec3>& x, const std::array<int, 3>* begin,
                               const std::array<int, 3>* end) {
  lo_ = Vec3{1e300, 1e300, 1e300}, hi_ = Vec3{-1e300, -1e300, -1e300};
  tri_.reserve(static_cast<std::size_t>(end - begin));
  for (const std::array<int, 3>* it = begin; it != end; ++it) {
    const auto& t = *it;
    std::array<Corner, 3> c;
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = x[t[k]];
      c[k] = Corner{v.x, v.y, v.z, t[k]};
      lo_ = Vec3{std::min(lo_.x, v.x), std::min(lo_.y, v.y), std::min(lo_.z, v.z)};
      hi_ = Vec3{std::max(hi_.x, v.x), std::max(hi_.y, v.y), std::max(hi_.z, v.z)};
    }
    tri_.push_back(c);
  }
  if (tri_.empty()) return;
  // about four triangles' shadows per bin along a column through the surface
  const int n = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(tri_.size()) / 4.0)), 1, 256);
  nx_ = ny_ = n;
  wx_ = std::max(hi_.x - lo_.x, 1e-300) / n, wy_ = std::max(hi_.y - lo_.y, 1e-300) / n;
  std::vector<int> count(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
  const auto each_bin = [&](const std::array<Corner, 3>& c, auto&& f) {
    const int i0 = bin(std::min({c[0].x, c[1].x, c[2].x}), lo_.x, wx_, nx_);
    const int i1 = bin(std::max({c[0].x, c[1].x, c[2].x}), lo_.x, wx_, nx_);
    const int j0 = bin(std::min({c[0].y, c[1].y, c[2].y}), lo_.y, wy_, ny_);
    const int j1 = bin(std::max({c[0].y, c[1].y, c[2].y}), lo_.y, wy_, ny_);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) f(j * nx_ + i);
  };
  for (const auto& c : tri_) each_bin(c, [&](int b) { ++count[b + 1]; });
  for (std::size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
  offset_ = count;
  entries_.resize(static_cast<std::size_t>(offset_.back()));
  for (int k = 0; k < static_cast<int>(tri_.size()); ++k) each_bin(tri_[k], [&](int b) { entries_[count[b]++] = k; });
}

int SurfaceWinding::bin(double v, double origin, double width, int n) const {
  // monotone in v, so a triangle whose shadow holds a point is in that point's bin
  return std::clamp(static_cast<int>(std::floor((v - origin) / width)), 0, n - 1);
}

int SurfaceWinding::winding(const Vec3& p) const {
  if (tri_.empty() || !in_box(p)) return 0;
  const int b = bin(p.y, lo_.y, wy_, ny_) * nx_ + bin(p.x, lo_.x, wx_, nx_);
  int w = 0;
  for (int e = offset_[b]; e < offset_[b + 1]; ++e) {
    const auto& c = tri_[entries_[e]];
    const EdgeSide s0 = side(c[1], c[2], p.x, p.y), s1 = side(c[2], c[0], p.x, p.y), s2 = side(c[0], c[1], p.x, p.y);
    if (s0.sign == 0 || s0.sign != s1.sign || s1.sign != s2.sign) continue;  // outside this triangle's shadow
    // the ray's crossing lies above p: the barycentric mean of the corners' heights over p, the
    // edges' areas the weights of the corners opposite them
    const double above = s0.area * (c[0].z - p.z) + s1.area * (c[1].z - p.z) + s2.area * (c[2].z - p.z);
    const double total = s0.area + s1.area + s2.area;
    if (total == 0 || !(above / total > 0)) continue;
    // leaving through a triangle whose shadow turns counter-clockwise (outward normal up)
    w += s0.sign;
  }
  return w;
}

double solid_angle_winding(const Vec3& p, const std::vector<Vec3>& x, const std::array<int, 3>* begin,
                           const std::array<int, 3>* end) {
  double total = 0;
  for (const std::array<int, 3>* t = begin; t != end; ++t) {
    const Vec3 a = x[(*t)[0]] - p, b = x[(*t)[1]] - p, c = x[(*t)[2]] - p;
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double numerator = dot(a, cross(b, c));
    const double denominator = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * std::numbers::pi);
}

}  // namespace celldry
