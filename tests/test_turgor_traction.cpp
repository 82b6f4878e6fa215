// The turgor traction (physics/turgor_traction.hpp): P A / 3 per corner, no net force on a closed
// surface, and P pi R^2 on a hemisphere's rim.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/initial.hpp"
#include "physics/turgor_traction.hpp"

using namespace celldry;

TEST(TurgorTraction, EachCornerCarriesAThirdOfTheTriangle) {
  const law::TurgorTraction t{3e5};
  const Vec3 area{0, 0, 2e-12};
  EXPECT_DOUBLE_EQ(t.corner_force(area).z, 3e5 / 3.0 * 2e-12);
}

TEST(TurgorTraction, NoNetForceOnAClosedSurfaceAndPPiR2AcrossAPlane) {
  const double R = 75e-6, P = 2e5;
  auto x = sphere_points(600, 3);
  for (auto& p : x) p = p * R;
  const auto tris = convex_hull_triangles(x);
  const law::TurgorTraction t{P};
  Vec3 total{};
  double upper_z = 0;  // the load on the corners above z = 0: P times the mesh's projected area
  double projected = 0;
  for (const auto& tri : tris) {
    const Vec3 area = cross(x[tri[1]] - x[tri[0]], x[tri[2]] - x[tri[0]]) * 0.5;
    const Vec3 f = t.corner_force(area);
    for (int v : tri) {
      total += f;
      if (x[v].z > 0) upper_z += f.z;
    }
    if (area.z > 0) projected += area.z;
  }
  EXPECT_LT(norm(total), 1e-12 * P * R * R);
  // the upper half pushes up with about P pi R^2 (the rim triangles are shared: a few percent)
  EXPECT_NEAR(upper_z / (P * std::numbers::pi * R * R), 1.0, 0.05);
  EXPECT_NEAR(projected / (std::numbers::pi * R * R), 1.0, 0.02);
}
