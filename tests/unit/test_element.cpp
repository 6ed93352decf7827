// Element kinematics and stored energy (method.md §2, §3): forces are the exact gradients of the
// deviatoric and tension energies, the energy is objective, homogeneous deformations are
// reproduced exactly (patch test), full quadrature controls the hourglass modes that the
// centroid rule lets through, and the sub-element volumes tile the hexahedron.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>
#include <tuple>

#include "kessler/element.hpp"

namespace kessler {
namespace {

using Nodes = std::array<Eigen::Vector3d, 9>;
using Scalars = std::array<double, 9>;

constexpr double edge = 0.1;  // a, cm

Scalars filled(double v) {
  Scalars s;
  s.fill(v);
  return s;
}

// Ebar = 1/2 (J^(-2/3) A^T A - I), written independently of the module.
Eigen::Matrix3d isochoric_strain(const Eigen::Matrix3d& A) {
  const double J = A.determinant();
  return 0.5 * (std::pow(J, -2.0 / 3.0) * A.transpose() * A - Eigen::Matrix3d::Identity());
}

Nodes map(const Nodes& X, const Eigen::Matrix3d& A, const Eigen::Vector3d& b) {
  Nodes x;
  for (int n = 0; n < 9; ++n) x[n] = A * X[n] + b;
  return x;
}

struct Case {
  ElementReference ref;
  Nodes x;
  Scalars stretch, mass;
  ElementInternal internal;
  double mu = 0.27, K = 0.76;  // Mbar, aluminium-like
};

double total_energy(const Case& c, Quadrature q) {
  const ElementResult r = element_response(c.ref, c.x, c.stretch, c.mass, c.internal, c.mu, c.K, q);
  return r.deviatoric_energy + r.volumetric_energy;
}

// A strained, opened element: a uniform stretch of ~6 % in volume plus shear, the body centre
// a little off the centre, particle stretches near 1 (so the tension term acts), unequal
// masses, plastic strain and both damages non-zero. distorted: random reference and current
// perturbations of ~10 % of a.
Case strained_case(bool distorted, unsigned seed = 3) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Nodes X = cube_element_positions(Eigen::Vector3d(1.3, -0.4, 2.1), edge);
  if (distorted)
    for (auto& p : X) p += 0.1 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
  Case c;
  c.ref = make_element_reference(X);
  Eigen::Matrix3d A;
  A << 1.03, 0.02, -0.01, 0.015, 1.01, 0.025, -0.02, 0.01, 1.025;
  c.x = map(X, A, Eigen::Vector3d(0.2, 0.1, -0.3));
  c.x[8] += Eigen::Vector3d(0.02, -0.01, 0.015) * edge;
  if (distorted)
    for (auto& p : c.x) p += 0.1 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
  for (int k = 0; k < 9; ++k) {
    c.stretch[k] = 1 + 0.004 * u(gen);
    c.mass[k] = 1e-3 * (1 + 0.2 * u(gen));
  }
  c.internal.plastic_strain << 0.004, 0.001, -0.002, 0.001, -0.003, 0.0015, -0.002, 0.0015, -0.001;
  c.internal.d = 0.2;
  c.internal.D = 0.3;
  return c;
}

class ElementGradient : public ::testing::TestWithParam<std::tuple<Quadrature, bool>> {};

TEST_P(ElementGradient, ForcesAreMinusTheGradientOfTheEnergy) {
  const Quadrature q = std::get<0>(GetParam());
  Case c = strained_case(std::get<1>(GetParam()));
  const ElementResult r = element_response(c.ref, c.x, c.stretch, c.mass, c.internal, c.mu, c.K, q);
  ASSERT_GT(r.deviatoric_energy, 0);
  ASSERT_GT(r.volumetric_energy, 0);
  // Finite differences must not straddle the kink of the bracket; some sub-elements are open.
  int open = 0;
  for (int j = 0; j < 6; ++j) {
    ASSERT_GT(std::abs(r.opening[j]), 1e-3) << "sub-element " << j;
    open += r.opening[j] > 0;
  }
  ASSERT_GE(open, 2);
  double force_scale = 0, stretch_scale = 0;
  for (int n = 0; n < 9; ++n) {
    force_scale = std::max(force_scale, r.centre_force[n].norm());
    stretch_scale = std::max(stretch_scale, std::abs(r.stretch_force[n]));
  }
  ASSERT_GT(stretch_scale, 0);
  const double h = 1e-6 * edge;
  for (int n = 0; n < 9; ++n)
    for (int d = 0; d < 3; ++d) {
      Case p = c, m = c;
      p.x[n][d] += h;
      m.x[n][d] -= h;
      const double fd = -(total_energy(p, q) - total_energy(m, q)) / (2 * h);
      EXPECT_NEAR(r.centre_force[n][d], fd, 1e-6 * force_scale) << "node " << n << " axis " << d;
    }
  const double e = 1e-6;
  for (int k = 0; k < 9; ++k) {
    Case p = c, m = c;
    p.stretch[k] += e;
    m.stretch[k] -= e;
    const double fd = -(total_energy(p, q) - total_energy(m, q)) / (2 * e);
    EXPECT_NEAR(r.stretch_force[k], fd, 1e-6 * stretch_scale) << "stretch of node " << k;
  }
  // Internal forces: no net force (translation invariance).
  Eigen::Vector3d net = Eigen::Vector3d::Zero();
  for (const auto& f : r.centre_force) net += f;
  EXPECT_LT(net.norm(), 1e-12 * force_scale);
}

INSTANTIATE_TEST_SUITE_P(QuadratureAndDistortion, ElementGradient,
                         ::testing::Combine(::testing::Values(Quadrature::centroid, Quadrature::full,
                                                              Quadrature::stabilized),
                                            ::testing::Bool()));

TEST(Element, MeanDeviatoricStressIsMinusTheEnergyGradientInPlasticStrain) {
  // The plastic work V0e S_mean : dEp is the first-order drop of W_dev at fixed positions.
  for (Quadrature q : {Quadrature::centroid, Quadrature::full, Quadrature::stabilized}) {
    Case c = strained_case(true);
    const ElementResult r = element_response(c.ref, c.x, c.stretch, c.mass, c.internal, c.mu, c.K, q);
    const double e = 1e-7;
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        Case p = c, m = c;
        p.internal.plastic_strain(i, j) += e;
        m.internal.plastic_strain(i, j) -= e;
        if (i != j) {
          p.internal.plastic_strain(j, i) += e;
          m.internal.plastic_strain(j, i) -= e;
        }
        const auto Wp = element_response(p.ref, p.x, p.stretch, p.mass, p.internal, p.mu, p.K, q);
        const auto Wm = element_response(m.ref, m.x, m.stretch, m.mass, m.internal, m.mu, m.K, q);
        const double fd = (Wp.deviatoric_energy - Wm.deviatoric_energy) / (2 * e);
        const double analytic = -c.ref.volume * r.mean_deviatoric_stress(i, j) * (i == j ? 1 : 2);
        EXPECT_NEAR(fd, analytic, 1e-6 * c.ref.volume * r.mean_deviatoric_stress.norm()) << i << j;
      }
    if (q == Quadrature::centroid)
      EXPECT_LT((r.mean_deviatoric_stress - r.deviatoric_stress).norm(), 1e-14 * r.deviatoric_stress.norm());
    else  // distorted: the Gauss points differ from the centroid
      EXPECT_GT((r.mean_deviatoric_stress - r.deviatoric_stress).norm(), 1e-3 * r.deviatoric_stress.norm());
  }
}

