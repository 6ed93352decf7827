// Lattice volume (-kessler_element_volume lattice, docs/method.md §2a): the particles of an
// intact lattice take their volume from the sub-elements around them. The sub-element volume
// gradients are exact, the flow conserves energy and momentum, a body at rest stays at rest,
// a half model is the full model, the bulk modulus is the EOS's in tension and compression,
// and a particle leaves the lattice without any energy appearing.
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "kessler/element.hpp"
#include "kessler/hybrid_model.hpp"
#include "kessler/scene.hpp"

namespace kessler {
namespace {

ModelSettings lattice_settings() {
  ModelSettings s;
  s.pair.contact_xi = touching_contact_factor();
  s.lattice = true;
  return s;
}

HybridModel lattice_model(const Material& mat, MirrorImages mirrors = MirrorImages()) {
  std::vector<MaterialModel> mm;
  mm.emplace_back(mat);
  return HybridModel(std::move(mm), lattice_settings(), std::move(mirrors));
}

BodySpec block(Eigen::Vector3d size, Eigen::Vector3d centre, double a) {
  BodySpec b;
  b.geometry.name = "block";
  b.geometry.shape = "box";
  b.geometry.size = size;
  b.geometry.center = centre;
  b.geometry.spacing = a;
  b.strength = true;
  return b;
}

TEST(LatticeVolume, SubElementVolumeGradientsMatchFiniteDifferences) {
  std::array<Eigen::Vector3d, 9> x = cube_element_positions(Eigen::Vector3d(0.1, -0.2, 0.3), 0.05);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : x)
    for (int d = 0; d < 3; ++d) p[d] += 0.008 * u(gen);  // distorted, not inverted
  const SubElementVolumes sv = sub_element_volumes(x);
  // The six sum to the element's volume whatever the body centre: the response's own pyramids.
  const ElementReference ref = make_element_reference(cube_element_positions(Eigen::Vector3d::Zero(), 0.05));
  const std::array<double, 9> F{1, 1, 1, 1, 1, 1, 1, 1, 1}, m{1, 1, 1, 1, 1, 1, 1, 1, 1};
  const ElementResult r = element_response(ref, x, F, m, ElementInternal{}, 1.0, 1.0);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(sv.V[j], r.sub_volume[j], 1e-15);
  const double h = 1e-7;
  for (int j = 0; j < 6; ++j) {
    Eigen::Vector3d row_sum = Eigen::Vector3d::Zero();
    for (int a = 0; a < 9; ++a) {
      row_sum += sv.of(j, a);
      for (int d = 0; d < 3; ++d) {
        std::array<Eigen::Vector3d, 9> xp = x, xm = x;
        xp[a][d] += h;
        xm[a][d] -= h;
        const double fd = (sub_element_volumes(xp).V[j] - sub_element_volumes(xm).V[j]) / (2 * h);
        EXPECT_NEAR(sv.of(j, a)[d], fd, 1e-8 * 0.05 * 0.05) << "sub-element " << j << " node " << a;
        EXPECT_EQ(sub_element_volume_values(xp)[j], sub_element_volumes(xp).V[j]);
      }
    }
    EXPECT_LT(row_sum.norm(), 1e-17);  // translation invariance
  }
}

// A cube element of edge a under the linear field A X + b (A near the identity): the tie tests' element.
struct LinearFieldElement {
  ElementReference ref;
  Eigen::Matrix3d A;
  std::array<Eigen::Vector3d, 9> x;
};
LinearFieldElement linear_field_element(double a) {
  LinearFieldElement el{make_element_reference(cube_element_positions(Eigen::Vector3d::Zero(), a)), Eigen::Matrix3d(), {}};
  el.A << 1.02, 0.01, -0.03, 0.005, 0.97, 0.02, 0.01, -0.015, 1.01;
  el.x = cube_element_positions(Eigen::Vector3d::Zero(), a);
  for (auto& p : el.x) p = el.A * p + Eigen::Vector3d(0.3, -0.1, 0.2);
  return el;
}

// The centre forces of r are minus the gradient of energy(x) by central differences.
template <class Energy>
void expect_forces_are_minus_gradient(const ElementResult& r, const std::array<Eigen::Vector3d, 9>& x, Energy&& energy) {
  const double h = 1e-7;
  for (int node = 0; node < 9; ++node)
    for (int d = 0; d < 3; ++d) {
      std::array<Eigen::Vector3d, 9> xp = x, xm = x;
      xp[node][d] += h;
      xm[node][d] -= h;
      const double fd = (energy(xp) - energy(xm)) / (2 * h);
      EXPECT_NEAR(-r.centre_force[node][d], fd, 1e-7 * std::abs(fd) + 1e-12) << "node " << node << " axis " << d;
    }
}

// The body centre's tie to its corners' mean: no energy for a linear field (patch test), and
// its force is the gradient of its energy (finite differences), with the damage scaling it.
TEST(LatticeVolume, CentreTieIsZeroForLinearFieldsAndItsForceIsItsGradient) {
  const double tie = 3.0;
  LinearFieldElement el = linear_field_element(0.05);
  const ElementReference& ref = el.ref;
  std::array<Eigen::Vector3d, 9>& x = el.x;
  const std::array<double, 9> F{1, 1, 1, 1, 1, 1, 1, 1, 1}, m{1, 1, 1, 1, 1, 1, 1, 1, 1};
  const ElementInternal intact;
  const double plain = element_response(ref, x, F, m, intact, 1.0, 0.0).deviatoric_energy;
  EXPECT_NEAR(element_response(ref, x, F, m, intact, 1.0, 0.0, Quadrature::full, VolumeLaw::tension, 0.1, tie).deviatoric_energy,
              plain, 1e-15);
  // Move the body centre off the corners' mean: the tie's energy 1/2 (1 - d) k |offset|^2.
  ElementInternal damaged;
  damaged.d = 0.25;
  const Eigen::Vector3d offset(0.002, -0.001, 0.0015);
  x[element_body_centre] += offset;
  const double with_tie =
      element_response(ref, x, F, m, damaged, 1.0, 0.0, Quadrature::full, VolumeLaw::tension, 0.1, tie).deviatoric_energy;
  const double without = element_response(ref, x, F, m, damaged, 1.0, 0.0).deviatoric_energy;
  EXPECT_NEAR(with_tie - without, 0.5 * 0.75 * tie * offset.squaredNorm(), 1e-15);
  const ElementResult r = element_response(ref, x, F, m, damaged, 1.0, 0.0, Quadrature::full, VolumeLaw::tension, 0.1, tie);
  expect_forces_are_minus_gradient(r, x, [&](const std::array<Eigen::Vector3d, 9>& y) {
    return element_response(ref, y, F, m, damaged, 1.0, 0.0, Quadrature::full, VolumeLaw::tension, 0.1, tie).deviatoric_energy;
  });
}

// The tie's plastic offset: it rests where F xi_p puts the body centre off the corners' mean, for
// any linear field and any rotation; its force is the gradient of its energy with the offset; and
// its radial return leaves the stretch's direction and sets its length to the yield length.
// The tie yields at a Y/(3 mu) up to the friction's onset pressure, and beyond it its yield stretch
// grows by a f/(3 mu) per unit of pressure (a shock holds the body centre); tension adds nothing.
TEST(LatticeVolume, CentreTieYieldsAtTheYieldStressPlusAFrictionOnThePressureBeyondTheOnset) {
  const double a = 0.04, Y = 0.003, f = 0.3, onset = 0.076, mu = 0.276;
  EXPECT_DOUBLE_EQ(centre_tie_yield_length(a, Y, 0.0, f, onset, mu), a * Y / (3 * mu));
  EXPECT_DOUBLE_EQ(centre_tie_yield_length(a, Y, -0.05, f, onset, mu), a * Y / (3 * mu));
  EXPECT_DOUBLE_EQ(centre_tie_yield_length(a, Y, onset, f, onset, mu), a * Y / (3 * mu));
  const double P = 1.17;  // 117 GPa, the 8 km/s shock
  EXPECT_NEAR(centre_tie_yield_length(a, Y, P, f, onset, mu), a * (Y + f * (P - onset)) / (3 * mu), 1e-15);
  EXPECT_GT(centre_tie_yield_length(a, 0.0, P, f, onset, mu), 0.3 * a);  // a melt (Y = 0) keeps a tie
  EXPECT_DOUBLE_EQ(centre_tie_yield_length(a, Y, P, 0.0, onset, mu), a * Y / (3 * mu));
}

TEST(LatticeVolume, CentreTieOffsetRestsInTheDeformedFrameAndReturnsRadially) {
  const double tie = 3.0;
  LinearFieldElement el = linear_field_element(0.05);
  const ElementReference& ref = el.ref;
  const Eigen::Matrix3d& A = el.A;
  std::array<Eigen::Vector3d, 9>& x = el.x;
  const std::array<double, 9> F{1, 1, 1, 1, 1, 1, 1, 1, 1}, m{1, 1, 1, 1, 1, 1, 1, 1, 1};
  ElementInternal offset;
  offset.tie_offset = Eigen::Vector3d(0.004, -0.002, 0.003);
  const auto energy = [&](const std::array<Eigen::Vector3d, 9>& y, const ElementInternal& internal) {
    return element_response(ref, y, F, m, internal, 1.0, 0.0, Quadrature::full, VolumeLaw::tension, 0.1, tie)
        .deviatoric_energy;
  };
  const double plain = element_response(ref, x, F, m, offset, 1.0, 0.0).deviatoric_energy;
  // The centre where the tie rests: x_8 + F xi_p (xbar = x_8 for the linear field).
  x[element_body_centre] += A * offset.tie_offset;
  EXPECT_NEAR(centre_tie_vector(ref, x, offset.tie_offset).norm(), 0.0, 1e-15);
  EXPECT_NEAR(energy(x, offset), plain, 1e-15);
  // A rigid rotation of the deformed element keeps the tie at rest.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  std::array<Eigen::Vector3d, 9> rotated = x;
  for (auto& p : rotated) p = R * p;
  EXPECT_NEAR(centre_tie_vector(ref, rotated, offset.tie_offset).norm(), 0.0, 1e-15);
  // A non-linear field: the forces are minus the energy's gradient.
  x[3] += Eigen::Vector3d(0.001, 0.002, -0.0015);
  x[element_body_centre] += Eigen::Vector3d(-0.002, 0.001, 0.0005);
  const ElementResult r = element_response(ref, x, F, m, offset, 1.0, 0.0, Quadrature::full, VolumeLaw::tension, 0.1, tie);
  EXPECT_NEAR(r.deviatoric_energy - element_response(ref, x, F, m, offset, 1.0, 0.0).deviatoric_energy,
              0.5 * tie * centre_tie_vector(ref, x, offset.tie_offset).squaredNorm(), 1e-15);
  expect_forces_are_minus_gradient(r, x, [&](const std::array<Eigen::Vector3d, 9>& y) { return energy(y, offset); });
  // Radial return: direction kept, length the yield length, energy 1/2 k t_y^2; below it, nothing.
  const Eigen::Vector3d t = centre_tie_vector(ref, x, offset.tie_offset);
  ElementInternal relaxed = offset;
  EXPECT_FALSE(relax_centre_tie(ref, x, 1.01 * t.norm(), relaxed.tie_offset));
  EXPECT_EQ(relaxed.tie_offset, offset.tie_offset);
  const double yield_length = 0.3 * t.norm();
  EXPECT_TRUE(relax_centre_tie(ref, x, yield_length, relaxed.tie_offset));
  const Eigen::Vector3d t1 = centre_tie_vector(ref, x, relaxed.tie_offset);
  EXPECT_NEAR(t1.norm(), yield_length, 1e-14);
  EXPECT_NEAR(t1.normalized().dot(t.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(energy(x, relaxed) - element_response(ref, x, F, m, relaxed, 1.0, 0.0).deviatoric_energy,
              0.5 * tie * yield_length * yield_length, 1e-15);
}

// A copper sphere pressed into an aluminium plate, both with lattice-volume elements,
// jostled, squeezed, heated, moving and with flowed centre ties; and the plate's elements opened
// by a stretch.
struct Scene {
  std::unique_ptr<HybridModel> model;
  ParticleSet set;
};
Scene impact_scene(const std::vector<SymmetryPlane>& planes, bool ball_strength = true) {
  Scene s;
  std::vector<MaterialModel> mm;
  mm.emplace_back(builtin_material("al6061t6"));
  mm.emplace_back(builtin_material("cu_ofhc"));
  s.model = std::make_unique<HybridModel>(std::move(mm), lattice_settings(), MirrorImages(planes));
  BodySpec plate = block({0.36, 0.36, 0.09}, {0, 0, -0.045}, 0.03);
  plate.geometry.name = "plate";
  BodySpec ball;
  ball.geometry.name = "ball";
  ball.geometry.shape = "sphere";
  ball.geometry.diameter = 0.16;
  ball.geometry.center = Eigen::Vector3d(0, 0, 0.08 - 0.012);
  ball.geometry.spacing = 0.02;
  ball.material = 1;
  ball.velocity = Eigen::Vector3d(0, 0, -0.3);
  ball.strength = ball_strength;
  s.set = build_particles({plate, ball}, *s.model, nullptr);
  std::mt19937 gen(17);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < s.set.size(); ++i) {
    double* x = &s.set.state[i * state::block];
    bool fixed[3];
    s.model->mirrors().constrained_axes(s.set.flags[i], fixed);
    for (int d = 0; d < 3; ++d) {
      if (fixed[d]) continue;
      x[state::c + d] += 0.05 * s.set.h0[i] * u(gen);
      x[state::p + d] += s.set.mass[i] * 0.02 * u(gen);
    }
    if (s.set.body[i] == 0) x[state::c] *= 1.01;
    x[state::entropy] += s.set.mass[i] * 1e-10 * (1 + u(gen));
    // Centre ties that have flowed: their offsets enter the energy and the forces.
    if (s.set.flags[i] & flag::has_element)
      for (int d = 0; d < 3; ++d) x[state::tie_offset + d] = 0.05 * s.set.h0[i] * u(gen);
  }
  s.model->follow_lattice(s.set.view(), s.set.state.data());
  return s;
}

double energy_rate(HybridModel& model, const ParticleSet& set, const std::vector<double>& rate, double eps) {
  std::vector<double> plus = set.state, minus = set.state;
  for (std::size_t k = 0; k < plus.size(); ++k) {
    plus[k] += eps * rate[k];
    minus[k] -= eps * rate[k];
  }
  const ParticleView v = set.view();
  return (model.balance(v, plus.data()).total() - model.balance(v, minus.data()).total()) / (2 * eps);
}

class LatticeEnergy : public ::testing::TestWithParam<bool> {};
TEST_P(LatticeEnergy, RightHandSideConservesEnergyAndMomentum) {
  const bool planes = GetParam();
  Scene s = impact_scene(planes ? std::vector<SymmetryPlane>{{0, 0.0, 1}, {1, 0.0, 1}} : std::vector<SymmetryPlane>{});
  std::vector<double> rate(s.set.state.size());
  ASSERT_TRUE(s.model->rhs(s.set.view(), s.set.state.data(), rate.data()));
  EXPECT_GT(s.model->lattice_particles(), s.set.size() / 2);
  double scale = 0;  // the gross power between kinetic and potential energy
  for (std::size_t i = 0; i < s.set.size(); ++i)
    for (int d = 0; d < 3; ++d)
      scale += std::abs(s.set.state[i * state::block + state::p + d] * rate[i * state::block + state::p + d]) / s.set.mass[i];
  const double dEdt = energy_rate(*s.model, s.set, rate, 1e-6);
  EXPECT_LT(std::abs(dEdt), 1e-7 * scale) << "dE/dt " << dEdt << " of gross power " << scale;
  // The lattice's particles have no breathing mode: F follows J, H stays 0.
  for (std::size_t i = 0; i < s.set.size(); ++i)
    if (s.set.state[i * state::block + state::H] == 0) EXPECT_EQ(rate[i * state::block + state::H], 0.0);
  if (planes) return;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  double fscale = 0;
  for (std::size_t i = 0; i < s.set.size(); ++i) {
    Eigen::Map<const Eigen::Vector3d> f(&rate[i * state::block + state::p]);
    force += f;
    fscale += f.norm();
  }
  EXPECT_LT(force.norm(), 1e-13 * fscale);
}
INSTANTIATE_TEST_SUITE_P(FullAndQuarterModel, LatticeEnergy, ::testing::Bool());

// A hydrodynamic ball (its particles breathe on their own) pressed into the lattice plate: the
// pairs between a free stretch and a lattice-held one conserve energy too.
TEST(LatticeVolume, RightHandSideConservesEnergyWithAHydrodynamicBall) {
  Scene s = impact_scene({}, false);
  std::vector<double> rate(s.set.state.size());
  ASSERT_TRUE(s.model->rhs(s.set.view(), s.set.state.data(), rate.data()));
  double scale = 0;
  for (std::size_t i = 0; i < s.set.size(); ++i)
    for (int d = 0; d < 3; ++d)
      scale += std::abs(s.set.state[i * state::block + state::p + d] * rate[i * state::block + state::p + d]) / s.set.mass[i];
  const double dEdt = energy_rate(*s.model, s.set, rate, 1e-6);
  EXPECT_LT(std::abs(dEdt), 1e-7 * scale) << "dE/dt " << dEdt << " of gross power " << scale;
}

TEST(LatticeVolume, BodyInItsReferenceStateStaysAtRest) {
  HybridModel model = lattice_model(builtin_material("al6061t6"));
  ParticleSet set = build_particles({block({0.2, 0.16, 0.12}, {0.01, 0, 0}, 0.02)}, model, nullptr);
  std::vector<double> rate(set.state.size());
  ASSERT_TRUE(model.rhs(set.view(), set.state.data(), rate.data()));
  EXPECT_EQ(model.lattice_particles(), set.size());
  double fmax = 0, pmax = 0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    Eigen::Map<const Eigen::Vector3d> f(&rate[i * state::block + state::p]);
    fmax = std::max(fmax, f.norm());
    pmax = std::max(pmax, std::abs(model.thermo().pressure[i]));
  }
  EXPECT_LT(fmax, 1e-14);
  EXPECT_LT(pmax, 1e-14);
}

// A plate one cell thick: one layer of 4 x 4 cubes, every particle in an element, at rest.
TEST(LatticeVolume, PlateOneCellThickIsOneLayerOfCubesAtRest) {
  HybridModel model = lattice_model(builtin_material("al6061t6"));
  ParticleSet set = build_particles({block({0.1, 0.1, 0.025}, {0, 0, 0}, 0.025)}, model, nullptr);
  EXPECT_EQ(set.size(), 5u * 5u * 2u + 4u * 4u);
  std::vector<double> rate(set.state.size());
  ASSERT_TRUE(model.rhs(set.view(), set.state.data(), rate.data()));
  EXPECT_EQ(model.balance(set.view(), set.state.data()).elements, 16u);
  EXPECT_EQ(model.lattice_particles(), set.size());
  double fmax = 0;
  for (std::size_t i = 0; i < set.size(); ++i)
    fmax = std::max(fmax, Eigen::Map<const Eigen::Vector3d>(&rate[i * state::block + state::p]).norm());
  EXPECT_LT(fmax, 1e-14);
}

// The half model (plane x = 0) gives every particle the full model's rates.
TEST(LatticeVolume, HalfModelMatchesFullModel) {
  HybridModel full = lattice_model(builtin_material("al6061t6"));
  HybridModel half = lattice_model(builtin_material("al6061t6"), MirrorImages({{0, 0.0, 1}}));
  BodySpec ball;
  ball.geometry.name = "ball";
  ball.geometry.shape = "sphere";
  ball.geometry.diameter = 0.2;
  ball.geometry.spacing = 0.025;
  ball.strength = true;
  ParticleSet fs = build_particles({ball}, full, nullptr);
  ParticleSet hs = build_particles({ball}, half, nullptr);
  const ParticleSet reference = hs;
  std::mt19937 gen(21);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < hs.size(); ++i) {
    double* x = &hs.state[i * state::block];
    bool fixed[3];
    half.mirrors().constrained_axes(hs.flags[i], fixed);
    for (int d = 0; d < 3; ++d)
      if (!fixed[d]) {
        x[state::c + d] += 0.05 * hs.h0[i] * u(gen);
        x[state::p + d] += hs.mass[i] * 0.02 * u(gen);
      }
  }
  half.follow_lattice(hs.view(), hs.state.data());
  auto key = [](const double* c) {
    return std::make_tuple(std::lround(c[0] * 1e6), std::lround(c[1] * 1e6), std::lround(c[2] * 1e6));
  };
  std::map<std::tuple<long, long, long>, std::size_t> index;
  for (std::size_t i = 0; i < fs.size(); ++i) index[key(&fs.state[i * state::block])] = i;
  std::vector<std::size_t> partner(hs.size());
  for (std::size_t i = 0; i < hs.size(); ++i) {
    double c[3];
    for (int d = 0; d < 3; ++d) c[d] = reference.state[i * state::block + d];
    partner[i] = index.at(key(c));
    const double* h = &hs.state[i * state::block];
    double* f = &fs.state[partner[i] * state::block];
    for (int k = 0; k < state::block; ++k) f[k] = h[k];
    if (c[0] > 0) {
      c[0] = -c[0];
      double* g = &fs.state[index.at(key(c)) * state::block];
      for (int k = 0; k < state::block; ++k) g[k] = h[k];
      g[state::c] = -h[state::c];
      g[state::p] = -h[state::p];
    }
  }
  std::vector<double> fr(fs.state.size()), hr(hs.state.size());
  ASSERT_TRUE(full.rhs(fs.view(), fs.state.data(), fr.data()));
  ASSERT_TRUE(half.rhs(hs.view(), hs.state.data(), hr.data()));
  double typical[state::block] = {0};
  for (std::size_t i = 0; i < fs.size(); ++i)
    for (int k = 0; k < state::block; ++k) typical[k] = std::max(typical[k], std::abs(fr[i * state::block + k]));
  for (std::size_t i = 0; i < hs.size(); ++i)
    for (int k = 0; k < state::block; ++k)
      EXPECT_NEAR(hr[i * state::block + k], fr[partner[i] * state::block + k], 1e-10 * typical[k])
          << "particle " << i << " component " << k;
  const EnergyBalance eh = half.balance(hs.view(), hs.state.data()), ef = full.balance(fs.view(), fs.state.data());
  EXPECT_NEAR(eh.total(), ef.total(), 1e-12 * std::abs(ef.total()));
}

