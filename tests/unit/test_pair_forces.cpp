// Pair interactions (method.md §3 contact, §6 viscosity and conduction): contact forces are
// exact gradients of the contact energy, dissipation is non-negative and frame-independent,
// conduction conserves energy pairwise.
#include <gtest/gtest.h>

#include <cmath>
#include <Eigen/Geometry>
#include <random>

#include "kessler/pair_forces.hpp"
#include "kessler/scene_geometry.hpp"

namespace kessler {
namespace {

struct Particle {
  Eigen::Vector3d c, v;
  double F, h0, K0, exponent, rho, cs, cv, theta;
};

PairSide side_of(const Particle& p, const PairCoefficients& coef) {
  const double h = p.F * p.h0, area = pi * h * h;
  return PairSide{h, p.h0, p.rho * p.cs * area, p.rho * p.cs * p.cv * area, p.theta,
                  contact_modulus(p.K0, p.exponent, p.h0, p.F, coef.stiffening)};
}

double contact_energy(const Particle& a, const Particle& b, const PairCoefficients& coef) {
  PairResult r;
  if (!pair_interaction(a.c, b.c, a.v, b.v, side_of(a, coef), side_of(b, coef), coef, r)) return 0;
  return r.contact_energy;
}

// Two unequal particles pressed together (different bodies, materials, resolutions).
std::pair<Particle, Particle> pressed_pair(double overlap) {
  Particle a{{0.01, -0.02, 0.03}, {0.3, 0.1, -0.2}, 1.02, 0.015, 0.74, 4.6, 2.7, 0.52, 8.8e-6, 500};
  Particle b{{0, 0, 0}, {-0.1, 0.05, 0.1}, 0.97, 0.022, 1.4, 5.0, 8.9, 0.39, 3.8e-6, 900};
  const double xi = touching_contact_factor();
  const double reach = xi * (a.F * a.h0 + b.F * b.h0);
  a.c = b.c + (reach * (1 - overlap)) * a.c.normalized();
  return {a, b};
}

class ContactGradient : public ::testing::TestWithParam<std::tuple<bool, bool>> {};

TEST_P(ContactGradient, ForcesAreMinusTheGradientOfTheContactEnergy) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  coef.series = std::get<0>(GetParam());
  coef.stiffening = std::get<1>(GetParam());
  auto [a, b] = pressed_pair(0.05);
  PairResult r;
  ASSERT_TRUE(pair_interaction(a.c, b.c, a.v, b.v, side_of(a, coef), side_of(b, coef), coef, r));
  ASSERT_GT(r.contact_energy, 0);
  const double e = 1e-7;
  for (int d = 0; d < 3; ++d) {
    Particle ap = a, am = a;
    ap.c[d] += e * a.h0;
    am.c[d] -= e * a.h0;
    const double fd = -(contact_energy(ap, b, coef) - contact_energy(am, b, coef)) / (2 * e * a.h0);
    // Only the contact part of force_i is conservative: remove the viscous part.
    PairCoefficients elastic = coef;
    elastic.viscosity = 0;
    PairResult re;
    pair_interaction(a.c, b.c, a.v, b.v, side_of(a, elastic), side_of(b, elastic), elastic, re);
    EXPECT_NEAR(re.force_i[d], fd, 1e-6 * re.force_i.norm()) << "axis " << d;
  }
  for (int which = 0; which < 2; ++which) {
    Particle p1 = a, p2 = b, m1 = a, m2 = b;
    Particle& pp = which ? p2 : p1;
    Particle& mm = which ? m2 : m1;
    pp.F += e;
    mm.F -= e;
    const double fd = -(contact_energy(p1, p2, coef) - contact_energy(m1, m2, coef)) / (2 * e);
    const double analytic = which ? r.stretch_force_j : r.stretch_force_i;
    EXPECT_NEAR(analytic, fd, 1e-6 * std::abs(analytic)) << "stretch of particle " << which;
  }
}

INSTANTIATE_TEST_SUITE_P(SeriesParallelStiffening, ContactGradient,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool()));

TEST(PairInteraction, NoContactForceWhenJustTouchingOrApart) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  auto [a, b] = pressed_pair(-0.01);  // 1 % apart
  PairResult r;
  ASSERT_TRUE(pair_interaction(a.c, b.c, a.v, b.v, side_of(a, coef), side_of(b, coef), coef, r));
  EXPECT_EQ(r.contact_energy, 0);
  EXPECT_EQ(r.stretch_force_i, 0);
  EXPECT_GT(r.viscosity, 0);  // still within h_i + h_j: viscosity and conduction act
}