Eigen::Matrix3d random_rotation(std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1, 1);
  return Eigen::AngleAxisd(3.0 * u(gen), Eigen::Vector3d(u(gen), u(gen), u(gen)).normalized()).toRotationMatrix();
}

TEST(Element, RigidRotationOfAStrainedElementRotatesTheForces) {
  std::mt19937 gen(11);
  for (Quadrature q : {Quadrature::centroid, Quadrature::full})
    for (bool distorted : {false, true}) {
      Case c = strained_case(distorted);
      const ElementResult r = element_response(c.ref, c.x, c.stretch, c.mass, c.internal, c.mu, c.K, q);
      const Eigen::Matrix3d R = random_rotation(gen);
      Case t = c;
      t.x = map(c.x, R, Eigen::Vector3d(-3.0, 5.0, 0.7));
      const ElementResult rt = element_response(t.ref, t.x, t.stretch, t.mass, t.internal, t.mu, t.K, q);
      EXPECT_NEAR(rt.deviatoric_energy, r.deviatoric_energy, 1e-11 * r.deviatoric_energy);
      EXPECT_NEAR(rt.volumetric_energy, r.volumetric_energy, 1e-11 * r.volumetric_energy);
      EXPECT_NEAR(rt.J, r.J, 1e-12);
      double scale = 0;
      for (const auto& f : r.centre_force) scale = std::max(scale, f.norm());
      for (int n = 0; n < 9; ++n) {
        EXPECT_LT((rt.centre_force[n] - R * r.centre_force[n]).norm(), 1e-10 * scale) << "node " << n;
        EXPECT_NEAR(rt.stretch_force[n], r.stretch_force[n], 1e-10 * std::abs(r.stretch_force[n]) + 1e-300);
      }
      // S is a material (reference-frame) tensor: unchanged by the rotation.
      EXPECT_LT((rt.deviatoric_stress - r.deviatoric_stress).norm(), 1e-10 * r.deviatoric_stress.norm());
    }
}