// Energy of a block confined by six mirror planes, its lattice strained uniformly by -eps (eps
// > 0: compression); the particles' stretches follow the lattice.
double confined_energy(const Material& mat, double a, int cells, double eps) {
  const double L = cells * a;
  auto planes = [&](double upper) {
    std::vector<SymmetryPlane> p;
    for (int d = 0; d < 3; ++d) {
      p.push_back({d, 0.0, 1});
      p.push_back({d, upper, -1});
    }
    return p;
  };
  HybridModel reference = lattice_model(mat, MirrorImages(planes(L)));
  ParticleSet set = build_particles({block({L, L, L}, {L / 2, L / 2, L / 2}, a)}, reference, nullptr);
  HybridModel model = lattice_model(mat, MirrorImages(planes(L * (1 - eps))));
  for (std::size_t i = 0; i < set.size(); ++i)
    for (int d = 0; d < 3; ++d) set.state[i * state::block + d] *= 1 - eps;
  model.follow_lattice(set.view(), set.state.data());
  const EnergyBalance b = model.balance(set.view(), set.state.data());
  return b.total() / (L * L * L);
}

// The lattice's volumetric response is the EOS's: no penalty in series with it.
TEST(LatticeVolume, BulkModulusIsTheEosInTensionAndCompression) {
  const double eps = 2e-4;
  for (const char* name : {"al6061t6", "cu_ofhc"}) {
    const Material mat = builtin_material(name);
    const double K = mat.rho0 * mat.c0 * mat.c0;
    for (double e : {eps, -eps}) {
      const double dv = std::abs(1 - std::pow(1 - e, 3));
      const double K_eff = 2 * confined_energy(mat, 0.02, 3, e) / (dv * dv);
      std::printf("%s, %s: K_eff/K = %.5f\n", name, e > 0 ? "compression" : "tension", K_eff / K);
      // The Hugoniot's curvature s moves the secant modulus by about (2s - 1) dv / 3.
      EXPECT_NEAR(K_eff / K, 1.0, 0.002) << name;
    }
  }
}

