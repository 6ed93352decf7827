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

// Contact damping (method.md §6): its dissipation is the work of its force on the relative
// velocity, and it makes RK2 stable at the contact step it earns. A particle oscillates
// between two fixed ones it is pressed against (stretches fixed), stepped by Heun's RK2 at
// dt = C contact_oscillation_time(omega, zeta), omega^2 = 2k/m its frequency. Undamped
// (zeta = 0: only the pair viscosity c0) at the damped contact's step, the energy grows.
double contact_oscillation_energy_ratio(double zeta, double step_zeta, double C, int steps) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  coef.contact_damping = zeta;
  Particle p = pressed_pair(0.0).first;
  const double gap = touching_contact_factor() * 2 * p.F * p.h0 * 0.99;  // pressed by 1 %
  const Eigen::Vector3d wall_lo(-gap, 0, 0), wall_hi(gap, 0, 0), rest = Eigen::Vector3d::Zero();
  const double m = p.rho * 4.0 / 3.0 * pi * std::pow(p.F * p.h0, 3);
  PairSide side = side_of(p, coef), wall = side;
  side.mass = m;
  wall.mass = 1e30 * m;
  const double k = pair_stiffness(side.modulus.a, wall.modulus.a, coef).k;
  const double omega = std::sqrt(2 * k / m);
  const double dt = C * contact_oscillation_time(omega, step_zeta);
  auto accel = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& v) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& w : {wall_lo, wall_hi}) {
      PairResult r;
      if (pair_interaction(c, w, v, rest, side, wall, coef, r)) f += r.force_i;
    }
    return Eigen::Vector3d(f / m);
  };
  auto energy = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& v) {
    double e = 0.5 * m * v.squaredNorm();
    for (const Eigen::Vector3d& w : {wall_lo, wall_hi}) {
      PairResult r;
      if (pair_interaction(c, w, v, rest, side, wall, coef, r)) e += r.contact_energy;
    }
    return e;
  };
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), v(0.2 * 0.01 * gap * omega, 0, 0);  // stays pressed
  const double E_rest = energy(c, Eigen::Vector3d::Zero()), E0 = energy(c, v) - E_rest;  // the oscillation's
  for (int n = 0; n < steps; ++n) {
    const Eigen::Vector3d a1 = accel(c, v);
    const Eigen::Vector3d c1 = c + dt * v, v1 = v + dt * a1;
    const Eigen::Vector3d a2 = accel(c1, v1);
    c += 0.5 * dt * (v + v1);
    v += 0.5 * dt * (a1 + a2);
  }
  return (energy(c, v) - E_rest) / E0;
}

TEST(PairInteraction, ContactDampingDissipatesAndStabilizesRK2AtItsStep) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  coef.contact_damping = 0.05;
  auto [a, b] = pressed_pair(0.02);
  PairSide sa = side_of(a, coef), sb = side_of(b, coef);
  sa.mass = 3e-5, sb.mass = 7e-5;
  PairResult r, undamped;
  ASSERT_TRUE(pair_interaction(a.c, b.c, a.v, b.v, sa, sb, coef, r));
  PairCoefficients off = coef;
  off.contact_damping = 0;
  ASSERT_TRUE(pair_interaction(a.c, b.c, a.v, b.v, sa, sb, off, undamped));
  const Eigen::Vector3d damping = r.force_i - undamped.force_i;
  const double k = pair_stiffness(sa.modulus.a, sb.modulus.a, coef).k;
  const double w = (a.v - b.v).dot((a.c - b.c).normalized());
  EXPECT_NEAR(damping.norm(), 2 * 0.05 * std::sqrt(k * 3e-5 * 7e-5 / 1e-4) * std::abs(w), 1e-12 * damping.norm());
  EXPECT_NEAR(r.dissipation - undamped.dissipation, -damping.dot(a.v - b.v), 1e-12 * r.dissipation);
  EXPECT_GT(r.dissipation - undamped.dissipation, 0);
  // Continuous where the contact begins: over the first contact_damping_onset of the reach
  // the damping grows linearly from zero.
  auto damping_at = [&](double pressed) {
    Particle p = a;
    const double reach = touching_contact_factor() * (a.F * a.h0 + b.F * b.h0);
    p.c = b.c + reach * (1 - pressed) * (a.c - b.c).normalized();
    PairResult on, off_r;
    pair_interaction(p.c, b.c, p.v, b.v, sa, sb, coef, on);
    pair_interaction(p.c, b.c, p.v, b.v, sa, sb, off, off_r);
    return (on.force_i - off_r.force_i).norm();
  };
  const double full = damping_at(0.02), onset = coef.contact_damping_onset;
  EXPECT_NEAR(damping_at(0.25 * onset) / full, 0.25, 1e-6);
  EXPECT_NEAR(damping_at(0.75 * onset) / full, 0.75, 1e-6);
  EXPECT_LT(damping_at(1e-9 * onset), 1e-8 * full);
  // The step rule: 1/(2 omega) undamped, 1/omega from zeta = 0.05, continuous between.
  EXPECT_DOUBLE_EQ(contact_oscillation_time(2.0, 0.0), 0.25);
  EXPECT_DOUBLE_EQ(contact_oscillation_time(2.0, 0.05), 0.5);
  EXPECT_DOUBLE_EQ(contact_oscillation_time(2.0, 0.2), 0.5);
  EXPECT_NEAR(contact_oscillation_time(2.0, 0.05 / 8 * 1.000001), 0.25, 1e-6);
  // RK2 at the default C = 0.3 and up to 0.6: the damped contact loses energy; undamped at the
  // same step it gains; undamped at its own step (1/(2 omega)) it holds within the pair
  // viscosity's margin.
  for (double C : {0.3, 0.6}) EXPECT_LT(contact_oscillation_energy_ratio(0.05, 0.05, C, 2000), 0.5) << C;
  EXPECT_LT(contact_oscillation_energy_ratio(0.015, 0.015, 0.3, 2000), 0.5);  // the default
  EXPECT_GT(contact_oscillation_energy_ratio(0.0, 0.05, 0.3, 2000), 1.0);
  EXPECT_LT(contact_oscillation_energy_ratio(0.0, 0.0, 0.3, 2000), 1.0);
}