TEST(Element, RigidMotionOfAnUnstrainedElementCostsNothing) {
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Quadrature q : {Quadrature::centroid, Quadrature::full})
    for (bool distorted : {false, true}) {
      Nodes X = cube_element_positions(Eigen::Vector3d(0.5, 0.5, 0.5), edge);
      if (distorted)
        for (auto& p : X) p += 0.1 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
      const ElementReference ref = make_element_reference(X);
      const Nodes x = map(X, random_rotation(gen), Eigen::Vector3d(u(gen), u(gen), u(gen)));
      const double mu = 0.27, K = 0.76;
      const ElementResult r = element_response(ref, x, filled(1.0), filled(1e-3), ElementInternal{}, mu, K, q);
      const double energy_scale = mu * ref.volume, force_scale = mu * edge * edge;
      // Zero to round-off (the rotated sub-element volumes match V0 to ~1e-16, either side).
      EXPECT_LT(r.deviatoric_energy, 1e-24 * energy_scale);
      EXPECT_LT(r.volumetric_energy, 1e-28 * K * ref.volume);
      for (int n = 0; n < 9; ++n) {
        EXPECT_LT(r.centre_force[n].norm(), 1e-12 * force_scale) << "node " << n;
        EXPECT_LT(std::abs(r.stretch_force[n]), 1e-14 * K * ref.volume) << "node " << n;
      }
      EXPECT_NEAR(r.J, 1, 1e-13);
    }
}