// An element that begins to fail lets its particles go: they keep their volume as their own
// stretch and meet the lattice by contact, and the total energy is unchanged (to round-off);
// ten steps later it has eroded and released.
TEST(LatticeVolume, ParticlesLeaveTheLatticeWithoutEnergyAppearing) {
  Material al = builtin_material("al6061t6");
  al.Y0 = 0.05 * al.Y0;
  for (double squeeze : {0.98, 0.8}) {
    SCOPED_TRACE("squeezed to " + std::to_string(squeeze));
    std::vector<MaterialModel> mm;
    mm.emplace_back(al);
    mm[0].yield = make_yield_model("report", al);
    mm[0].failure = default_failure_parameters(al);
    // Every element fails at once (any flow exceeds a failure strain of 0), by that criterion only.
    mm[0].failure.failure_plastic_strain = 0;
    mm[0].failure.max_deviatoric_eigenvalue = FailureParameters::off;
    mm[0].failure.failure_shear_stress = FailureParameters::off;
    HybridModel model(std::move(mm), lattice_settings(), MirrorImages());
    ParticleSet set = build_particles({block({0.1, 0.1, 0.1}, {0, 0, 0}, 0.025)}, model, nullptr);
    for (std::size_t i = 0; i < set.size(); ++i) set.state[i * state::block + 0] *= squeeze;
    const ParticleView view = set.view();
    model.follow_lattice(view, set.state.data());
    const std::size_t held = model.lattice_particles();
    const EnergyBalance b0 = model.balance(view, set.state.data());
    std::size_t eroded = 0, released = 0, graced = 0;
    bool failing = false;
    for (int step = 0; step < 12; ++step) {
      const ElementUpdate u = model.update_elements(view, set.state.data(), 1e-4);
      eroded += u.eroded;
      released += u.released;
      graced += u.graced;
      failing = failing || u.damaging > 0;
      const EnergyBalance b = model.balance(view, set.state.data());
      EXPECT_NEAR(b.total(), b0.total(), 1e-12 * b0.total()) << "step " << step;
      EXPECT_GE(b.entropy, b0.entropy);
    }
    std::printf("squeezed %.2f: %zu held, %zu eroded, %zu released, %zu pairs in grace\n", squeeze, held, eroded,
                released, graced);
    EXPECT_EQ(held, set.size());
    EXPECT_TRUE(failing);
    EXPECT_EQ(eroded, b0.elements);
    EXPECT_EQ(released, b0.elements);
    EXPECT_EQ(model.lattice_particles(), 0u);
    if (squeeze < 0.9) EXPECT_GT(graced, 0u);  // second neighbours within reach: opened pairs overlap
  }
}

