// The SPH smoothing kernel (physics/sph_kernel.hpp, sph_pair.inc): normalisation, lattice sums,
// gradient, and the branch-free (dW/dr)/r of the pair loop.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "physics/sph_fluid.hpp"

using celldry::law::CubicSpline;

TEST(Kernel, IntegratesToOneIn3D) {
  for (double h : {1e-6, 6.8e-6, 1.0}) {
    // 4 pi int_0^2h W r^2 dr by composite Simpson
    const int n = 20000;
    const double b = 2 * h, dr = b / n;
    double sum = 0;
    for (int i = 0; i <= n; ++i) {
      const double r = i * dr;
      const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
      sum += w * CubicSpline::W(r, h) * r * r;
    }
    EXPECT_NEAR(4 * std::numbers::pi * sum * dr / 3, 1.0, 1e-9) << "h = " << h;
  }
}

TEST(Kernel, PaperConstantWouldNotNormalise) {
  // The paper's printed 2/(3 pi h^3) gives 4/9 of the correct constant.
  EXPECT_NEAR((2.0 / (3.0 * std::numbers::pi)) / CubicSpline::alpha(1.0), 4.0 / 9.0, 1e-12);
}

TEST(Kernel, LatticeSumIsOneInTheBulk) {
  // Shepard sum sum_j V W_ij on a cubic lattice of spacing s, for h/s around the paper's 0.87.
  for (double hs : {0.87, 1.0, 1.3, 2.0}) {
    const double s = 1.0, h = hs * s;
    double sum = 0;
    for (int i = -5; i <= 5; ++i)
      for (int j = -5; j <= 5; ++j)
        for (int k = -5; k <= 5; ++k) sum += CubicSpline::W(std::sqrt(double(i * i + j * j + k * k)), h);
    EXPECT_NEAR(sum, 1.0, 0.01) << "h/s = " << hs;
  }
}

TEST(Kernel, DerivativeMatchesFiniteDifferenceAndVanishesAtSupport) {
  const double h = 2.0, e = 1e-6;
  for (double r = 0.05; r < 4.0; r += 0.173) {
    const double fd = (CubicSpline::W(r + e, h) - CubicSpline::W(r - e, h)) / (2 * e);
    EXPECT_NEAR(CubicSpline::dW(r, h), fd, 1e-8) << r;
  }
  EXPECT_EQ(CubicSpline::W(4.0, h), 0.0);
  EXPECT_EQ(CubicSpline::dW(4.0, h), 0.0);
  EXPECT_NEAR(CubicSpline::W(2.0 - 1e-12, h), CubicSpline::W(2.0 + 1e-12, h), 1e-9);  // continuous at s = 1
}

TEST(Kernel, GradientIsAntisymmetric) {
  const celldry::Vec3 xi{0.3, -0.2, 0.5}, xj{-0.4, 0.6, 0.1};
  const double h = 0.8;
  auto grad = [&](const celldry::Vec3& a, const celldry::Vec3& b) {
    const celldry::Vec3 r = a - b;
    const double d = norm(r);
    return r * (CubicSpline::dW(d, h) / d);
  };
  const celldry::Vec3 gij = grad(xi, xj), gji = grad(xj, xi);
  EXPECT_DOUBLE_EQ(gij.x, -gji.x);
  EXPECT_DOUBLE_EQ(gij.y, -gji.y);
  EXPECT_DOUBLE_EQ(gij.z, -gji.z);
}

TEST(Kernel, BranchFreeDerivativeOverREqualsDWOverR) {
  for (const double h : {6.8e-6, 1.3e-5}) {
    const auto d = celldry::law::SplineDerivative<double>::of(h);
    for (int k = 1; k <= 260; ++k) {
      const double r = 0.01 * k * h;
      const double expected = CubicSpline::dW(r, h) / r;
      EXPECT_NEAR(d.over_r(r * r), expected, 1e-12 * std::abs(CubicSpline::dW(h, h) / h)) << r / h;
      if (r >= 2 * h) {
        EXPECT_EQ(d.over_r(r * r), 0.0) << r / h;  // exactly zero outside the support
      }
    }
  }
}