TEST(Element, PatchTestHomogeneousDeformationIsReproducedExactly) {
  std::mt19937 gen(17);
  std::uniform_real_distribution<double> u(-1, 1);
  Nodes X = cube_element_positions(Eigen::Vector3d(0, 0, 0), edge);
  for (auto& p : X) p += 0.1 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
  const ElementReference ref = make_element_reference(X);
  Eigen::Matrix3d A;
  A << 1.08, 0.05, -0.03, -0.04, 0.93, 0.06, 0.02, -0.05, 1.11;
  const Nodes x = map(X, A, Eigen::Vector3d(0.3, -0.2, 0.1));
  for (int q = 0; q < 9; ++q)
    EXPECT_LT((element_deformation_gradient(ref, x, q) - A).norm(), 1e-13) << "point " << q;
  ElementInternal internal;
  internal.plastic_strain << 0.01, 0.002, 0, 0.002, -0.004, 0.003, 0, 0.003, -0.006;
  internal.d = 0.35;
  const double mu = 0.27, K = 0.76;
  const Eigen::Matrix3d Ee = isochoric_strain(A) - internal.plastic_strain;
  const Eigen::Matrix3d S = 2 * mu * (1 - internal.d) * Ee;
  const double W = (1 - internal.d) * ref.volume * mu * Ee.squaredNorm();
  for (Quadrature q : {Quadrature::centroid, Quadrature::full}) {
    const ElementResult r = element_response(ref, x, filled(1.0), filled(1e-3), internal, mu, K, q);
    EXPECT_LT((r.deviatoric_stress - S).norm(), 1e-12 * S.norm());
    EXPECT_LT((r.mean_deviatoric_stress - S).norm(), 1e-12 * S.norm());
    EXPECT_NEAR(r.deviatoric_energy, W, 1e-12 * W);
    EXPECT_NEAR(r.J, A.determinant(), 1e-13);
  }
  // Isochoric split: a large uniform dilation or compression on top changes J, not W_dev or S.
  for (double s : {0.4, 2.5}) {
    const Nodes xs = map(X, s * A, Eigen::Vector3d(0.3, -0.2, 0.1));
    const ElementResult r = element_response(ref, xs, filled(1.0), filled(1e-3), internal, mu, K);
    EXPECT_NEAR(r.J, s * s * s * A.determinant(), 1e-13 * s * s * s);
    EXPECT_LT((r.deviatoric_stress - S).norm(), 1e-12 * S.norm()) << "scale " << s;
    EXPECT_NEAR(r.deviatoric_energy, W, 1e-12 * W) << "scale " << s;
  }
}

// u_c = eps a h(xi, eta, zeta) at the corners, h one of the four hourglass shapes.
Nodes hourglass_mode(const Nodes& X, int shape, int component, double eps) {
  Nodes x = X;
  for (int n = 0; n < 8; ++n) {
    const double s[3] = {(n & 1) ? 1.0 : -1.0, (n & 2) ? 1.0 : -1.0, (n & 4) ? 1.0 : -1.0};
    const double h[4] = {s[0] * s[1], s[1] * s[2], s[2] * s[0], s[0] * s[1] * s[2]};
    x[n][component] += eps * edge * h[shape];
  }
  return x;
}

TEST(Element, HourglassModesCostNothingWithTheCentroidRuleAndAreStiffWithFullQuadrature) {
  const Nodes X = cube_element_positions(Eigen::Vector3d(0.2, 0.3, 0.4), edge);
  const ElementReference ref = make_element_reference(X);
  const double mu = 0.27, K = 0.76, eps = 1e-3;
  const double scale = mu * ref.volume * eps * eps;
  for (int shape = 0; shape < 4; ++shape)
    for (int component = 0; component < 3; ++component) {
      const Nodes x = hourglass_mode(X, shape, component, eps);
      const auto one = element_response(ref, x, filled(1.0), filled(1e-3), ElementInternal{}, mu, K, Quadrature::centroid);
      const auto full = element_response(ref, x, filled(1.0), filled(1e-3), ElementInternal{}, mu, K, Quadrature::full);
      EXPECT_LT(one.deviatoric_energy, 1e-20 * scale) << "shape " << shape << " component " << component;
      // Small-strain values at the Gauss points (xi, eta, zeta = +-1/sqrt 3), W = mu V dev(e):dev(e):
      // u_x = eps a xi eta has grad u_x = 2 eps (eta, xi, 0): e_xx = +-2eps/sqrt3, e_xy = +-eps/sqrt3,
      // 14/9 eps^2; the same shape moving out of its plane (u_z) 4/3; xi eta zeta: 20/27.
      const bool in_plane = shape < 3 && component != (shape + 2) % 3;
      const double expected = shape == 3 ? 20.0 / 27.0 : in_plane ? 14.0 / 9.0 : 4.0 / 3.0;
      EXPECT_NEAR(full.deviatoric_energy / scale, expected, 1e-2 * expected)
          << "shape " << shape << " component " << component;
      // Stabilized: the one-point rule sees none of it, so the mode keeps the fraction kappa.
      const double kappa = 0.07;
      const auto stab = element_response(ref, x, filled(1.0), filled(1e-3), ElementInternal{}, mu, K,
                                         Quadrature::stabilized, VolumeLaw::tension, kappa);
      EXPECT_NEAR(stab.deviatoric_energy, kappa * full.deviatoric_energy, 1e-9 * full.deviatoric_energy);
    }
  // Linear fields (rigid motion + uniform strain) give identical energies in both rules, also
  // on a distorted reference. The forces agree too on a parallelepiped (constant dX/dxi); on a
  // distorted reference only the energies do (the gradients leave the linear fields).
  std::mt19937 gen(23);
  std::uniform_real_distribution<double> u(-1, 1);
  Nodes Xd = X;
  for (auto& p : Xd) p += 0.1 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
  const ElementReference refd = make_element_reference(Xd);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::Matrix3d A = random_rotation(gen);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A(i, j) += 0.05 * u(gen);
    const Eigen::Vector3d b(u(gen), u(gen), u(gen));
    for (const ElementReference* r : {&ref, &refd}) {
      const Nodes x = map(r == &ref ? X : Xd, A, b);
      const auto one = element_response(*r, x, filled(1.0), filled(1e-3), ElementInternal{}, mu, K, Quadrature::centroid);
      const auto full = element_response(*r, x, filled(1.0), filled(1e-3), ElementInternal{}, mu, K, Quadrature::full);
      ASSERT_GT(full.deviatoric_energy, 0);
      EXPECT_NEAR(one.deviatoric_energy, full.deviatoric_energy, 1e-12 * full.deviatoric_energy);
      if (r == &ref) {
        double scale = 0;
        for (const auto& f : full.centre_force) scale = std::max(scale, f.norm());
        for (int n = 0; n < 9; ++n)
          EXPECT_LT((one.centre_force[n] - full.centre_force[n]).norm(), 1e-12 * scale) << "node " << n;
      }
    }
  }
}

