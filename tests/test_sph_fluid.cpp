// The SPH fluid (physics/sph_fluid.hpp, sph_pair.inc): the Tait equation of state's closed-form
// values, and the pair formula: Newton's third law, its closed-form value at a chosen pair, and
// the same bits for a batch of pairs as for one pair at a time.
#include <gtest/gtest.h>

#include <cmath>

#include "core/simd.hpp"
#include "physics/sph_fluid.hpp"

using namespace celldry;

TEST(TaitEos, ClosedFormValues) {
  const law::TaitEos eos{1000, 20e6, 7};
  EXPECT_EQ(eos.pressure(1000, 2e5), 2e5);  // P = P_T at rho0
  EXPECT_NEAR(eos.pressure(1010, 2e5), 2e5 + 20e6 * (std::pow(1.01, 7) - 1), 1e-6);
  EXPECT_NEAR(eos.sound_speed(), std::sqrt(7 * 20e6 / 1000.0), 1e-12);
  // dP/drho at rho0 = n K / rho0, and by central differences elsewhere
  EXPECT_NEAR(eos.derivative(0.0, 1000), 7 * 20e6 / 1000, 1e-9);
  const double rho = 1007, h = 1e-3;
  const double fd = (eos.pressure(rho + h, 0) - eos.pressure(rho - h, 0)) / (2 * h);
  EXPECT_NEAR(eos.derivative(eos.pressure(rho, 0), rho), fd, 1e-6 * fd);
  const law::TaitEos other{1000, 20e6, 5.5};  // a non-integer exponent goes through pow
  EXPECT_NEAR(other.pressure(990, 0), 20e6 * (std::pow(0.99, 5.5) - 1), 1e-6);
}

namespace {
struct Pair {
  Vec3 xi, xj, vi, vj;
  double rho_i, rho_j, P_i, P_j, mu, h;
};
law::SphPairRates<double> rates(const Pair& p, bool swapped) {
  const Vec3 d = swapped ? p.xj - p.xi : p.xi - p.xj, v = swapped ? p.vj - p.vi : p.vi - p.vj;
  const double ri = swapped ? p.rho_j : p.rho_i, rj = swapped ? p.rho_i : p.rho_j;
  const double Pi = swapped ? p.P_j : p.P_i, Pj = swapped ? p.P_i : p.P_j;
  const auto dW = law::SplineDerivative<double>::of(p.h);
  return law::sph_pair(d.x, d.y, d.z, v.x, v.y, v.z, dW.over_r(norm2(d)), 2 * p.mu / ri, 1.0 / rj, Pi / (ri * ri),
                       Pj / (rj * rj));
}
const Pair kPair{{1e-6, 2e-6, -1e-6}, {4e-6, -1e-6, 2e-6}, {0.01, 0, -0.02}, {-0.01, 0.03, 0}, 1001, 998, 3e3, -2e3, 0.1, 6.8e-6};
}  // namespace

TEST(SphPair, ObeysNewtonsThirdLaw) {
  // C_ji = -C_ij (the pair's accelerations m_j C and -m_i C conserve momentum), S_ji = S_ij
  const auto ij = rates(kPair, false), ji = rates(kPair, true);
  EXPECT_NEAR(ji.cx, -ij.cx, 1e-12 * std::abs(ij.cx));
  EXPECT_NEAR(ji.cy, -ij.cy, 1e-12 * std::abs(ij.cy));
  EXPECT_NEAR(ji.cz, -ij.cz, 1e-12 * std::abs(ij.cz));
  EXPECT_NEAR(ji.s, ij.s, 1e-12 * std::abs(ij.s));
}

TEST(SphPair, ClosedFormValue) {
  // C = -gradW (P_i/rho_i^2 + P_j/rho_j^2) + v_ij 2 mu F/(rho_i rho_j), gradW = r_ij dW/dr / r
  const Pair& p = kPair;
  const Vec3 d = p.xi - p.xj, v = p.vi - p.vj;
  const double r = norm(d), F = law::CubicSpline::dW(r, p.h) / r;
  const Vec3 gradW = d * F;
  const Vec3 C = gradW * -(p.P_i / (p.rho_i * p.rho_i) + p.P_j / (p.rho_j * p.rho_j)) + v * (2 * p.mu * F / (p.rho_i * p.rho_j));
  const auto got = rates(p, false);
  EXPECT_NEAR(got.cx, C.x, 1e-10 * norm(C));
  EXPECT_NEAR(got.cy, C.y, 1e-10 * norm(C));
  EXPECT_NEAR(got.cz, C.z, 1e-10 * norm(C));
  EXPECT_NEAR(got.s, dot(v, gradW), 1e-10 * std::abs(dot(v, gradW)));
}

TEST(SphPair, ABatchComputesTheBitsOfOnePairAtATime) {
  using B = simd::Batch<double, 8>;
  B dx, dy, dz, vx, vy, vz, F, visc, irj, pi, pj;
  double want[8][4];
  for (int l = 0; l < 8; ++l) {
    Pair p = kPair;
    p.xj.x += 0.3e-6 * l, p.vj.y -= 0.002 * l, p.P_j += 100.0 * l;
    const Vec3 d = p.xi - p.xj, v = p.vi - p.vj;
    const auto dW = law::SplineDerivative<double>::of(p.h);
    dx.v[l] = d.x, dy.v[l] = d.y, dz.v[l] = d.z, vx.v[l] = v.x, vy.v[l] = v.y, vz.v[l] = v.z;
    F.v[l] = dW.over_r(norm2(d)), visc.v[l] = 2 * p.mu / p.rho_i, irj.v[l] = 1 / p.rho_j;
    pi.v[l] = p.P_i / (p.rho_i * p.rho_i), pj.v[l] = p.P_j / (p.rho_j * p.rho_j);
    const auto one = law::sph_pair(dx.v[l], dy.v[l], dz.v[l], vx.v[l], vy.v[l], vz.v[l], F.v[l], visc.v[l], irj.v[l],
                                   pi.v[l], pj.v[l]);
    want[l][0] = one.cx, want[l][1] = one.cy, want[l][2] = one.cz, want[l][3] = one.s;
  }
  const auto all = law::sph_pair(dx, dy, dz, vx, vy, vz, F, visc, irj, pi, pj);
  for (int l = 0; l < 8; ++l) {
    EXPECT_EQ(all.cx.v[l], want[l][0]) << l;
    EXPECT_EQ(all.cy.v[l], want[l][1]) << l;
    EXPECT_EQ(all.cz.v[l], want[l][2]) << l;
    EXPECT_EQ(all.s.v[l], want[l][3]) << l;
  }
}