// The centre tie flows once per step (element update): a body centre pushed off its corners'
// mean by more than the yield length a Y / (3 mu) is returned to it, the tie's energy above
// 1/2 k t_y^2 goes to entropy with the total energy kept, and the offset is stored, so the next
// update (same positions) finds the tie at yield and releases (almost) nothing. An elastic tie (yield inf)
// releases nothing.
TEST(LatticeVolume, CentreTieYieldsWithItsEnergyKeptAsEntropy) {
  Material al = builtin_material("al6061t6");
  for (double tie_yield : {1.0, std::numeric_limits<double>::infinity()}) {
    SCOPED_TRACE("tie yield " + std::to_string(tie_yield));
    std::vector<MaterialModel> mm;
    mm.emplace_back(al);
    mm[0].yield = make_yield_model("report", al);
    mm[0].failure = default_failure_parameters(al);
    mm[0].failure.failure_plastic_strain = FailureParameters::off;
    mm[0].failure.max_deviatoric_eigenvalue = FailureParameters::off;
    mm[0].failure.failure_shear_stress = FailureParameters::off;
    ModelSettings settings = lattice_settings();
    settings.lattice_tie_yield = tie_yield;
    HybridModel model(std::move(mm), settings, MirrorImages());
    ParticleSet set = build_particles({block({0.1, 0.1, 0.1}, {0, 0, 0}, 0.025)}, model, nullptr);
    std::mt19937 gen(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = 0; i < set.size(); ++i)
      if (set.flags[i] & flag::has_element)
        for (int d = 0; d < 3; ++d) set.state[i * state::block + state::c + d] += 0.1 * set.h0[i] * u(gen);
    const ParticleView view = set.view();
    model.follow_lattice(view, set.state.data());
    const EnergyBalance b0 = model.balance(view, set.state.data());
    const ElementUpdate first = model.update_elements(view, set.state.data(), 1e-4);
    const EnergyBalance b1 = model.balance(view, set.state.data());
    EXPECT_NEAR(b1.total(), b0.total(), 1e-12 * b0.total());
    double moved = 0;
    for (std::size_t i = 0; i < set.size(); ++i)
      for (int d = 0; d < 3; ++d) moved += std::abs(set.state[i * state::block + state::tie_offset + d]);
    const ElementUpdate second = model.update_elements(view, set.state.data(), 1e-4);
    const EnergyBalance b2 = model.balance(view, set.state.data());
    if (std::isinf(tie_yield)) {
      EXPECT_EQ(first.yielded, 0u);
      EXPECT_EQ(b1.entropy, b0.entropy);
      EXPECT_EQ(moved, 0.0);
    } else {
      EXPECT_EQ(first.yielded, b0.elements);  // every tie was pushed past yield
      EXPECT_GT(first.plastic_work, 0.1 * (b0.elastic - b1.elastic));
      EXPECT_NEAR(first.plastic_work, b0.elastic - b1.elastic, 1e-9 * b0.elastic);
      EXPECT_GT(b1.entropy, b0.entropy);
      EXPECT_GT(moved, 0.0);
      EXPECT_LT(b1.elastic, 0.1 * b0.elastic);  // at yield the tie keeps a small fraction
    }
    // The heat of the first lowers the yield stress a little (the report's temperature factor).
    EXPECT_LE(second.plastic_work, 1e-2 * first.plastic_work);
    EXPECT_NEAR(b2.total(), b1.total(), 1e-12 * b1.total());
    EXPECT_GE(b2.entropy, b1.entropy);
  }
}