// Zero-energy modes of W_dev at the reference state: eigenvalues of its Hessian in the 24
// corner coordinates (central differences of the analytic forces).
int zero_energy_modes(const Nodes& X, Quadrature q) {
  const ElementReference ref = make_element_reference(X);
  const double mu = 0.27, h = 1e-6 * edge;
  Eigen::MatrixXd H(24, 24);
  for (int n = 0; n < 8; ++n)
    for (int d = 0; d < 3; ++d) {
      Nodes p = X, m = X;
      p[n][d] += h;
      m[n][d] -= h;
      const auto rp = element_response(ref, p, filled(1.0), filled(1e-3), ElementInternal{}, mu, 0, q);
      const auto rm = element_response(ref, m, filled(1.0), filled(1e-3), ElementInternal{}, mu, 0, q);
      for (int a = 0; a < 8; ++a)
        H.block<3, 1>(3 * a, 3 * n + d) = -(rp.centre_force[a] - rm.centre_force[a]) / (2 * h);
    }
  H = 0.5 * (H + H.transpose()).eval();
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues();
  EXPECT_GT(ev.minCoeff(), -1e-6 * ev.maxCoeff());  // stable: no negative stiffness at rest
  int zero = 0;
  for (int i = 0; i < 24; ++i) zero += ev[i] < 1e-6 * ev.maxCoeff();
  return zero;
}

TEST(Element, FullQuadratureLeavesOnlyTheLinearZeroEnergyModes) {
  // 3 translations + 3 rotations + the uniform dilation (volumetric: carried by the particles)
  // = 7; the centroid rule adds the 12 hourglass modes.
  std::mt19937 gen(29);
  std::uniform_real_distribution<double> u(-1, 1);
  for (bool distorted : {false, true}) {
    Nodes X = cube_element_positions(Eigen::Vector3d(0, 0, 0), edge);
    if (distorted)
      for (auto& p : X) p += 0.1 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
    EXPECT_EQ(zero_energy_modes(X, Quadrature::full), 7) << "distorted " << distorted;
    EXPECT_EQ(zero_energy_modes(X, Quadrature::centroid), 19) << "distorted " << distorted;
  }
}

// Volume of the trilinear hexahedron through its own reference construction (Gauss-integrated
// Jacobian): an independent measure for the pyramid sum.
double trilinear_volume(const Nodes& x) { return make_element_reference(x).volume; }