// Tangential contact damping (method.md §6): between two bodies it opposes the tangential
// relative velocity at 2 zeta_t sqrt(k m_i m_j / (m_i + m_j)), never more than the Coulomb cap
// mu k delta; it leaves the normal motion alone, dissipates exactly the work of its force, and
// acts only in contact and only across bodies.
TEST(PairInteraction, TangentialContactDampingOpposesSlipUpToTheFrictionCap) {
  PairCoefficients coef;
  coef.contact_xi = touching_contact_factor();
  coef.contact_tangential_damping = 1.0;
  coef.contact_friction = 0.1;
  PairCoefficients off = coef;
  off.contact_tangential_damping = 0;
  auto [a, b] = pressed_pair(0.02);
  PairSide sa = side_of(a, coef), sb = side_of(b, coef);
  sa.mass = 3e-5, sb.mass = 7e-5;
  sa.body = 0, sb.body = 1;  // an interface pair
  const Eigen::Vector3d e = (a.c - b.c).normalized();
  const Eigen::Vector3d t = e.unitOrthogonal();
  const double k = pair_stiffness(sa.modulus.a, sb.modulus.a, coef).k;
  const double delta = touching_contact_factor() * (a.F * a.h0 + b.F * b.h0) - (a.c - b.c).norm();
  const double nu = 2 * std::sqrt(k * 3e-5 * 7e-5 / 1e-4);
  auto damping = [&](const Eigen::Vector3d& va, const Eigen::Vector3d& ca, PairResult& on) {
    PairResult undamped;
    pair_interaction(ca, b.c, va, b.v, sa, sb, coef, on);
    pair_interaction(ca, b.c, va, b.v, sa, sb, off, undamped);
    on.dissipation -= undamped.dissipation;
    return Eigen::Vector3d(on.force_i - undamped.force_i);
  };
  // Slow slip: viscous, opposing the slip, dissipating its work.
  const double slow = 1e-3 * 0.1 * k * delta / nu;  // well under the cap
  PairResult r;
  Eigen::Vector3d f = damping(b.v + slow * t + 0.3 * e, a.c, r);
  EXPECT_NEAR(f.dot(t), -nu * slow, 1e-9 * nu * slow);
  EXPECT_NEAR(f.dot(e), 0, 1e-12 * r.force_i.norm());  // the normal velocity 0.3 e is not its business
  EXPECT_NEAR(r.dissipation, nu * slow * slow, 1e-9 * nu * slow * slow);
  // Fast slip: the force is the Coulomb cap, still opposing the slip, still all dissipated.
  const double fast = 100 * 0.1 * k * delta / nu;
  f = damping(b.v + fast * t, a.c, r);
  EXPECT_NEAR(f.norm(), 0.1 * k * delta, 1e-9 * k * delta);
  EXPECT_NEAR(f.normalized().dot(t), -1, 1e-12);
  EXPECT_NEAR(r.dissipation, -f.dot(fast * t), 1e-9 * r.dissipation);
  // Normal motion alone, or a pair apart, feels none of it.
  f = damping(b.v + 0.3 * e, a.c, r);
  EXPECT_LT(f.norm(), 1e-12 * r.force_i.norm());
  const Eigen::Vector3d apart = b.c + 1.01 * touching_contact_factor() * (a.F * a.h0 + b.F * b.h0) * e;
  EXPECT_EQ(damping(b.v + slow * t, apart, r).norm(), 0.0);
  // Within one body it does not act.
  sb.body = 0;
  EXPECT_EQ(damping(b.v + fast * t, a.c, r).norm(), 0.0);
}

}  // namespace
}  // namespace kessler