// Failure judged after the step's flow: a block sheared in one step far past yield (trial
// tau = 2 Ymax) flows back to the yield surface and does not fail; judged on the trial stress
// (the report's order) every element fails by shear. The energy is kept either way.
TEST(LatticeVolume, FailureIsJudgedOnTheStressTheFlowLeaves) {
  const Material al = builtin_material("al6061t6");
  for (bool after_flow : {true, false}) {
    SCOPED_TRACE(after_flow ? "after flow" : "trial");
    std::vector<MaterialModel> mm;
    mm.emplace_back(al);
    mm[0].yield = make_yield_model("report", al);
    mm[0].failure = default_failure_parameters(al);
    ModelSettings settings = lattice_settings();
    settings.failure_after_flow = after_flow;
    HybridModel model(std::move(mm), settings, MirrorImages());
    ParticleSet set = build_particles({block({0.1, 0.1, 0.1}, {0, 0, 0}, 0.025)}, model, nullptr);
    const double gamma = 2 * al.Ymax / al.G0;  // simple shear: tau = G gamma
    for (std::size_t i = 0; i < set.size(); ++i)
      set.state[i * state::block + state::c] += gamma * set.state[i * state::block + state::c + 1];
    const ParticleView view = set.view();
    model.follow_lattice(view, set.state.data());
    const EnergyBalance b0 = model.balance(view, set.state.data());
    const ElementUpdate u = model.update_elements(view, set.state.data(), 1e-4);
    const EnergyBalance b1 = model.balance(view, set.state.data());
    EXPECT_NEAR(b1.total(), b0.total(), 1e-12 * b0.total());
    EXPECT_EQ(u.yielded, b0.elements);
    const std::size_t shear = u.failed.empty() ? 0 : u.failed[0][1];  // FailureMode bit 1: shear
    if (after_flow) {
      EXPECT_EQ(u.damaging, 0u);
      EXPECT_EQ(shear, 0u);
    } else {
      EXPECT_EQ(u.damaging, b0.elements);
      EXPECT_EQ(shear, b0.elements);
    }
  }
}

}  // namespace
}  // namespace kessler