TEST(Element, SubElementVolumesTileTheHexahedron) {
  const Nodes cube = cube_element_positions(Eigen::Vector3d(1, 2, 3), edge);
  const ElementReference ref_cube = make_element_reference(cube);
  EXPECT_NEAR(ref_cube.volume, edge * edge * edge, 1e-15);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(ref_cube.sub_volume[j], edge * edge * edge / 6, 1e-16);

  std::mt19937 gen(31);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    Nodes X = cube;
    for (auto& p : X) p += 0.15 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
    const ElementReference ref = make_element_reference(X);
    double sum0 = 0;
    for (double V : ref.sub_volume) sum0 += V;
    EXPECT_NEAR(sum0, ref.volume, 1e-14 * ref.volume);
    // Current configuration: the sum does not depend on where the body centre is.
    Nodes x = X;
    for (auto& p : x) p += 0.1 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
    const double Vhex = trilinear_volume(x);
    for (double shift : {0.0, 0.2}) {
      Nodes xs = x;
      xs[8] += shift * edge * Eigen::Vector3d(1, -1, 0.5);
      const auto r = element_response(ref, xs, filled(1.0), filled(1e-3), ElementInternal{}, 0.27, 0.76);
      double sum = 0;
      for (double V : r.sub_volume) sum += V;
      EXPECT_NEAR(sum, Vhex, 1e-14 * Vhex);
    }
    // Homogeneous deformation: every pyramid scales by J.
    Eigen::Matrix3d A = random_rotation(gen);
    for (int i = 0; i < 3; ++i) A(i, i) *= 1 + 0.1 * u(gen);
    const auto r = element_response(ref, map(X, A, Eigen::Vector3d(u(gen), u(gen), u(gen))), filled(1.0),
                                    filled(1e-3), ElementInternal{}, 0.27, 0.76);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(r.sub_volume[j], A.determinant() * ref.sub_volume[j], 1e-13 * ref.volume);
  }
}

TEST(Element, TensionActsOnlyWhenTheSubElementOpensMoreThanItsParticles) {
  const Nodes X = cube_element_positions(Eigen::Vector3d(0, 0, 0), edge);
  const ElementReference ref = make_element_reference(X);
  const double mu = 0.27, K = 0.76;
  ElementInternal internal;
  internal.D = 0.25;
  Scalars mass;
  for (int k = 0; k < 9; ++k) mass[k] = 1e-3 * (1 + 0.1 * k);
  auto response = [&](double lambda, double particle_stretch) {
    return element_response(ref, map(X, lambda * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()),
                            filled(particle_stretch), mass, internal, mu, K);
  };
  // Compressed, particles unstretched: closed.
  auto r = response(0.95, 1.0);
  EXPECT_EQ(r.volumetric_energy, 0);
  for (int j = 0; j < 6; ++j) EXPECT_LT(r.opening[j], 0);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(r.stretch_force[k], 0);
  // Opened exactly as much as the particles expanded: no tension.
  r = response(1.05, 1.05);
  EXPECT_LT(r.volumetric_energy, 1e-28 * K * ref.volume);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(r.opening[j], 0, 1e-14);
  // Particles expanded more than the element: closed.
  r = response(1.02, 1.05);
  EXPECT_EQ(r.volumetric_energy, 0);
  // Opened with particles at rest: W = 1/2 (1 - D) K V0 (lambda^3 - 1)^2, radial forces out of the
  // element's centre pull the corners back in, stretch forces push the particles to expand.
  // Also just past the kink (the bracket starts at zero opening, not at some threshold).
  for (double lambda : {1.0001, 1.05}) {
    const double open = lambda * lambda * lambda - 1;
    r = response(lambda, 1.0);
    EXPECT_NEAR(r.volumetric_energy, 0.5 * (1 - internal.D) * K * ref.volume * open * open, 1e-9 * r.volumetric_energy)
        << "lambda " << lambda;
    for (int n = 0; n < 8; ++n) EXPECT_LT(r.centre_force[n].dot(X[n]), 0) << "corner " << n;
    EXPECT_LT(r.centre_force[8].norm(), 1e-12 * r.centre_force[0].norm());
    for (int k = 0; k < 9; ++k) EXPECT_GT(r.stretch_force[k], 0);
  }
  const double lambda = 1.05;
  // Full normal damage removes it.
  internal.D = 1;
  r = response(lambda, 1.0);
  EXPECT_EQ(r.volumetric_energy, 0);
}

