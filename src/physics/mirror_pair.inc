// The wall mirror's pair formulas over a batch type B (core/simd.hpp): the cubic spline and its
// derivative (law::CubicSplineAt), a point's image across a fluid particle's mirror
// (law::WallPlane::mirror) and the pressure force of an image (law::MirrorPressure), lane by lane
// with the scalar code's operations in its order, so that every lane has the scalar code's bits.
// Both branches of each scalar `if` are computed and the lane's one selected; a division whose
// lane is not selected divides by 1 instead, so that no lane forms a 0/0 or a division by zero.
// Included inside each force-kernel copy's namespace and target by physics/forces.cpp (the
// summed density and the image forces, force_kernels.inc), and once with generic batches by the
// tests (test_wall_images.cpp), which compare every lane with the scalar laws. No include guard,
// no headers: the includer provides core/simd.hpp and sph_pair.inc's splat.

/// A fluid particle's mirror as the batch kernels read it, one 64-byte record per particle
/// (Workspace::mirror_record, filled from its law::WallPlane): the mirror's origin (the plane's
/// point, or the sphere's centre), its unit outward normal, the sphere's radius (0 for a plane) and
/// its kind: 0 none, 1 plane, 2 convex sphere (curvature > 0), 3 concave sphere.
enum MirrorField { kOx, kOy, kOz, kNx, kNy, kNz, kRadius, kKind };

/// law::CubicSplineAt::W(r) at each lane's h and alpha.
template <class B>
CELLDRY_INLINE B spline_W(B r, B h, B alpha) {
  using simd::select;
  const B zero = splat<B>(0.0), one = splat<B>(1.0), two = splat<B>(2.0);
  const B s = r / h;
  const B inner = alpha * (splat<B>(2.0 / 3.0) - s * s + splat<B>(0.5) * s * s * s);
  const B t = two - s;
  const B outer = alpha * t * t * t / splat<B>(6.0);
  return select(s < one, inner, select(s < two, outer, zero));
}

/// law::CubicSplineAt::dW(r) at each lane's h and alpha/h.
template <class B>
CELLDRY_INLINE B spline_dW(B r, B h, B alpha_over_h) {
  using simd::select;
  const B zero = splat<B>(0.0), one = splat<B>(1.0), two = splat<B>(2.0);
  const B s = r / h;
  const B inner = alpha_over_h * (splat<B>(-2.0) * s + splat<B>(1.5) * s * s);
  const B t = two - s;
  const B outer = -alpha_over_h * splat<B>(0.5) * t * t;
  return select(s < one, inner, select(s < two, outer, zero));
}

/// A point's image across a mirror and its mass factor (law::Image).
template <class B>
struct BatchImage {
  B x, y, z, weight;
};

/// law::WallPlane::mirror of point (px, py, pz) across the mirror in fields `mr` (MirrorField),
/// each lane its own. A lane without a mirror (kind 0) gets a value no one reads.
template <class B>
CELLDRY_INLINE BatchImage<B> mirror_image(const B mr[8], B px, B py, B pz) {
  using simd::max, simd::select, simd::sqrt;
  const B zero = splat<B>(0.0), one = splat<B>(1.0), two = splat<B>(2.0);
  const B &ox = mr[kOx], &oy = mr[kOy], &oz = mr[kOz], &nx = mr[kNx], &ny = mr[kNy], &nz = mr[kNz];
  const B &radius = mr[kRadius], &kind = mr[kKind];
  // a plane: x + n (2 max(0, (o - x) . n))
  const B twice_depth = two * max((ox - px) * nx + (oy - py) * ny + (oz - pz) * nz, zero);
  const B fx = px + nx * twice_depth, fy = py + ny * twice_depth, fz = pz + nz * twice_depth;
  // a sphere of centre o: u = x - o at r = |u| inside it goes to o + u (2R - r)/r, its mass
  // factor ((2R - r)/r)^2; a point on or past the sphere, or at its centre, is its own image
  const B ux = px - ox, uy = py - oy, uz = pz - oz;
  const B r = sqrt(ux * ux + uy * uy + uz * uz);
  const auto curved = splat<B>(1.5) < kind, concave = splat<B>(2.5) < kind;
  const auto inside = (andnot(concave, curved) & (r < radius)) | (concave & (radius < r));
  const auto moved = inside & (zero < r);
  const B r_or_one = select(moved, r, one);
  const B ratio = (two * radius - r_or_one) / r_or_one;
  const B sx = select(moved, ox + ux * ratio, px), sy = select(moved, oy + uy * ratio, py),
          sz = select(moved, oz + uz * ratio, pz);
  return {select(curved, sx, fx), select(curved, sy, fy), select(curved, sz, fz),
          select(moved, ratio * ratio, one)};
}

/// Whether each lane's mirror exists (kind > 0).
template <class B>
CELLDRY_INLINE auto has_mirror(const B mr[8]) {
  return splat<B>(0.5) < mr[kKind];
}

/// law::MirrorPressure::force on a particle at (xi, yi, zi) of mass mi, P/rho^2 = ai, from an
/// image `im` of a particle of mass mj and aj (the image's mass mj times its factor): zero beyond
/// 2h and for an image on the particle.
template <class B>
CELLDRY_INLINE void image_pressure_force(B mi, B mj, B ai, B aj, B xi, B yi, B zi, const BatchImage<B>& im, B h,
                                         B alpha_over_h, B out[3]) {
  using simd::select, simd::sqrt;
  const B zero = splat<B>(0.0), one = splat<B>(1.0);
  const B dx = xi - im.x, dy = yi - im.y, dz = zi - im.z;
  const B r = sqrt(dx * dx + dy * dy + dz * dz);
  const auto acts = (zero < r) & (r < splat<B>(2.0) * h);
  const B r_or_one = select(acts, r, one);
  const B c = -mi * (mj * im.weight) * (ai + aj) * spline_dW(r_or_one, h, alpha_over_h) / r_or_one;
  out[0] = select(acts, dx * c, zero);
  out[1] = select(acts, dy * c, zero);
  out[2] = select(acts, dz * c, zero);
}