TEST(PairInteraction, ViscousDissipationIsNonNegativeAndFrameIndependent) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto [a, b] = pressed_pair(0.02);
  for (int trial = 0; trial < 50; ++trial) {
    a.v = Eigen::Vector3d(u(gen), u(gen), u(gen));
    b.v = Eigen::Vector3d(u(gen), u(gen), u(gen));
    PairResult r;
    ASSERT_TRUE(pair_interaction(a.c, b.c, a.v, b.v, side_of(a, coef), side_of(b, coef), coef, r));
    EXPECT_GE(r.dissipation, 0);
    // The dissipation is the work of the viscous force on the relative velocity.
    PairCoefficients elastic = coef;
    elastic.viscosity = 0;
    PairResult re;
    pair_interaction(a.c, b.c, a.v, b.v, side_of(a, elastic), side_of(b, elastic), elastic, re);
    const Eigen::Vector3d viscous = r.force_i - re.force_i;
    EXPECT_NEAR(-viscous.dot(a.v - b.v), r.dissipation, 1e-12 * (1 + r.dissipation));
    // Another frame: uniform velocity added, then a rotation of everything.
    const Eigen::Vector3d V(u(gen), u(gen), u(gen));
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(u(gen) * pi, Eigen::Vector3d(u(gen), u(gen), u(gen)).normalized()).toRotationMatrix();
    PairResult rf;
    ASSERT_TRUE(pair_interaction(R * a.c, R * b.c, R * (a.v + V), R * (b.v + V), side_of(a, coef), side_of(b, coef),
                                 coef, rf));
    EXPECT_NEAR(rf.dissipation, r.dissipation, 1e-12 * (1 + r.dissipation));
    EXPECT_LT((rf.force_i - R * r.force_i).norm(), 1e-12 * (1 + r.force_i.norm()));
  }
}

TEST(PairInteraction, ConductionConservesEnergyAndFlowsFromHotToCold) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  auto [a, b] = pressed_pair(0.02);
  PairResult ij, ji;
  ASSERT_TRUE(pair_interaction(a.c, b.c, a.v, b.v, side_of(a, coef), side_of(b, coef), coef, ij));
  ASSERT_TRUE(pair_interaction(b.c, a.c, b.v, a.v, side_of(b, coef), side_of(a, coef), coef, ji));
  EXPECT_DOUBLE_EQ(ij.heat_to_i, -ji.heat_to_i);
  EXPECT_GT(ij.heat_to_i, 0);  // b (900 K) heats a (500 K)
  // Entropy production q (1/theta_i - 1/theta_j) >= 0.
  EXPECT_GT(ij.heat_to_i * (1 / a.theta - 1 / b.theta), 0);
  // Newton's third law for the whole pair force.
  EXPECT_LT((ij.force_i + ji.force_i).norm(), 1e-14 * ij.force_i.norm());
}

// A light gas particle against a solid one: the pair's viscosity and conductance are bounded by
// twice the gas side's own, so the gas particle relaxes its normal relative velocity and its
// temperature at most at 2 c0 (resp. 2 c2) times its own rate 3 cs/(4 h) -- below its acoustic
// rate, which the step resolves. With the plain mean (half the solid's) the rates were ~1e5 times
// larger. Like particles keep the plain mean.
TEST(PairInteraction, GasAgainstSolidExchangesAtTheGasRate) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  auto [gas, solid] = pressed_pair(0.02);
  gas.rho = 0.01, gas.cs = 0.035, gas.cv = 7.2e-6;
  PairResult r;
  ASSERT_TRUE(pair_interaction(gas.c, solid.c, gas.v, solid.v, side_of(gas, coef), side_of(solid, coef), coef, r));
  const double h = gas.F * gas.h0, m_gas = gas.rho * 4.0 / 3.0 * pi * h * h * h;
  const double own_rate = 0.75 * gas.cs / h;  // rho cs pi h^2 / m
  EXPECT_LE(r.viscosity / m_gas, 2 * coef.viscosity * own_rate * (1 + 1e-12));
  EXPECT_LT(r.viscosity / m_gas, gas.cs / h);
  const double dtheta = solid.theta - gas.theta;
  const double conductance = r.heat_to_i / dtheta;
  EXPECT_LE(conductance / (m_gas * gas.cv), 2 * coef.conduction * own_rate * (1 + 1e-12));
  EXPECT_LT(conductance / (m_gas * gas.cv), gas.cs / h);
  // The bound is symmetric and leaves like particles at the plain mean.
  EXPECT_DOUBLE_EQ(pair_coefficient_mean(1.0, 40.0), pair_coefficient_mean(40.0, 1.0));
  EXPECT_DOUBLE_EQ(pair_coefficient_mean(1.0, 40.0), 2.0);
  EXPECT_DOUBLE_EQ(pair_coefficient_mean(1.0, 2.5), 1.75);
}

}  // namespace
}  // namespace kessler