// volume_stiffening is the Hessian trace of the volumetric energy in the body centre (exact:
// each sub-element volume is linear in it) over the reference's, whose value the stable step
// uses (4 a K).
TEST(Element, VolumeStiffeningIsTheBodyCentreHessianOfTheVolumetricTerm) {
  const Nodes X = cube_element_positions(Eigen::Vector3d(0, 0, 0), edge);
  const ElementReference ref = make_element_reference(X);
  EXPECT_NEAR(ref.centre_volume_stiffness, 4 * edge, 1e-14);
  const double K = 0.76;
  auto hessian_trace = [&](const Nodes& x) {
    auto energy = [&](const Nodes& y) {
      // Both sides of the two-sided law at K, no shear: the volumetric energy alone.
      return element_response(ref, y, filled(1.0), filled(1e-3), ElementInternal(), 0.0, K, Quadrature::full,
                              VolumeLaw::two_sided)
          .volumetric_energy;
    };
    const double h = 1e-3 * edge;
    double trace = 0;
    for (int d = 0; d < 3; ++d) {
      Nodes plus = x, minus = x;
      plus[8][d] += h;
      minus[8][d] -= h;
      trace += (energy(plus) - 2 * energy(x) + energy(minus)) / (h * h);
    }
    return trace;
  };
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> jitter(-0.3 * edge, 0.3 * edge);
  Nodes distorted = map(X, Eigen::Vector3d(2.0, 0.7, 1.3).asDiagonal(), Eigen::Vector3d(0.1, 0, 0));
  for (auto& p : distorted)
    for (int d = 0; d < 3; ++d) p[d] += jitter(gen);
  for (const Nodes& x : {X, distorted}) {
    const double expected = hessian_trace(x) / (K * ref.centre_volume_stiffness);
    EXPECT_NEAR(volume_stiffening(ref, x), expected, 1e-6 * expected);
  }
  EXPECT_GT(volume_stiffening(ref, distorted), 2.0);  // the stretched faces count, not the volume
  // A rigid motion changes nothing; a uniform scaling by s gives s^4; a stretch by 2.35 along one
  // axis gives 4 (two faces keep their area, four grow by 2.35).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(volume_stiffening(ref, map(X, R, Eigen::Vector3d(1, -2, 3))), 1.0, 1e-12);
  EXPECT_NEAR(volume_stiffening(ref, map(X, 1.5 * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())),
              std::pow(1.5, 4), 1e-12);
  EXPECT_NEAR(volume_stiffening(ref, map(X, Eigen::Vector3d(2.345207879911715, 1, 1).asDiagonal(), Eigen::Vector3d::Zero())),
              4.0, 1e-9);
}

TEST(Element, SmallStrainEnergyIsTheLinearShearEnergy) {
  const Nodes X = cube_element_positions(Eigen::Vector3d(0, 0, 0), edge);
  const ElementReference ref = make_element_reference(X);
  const double mu = 0.27, K = 0.76, eps = 1e-4;
  for (Quadrature q : {Quadrature::centroid, Quadrature::full}) {
    // Uniaxial stretch: dev(eps) = eps diag(2/3, -1/3, -1/3), W/V = mu dev:dev = 2/3 mu eps^2.
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    A(0, 0) += eps;
    auto r = element_response(ref, map(X, A, Eigen::Vector3d::Zero()), filled(1.0), filled(1e-3), ElementInternal{}, mu, K, q);
    const Eigen::Matrix3d Ebar = isochoric_strain(A);
    // Ebar = 1/2 (Cbar - I) carries ~1e-16 absolute error: 1e-12 relative at eps = 1e-4.
    EXPECT_NEAR(r.deviatoric_energy / ref.volume, mu * Ebar.squaredNorm(), 1e-9 * mu * Ebar.squaredNorm());
    EXPECT_NEAR(r.deviatoric_energy / ref.volume, 2.0 / 3.0 * mu * eps * eps, 1e-3 * mu * eps * eps);
    EXPECT_NEAR(r.deviatoric_stress(0, 0), 2 * mu * 2.0 / 3.0 * eps, 1e-3 * mu * eps);
    // Simple shear gamma: W/V = 1/2 mu gamma^2, shear stress mu gamma.
    A.setIdentity();
    A(0, 1) = eps;
    r = element_response(ref, map(X, A, Eigen::Vector3d::Zero()), filled(1.0), filled(1e-3), ElementInternal{}, mu, K, q);
    EXPECT_NEAR(r.deviatoric_energy / ref.volume, 0.5 * mu * eps * eps, 1e-3 * mu * eps * eps);
    EXPECT_NEAR(r.deviatoric_stress(0, 1), mu * eps, 1e-3 * mu * eps);
  }
}

// The lattice's axis-aligned cubes take the kernel's scaled path (A a multiple of the identity);
// it must give the general rule's numbers bit for bit, and a reference that is not such a cube
// must take the general rule.
TEST(Element, AnAxisAlignedCubeTakesTheScaledRuleWithTheGeneralRulesNumbers) {
  Case c = strained_case(false);
  // The model's references are built like this: the cube of edge a about the origin.
  c.ref = make_element_reference(cube_element_positions(Eigen::Vector3d::Zero(), edge));
  ASSERT_NE(c.ref.cubic_scale, 0.0);
  EXPECT_DOUBLE_EQ(c.ref.cubic_scale, c.ref.centroid_A[0][0]);
  ElementReference general = c.ref;
  general.cubic_scale = 0;
  // A strongly distorted current shape, so every product of F and of the stress matters.
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : c.x) p += 0.15 * edge * Eigen::Vector3d(u(gen), u(gen), u(gen));
  for (Quadrature q : {Quadrature::centroid, Quadrature::full, Quadrature::stabilized}) {
    const ElementResult a = element_response(c.ref, c.x, c.stretch, c.mass, c.internal, c.mu, c.K, q);
    const ElementResult b = element_response(general, c.x, c.stretch, c.mass, c.internal, c.mu, c.K, q);
    EXPECT_EQ(a.deviatoric_energy, b.deviatoric_energy);
    EXPECT_EQ(a.J, b.J);
    for (int n = 0; n < 9; ++n)
      for (int d = 0; d < 3; ++d) EXPECT_EQ(a.centre_force[n][d], b.centre_force[n][d]) << "node " << n;
    EXPECT_TRUE(a.deviatoric_stress == b.deviatoric_stress);
    EXPECT_TRUE(a.mean_deviatoric_stress == b.mean_deviatoric_stress);
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_EQ(make_element_reference(map(cube_element_positions(Eigen::Vector3d::Zero(), edge), R, Eigen::Vector3d::Zero()))
                .cubic_scale,
            0.0);
  EXPECT_EQ(strained_case(true).ref.cubic_scale, 0.0);
}

TEST(Element, DegenerateOrInvertedReferenceIsRejected) {
  Nodes X = cube_element_positions(Eigen::Vector3d(0, 0, 0), edge);
  Nodes inverted = X;
  std::swap(inverted[0], inverted[1]);
  std::swap(inverted[2], inverted[3]);
  std::swap(inverted[4], inverted[5]);
  std::swap(inverted[6], inverted[7]);
  EXPECT_THROW(make_element_reference(inverted), std::invalid_argument);
  Nodes flat = X;
  for (auto& p : flat) p[2] = 0;
  EXPECT_THROW(make_element_reference(flat), std::invalid_argument);
  Nodes centre_outside = X;
  centre_outside[8] = Eigen::Vector3d(0.8 * edge, 0, 0);  // beyond the +x face
  EXPECT_THROW(make_element_reference(centre_outside), std::invalid_argument);
  EXPECT_NO_THROW(make_element_reference(X));
}

}  // namespace
}  // namespace kessler
