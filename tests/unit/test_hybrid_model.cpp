// The particle model as a whole (method.md §7 checks): the right-hand side conserves energy
// and momentum exactly in continuous time, is Galilean invariant, a half model reproduces the
// full model, a body at rest stays at rest, and the composite bulk modulus matches the EOS.
#include <gtest/gtest.h>

#include <cmath>
#include <Eigen/Geometry>
#include <limits>
#include <map>
#include <random>

#include "kessler/hybrid_model.hpp"
#include "kessler/scene.hpp"
#include "kessler/units.hpp"

namespace kessler {
namespace {

Material builtin(const std::string& name) { return builtin_material(name); }

std::unique_ptr<HybridModel> make_model(const std::vector<Material>& materials,
                                       const std::vector<SymmetryPlane>& planes = {},
                                       PairCoefficients coef = PairCoefficients{},
                                       ModelSettings s = ModelSettings{}) {
  if (coef.contact_xi == 0) coef.contact_xi = touching_contact_factor();
  std::vector<MaterialModel> mm;
  for (const auto& m : materials) mm.emplace_back(m);
  s.pair = coef;
  return std::make_unique<HybridModel>(std::move(mm), s, MirrorImages(planes));
}

BodySpec sphere(const std::string& name, double d, Eigen::Vector3d c, double a, int material,
                Eigen::Vector3d v = Eigen::Vector3d::Zero()) {
  BodySpec b;
  b.geometry.name = name;
  b.geometry.shape = "sphere";
  b.geometry.diameter = d;
  b.geometry.center = c;
  b.geometry.spacing = a;
  b.material = material;
  b.velocity = v;
  return b;
}

BodySpec box(const std::string& name, Eigen::Vector3d size, Eigen::Vector3d c, double a, int material,
             Eigen::Vector3d v = Eigen::Vector3d::Zero()) {
  BodySpec b = sphere(name, 0, c, a, material, v);
  b.geometry.shape = "box";
  b.geometry.size = size;
  return b;
}

// Random state near the reference: the particles are jostled, squeezed and heated, moving.
// On-plane particles keep their plane coordinate and zero normal momentum.
void perturb(ParticleSet& set, const HybridModel& model, unsigned seed, double amplitude = 0.05) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < set.size(); ++i) {
    double* x = &set.state[i * state::block];
    const double m = set.mass[i], h0 = set.h0[i];
    bool fixed[3];
    model.mirrors().constrained_axes(set.flags[i], fixed);
    for (int d = 0; d < 3; ++d) {
      if (fixed[d]) continue;
      x[state::c + d] += amplitude * h0 * u(gen);
      x[state::p + d] += m * 0.02 * u(gen);  // ~0.2 km/s
    }
    x[state::stretch] *= 1 + 0.01 * u(gen);
    x[state::H] = stretch_inertia(m, h0) * 0.02 / h0 * u(gen);
    x[state::entropy] += m * 1e-10 * (1 + u(gen));  // a few hundred K
  }
}

void rk2_steps(HybridModel& model, ParticleSet& set, int steps, double cfl, double* max_speed);

// dE/dt along the flow, by central differences of the energy balance.
double energy_rate(HybridModel& model, const ParticleSet& set, const std::vector<double>& rate, double eps) {
  std::vector<double> plus = set.state, minus = set.state;
  for (std::size_t k = 0; k < plus.size(); ++k) {
    plus[k] += eps * rate[k];
    minus[k] -= eps * rate[k];
  }
  const ParticleView v = set.view();
  const double ep = model.balance(v, plus.data()).total();
  const double em = model.balance(v, minus.data()).total();
  return (ep - em) / (2 * eps);
}

// The gross power flowing between kinetic and potential energy, to judge dE/dt against.
double power_scale(const ParticleSet& set, const std::vector<double>& rate) {
  double s = 0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const double* x = &set.state[i * state::block];
    const double* f = &rate[i * state::block];
    for (int d = 0; d < 3; ++d) s += std::abs(x[state::p + d] * f[state::p + d]) / set.mass[i];
    s += std::abs(x[state::H] * f[state::H]) / stretch_inertia(set.mass[i], set.h0[i]);
  }
  return s;
}

struct Scene {
  std::unique_ptr<HybridModel> model;
  ParticleSet set;
};

Scene impact_scene(const std::vector<SymmetryPlane>& planes, PairCoefficients coef = PairCoefficients{},
                   bool strength = false) {
  Scene s;
  s.model = make_model({builtin("al6061t6"), builtin("cu_ofhc")}, planes, coef);
  // A copper sphere pressed into an aluminium plate, different resolutions.
  std::vector<BodySpec> bodies = {
      box("plate", {0.36, 0.36, 0.09}, {0, 0, -0.045}, 0.03, 0),
      sphere("ball", 0.16, {0, 0, 0.08 - 0.012}, 0.02, 1, {0, 0, -0.3})};
  for (auto& b : bodies) b.strength = strength;
  s.set = build_particles(bodies, *s.model, nullptr);
  return s;
}

TEST(HybridModel, RightHandSideConservesEnergy) {
  for (bool with_planes : {false, true}) {
    for (bool series : {true, false}) {
      SCOPED_TRACE(std::string(with_planes ? "half model" : "full model") + (series ? ", series" : ", parallel"));
      PairCoefficients coef;
      coef.series = series;
      Scene s = impact_scene(with_planes ? std::vector<SymmetryPlane>{{0, 0.0, 1}, {1, 0.0, 1}}
                                         : std::vector<SymmetryPlane>{},
                             coef);
      perturb(s.set, *s.model, 11);
      std::vector<double> rate(s.set.state.size());
      ASSERT_TRUE(s.model->rhs(s.set.view(), s.set.state.data(), rate.data()));
      const double scale = power_scale(s.set, rate);
      const double dEdt = energy_rate(*s.model, s.set, rate, 1e-6);
      EXPECT_LT(std::abs(dEdt), 1e-7 * scale) << "dE/dt " << dEdt << " of gross power " << scale;
      // The test can fail: a wrong sign in the bulk viscosity's entropy share breaks it.
    }
  }
}

// With strength elements: their deviatoric and tension forces are gradients of the stored
// element energy, so the flow still conserves the total.
class ElementEnergy : public ::testing::TestWithParam<bool> {};
TEST_P(ElementEnergy, RightHandSideConservesEnergy) {
  const bool planes = GetParam();
  Scene s = impact_scene(planes ? std::vector<SymmetryPlane>{{0, 0.0, 1}, {1, 0.0, 1}} : std::vector<SymmetryPlane>{},
                         PairCoefficients{}, true);
  perturb(s.set, *s.model, 17);
  // Open some elements: stretch the plate so the tension term acts.
  for (std::size_t i = 0; i < s.set.size(); ++i)
    if (s.set.body[i] == 0) s.set.state[i * state::block + state::c] *= 1.01;
  std::vector<double> rate(s.set.state.size());
  ASSERT_TRUE(s.model->rhs(s.set.view(), s.set.state.data(), rate.data()));
  const EnergyBalance b = s.model->balance(s.set.view(), s.set.state.data());
  EXPECT_GT(b.elements, 100u);
  EXPECT_GT(b.elastic, 1e-3 * b.kinetic);
  const double scale = power_scale(s.set, rate);
  const double dEdt = energy_rate(*s.model, s.set, rate, 1e-6);
  EXPECT_LT(std::abs(dEdt), 1e-7 * scale) << "dE/dt " << dEdt << " of gross power " << scale;
  if (planes) return;  // the planes are walls for the normal momentum
  // Momentum: element forces are internal.
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  double fscale = 0;
  for (std::size_t i = 0; i < s.set.size(); ++i) {
    Eigen::Map<const Eigen::Vector3d> f(&rate[i * state::block + state::p]);
    force += f;
    fscale += f.norm();
  }
  EXPECT_LT(force.norm(), 1e-13 * fscale);
}

INSTANTIATE_TEST_SUITE_P(FullAndQuarterModel, ElementEnergy, ::testing::Bool());

TEST(HybridModel, BodyWithElementsInItsReferenceStateStaysAtRest) {
  auto model = make_model({builtin("al6061t6")});
  BodySpec block = box("block", {0.2, 0.16, 0.12}, {0.01, 0, 0}, 0.02, 0);
  block.strength = true;
  ParticleSet set = build_particles({block}, *model, nullptr);
  double vmax = 0;
  rk2_steps(*model, set, 500, 0.3, &vmax);
  EXPECT_LT(vmax, 1e-8 * model->materials()[0].material.c0);
}

// Any non-finite entry of any particle's state row, in any slot (element variables too),
// stops the evaluation and names that particle; a clean state evaluates.
TEST(HybridModel, NonFiniteStateInAnySlotIsTrouble) {
  auto model = make_model({builtin("al6061t6")});
  BodySpec block = box("block", {0.08, 0.08, 0.08}, {0, 0, 0}, 0.02, 0);
  block.strength = true;
  ParticleSet set = build_particles({block}, *model, nullptr);
  std::vector<double> rate(set.state.size());
  ASSERT_TRUE(model->rhs(set.view(), set.state.data(), rate.data()));
  const std::size_t victim = set.size() / 2;
  const double bad[3] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()};
  for (int k = 0; k < state::block; ++k)
    for (double value : bad) {
      std::vector<double> X = set.state;
      X[victim * state::block + k] = value;
      EXPECT_FALSE(model->rhs(set.view(), X.data(), rate.data())) << "slot " << k << " value " << value;
      EXPECT_EQ(model->trouble().criterion, "non-finite state") << "slot " << k;
      EXPECT_EQ(model->trouble().index, victim) << "slot " << k;
    }
  // The largest finite values are not trouble of this kind.
  std::vector<double> X = set.state;
  X[victim * state::block + state::element] = std::numeric_limits<double>::max();
  model->rhs(set.view(), X.data(), rate.data());
  EXPECT_NE(model->trouble().criterion, "non-finite state");
}

TEST(HybridModel, EntropyProductionIsNonNegative) {
  Scene s = impact_scene({});
  perturb(s.set, *s.model, 5);
  std::vector<double> rate(s.set.state.size());
  ASSERT_TRUE(s.model->rhs(s.set.view(), s.set.state.data(), rate.data()));
  double total = 0;
  for (std::size_t i = 0; i < s.set.size(); ++i) total += rate[i * state::block + state::entropy];
  EXPECT_GT(total, 0);
}

TEST(HybridModel, PairForcesConserveLinearAndAngularMomentum) {
  Scene s = impact_scene({});
  perturb(s.set, *s.model, 3);
  std::vector<double> rate(s.set.state.size());
  ASSERT_TRUE(s.model->rhs(s.set.view(), s.set.state.data(), rate.data()));
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero(), scale = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < s.set.size(); ++i) {
    Eigen::Map<const Eigen::Vector3d> c(&s.set.state[i * state::block + state::c]);
    Eigen::Map<const Eigen::Vector3d> f(&rate[i * state::block + state::p]);
    force += f;
    torque += c.cross(f);
    scale += f.cwiseAbs();
  }
  EXPECT_LT(force.norm(), 1e-13 * scale.norm());
  EXPECT_LT(torque.norm(), 1e-13 * scale.norm() * 0.3);
}

TEST(HybridModel, GalileanInvariance) {
  Scene s = impact_scene({});
  perturb(s.set, *s.model, 9);
  std::vector<double> rate(s.set.state.size()), moving_rate(s.set.state.size());
  ASSERT_TRUE(s.model->rhs(s.set.view(), s.set.state.data(), rate.data()));
  ParticleSet moving = s.set;
  const Eigen::Vector3d V(0.7, -0.4, 0.25);  // cm/us
  for (std::size_t i = 0; i < moving.size(); ++i)
    for (int d = 0; d < 3; ++d) moving.state[i * state::block + state::p + d] += moving.mass[i] * V[d];
  s.model->invalidate_neighbours();
  ASSERT_TRUE(s.model->rhs(moving.view(), moving.state.data(), moving_rate.data()));
  for (std::size_t i = 0; i < s.set.size(); ++i)
    for (int k = 0; k < state::block; ++k) {
      const double expect = rate[i * state::block + k] + (k < 3 ? V[k] : 0.0);
      EXPECT_NEAR(moving_rate[i * state::block + k], expect, 1e-9 * (std::abs(expect) + 1e-30) + 1e-300)
          << "particle " << i << " component " << k;
    }
}

// The half model (plane x = 0) gives every particle the force of the full model, with and
// without strength elements.
class HalfModel : public ::testing::TestWithParam<bool> {};
TEST_P(HalfModel, MatchesFullModel) {
  auto full = make_model({builtin("al6061t6")});
  auto half = make_model({builtin("al6061t6")}, {{0, 0.0, 1}});
  std::vector<BodySpec> bodies = {sphere("ball", 0.2, {0, 0, 0}, 0.025, 0)};
  bodies[0].strength = GetParam();
  ParticleSet fs = build_particles(bodies, *full, nullptr);
  ParticleSet hs = build_particles(bodies, *half, nullptr);
  // Perturb the half model, then mirror the perturbation into the full model.
  perturb(hs, *half, 21);
  std::map<std::tuple<long, long, long>, std::size_t> index;
  auto key = [](const double* c) {
    return std::make_tuple(std::lround(c[0] * 1e6), std::lround(c[1] * 1e6), std::lround(c[2] * 1e6));
  };
  ParticleSet reference = build_particles(bodies, *half, nullptr);  // unperturbed positions, as keys
  for (std::size_t i = 0; i < fs.size(); ++i) index[key(&fs.state[i * state::block])] = i;
  std::vector<std::size_t> partner(hs.size());
  for (std::size_t i = 0; i < hs.size(); ++i) {
    double c[3];
    for (int d = 0; d < 3; ++d) c[d] = reference.state[i * state::block + d];
    partner[i] = index.at(key(c));
    const double* h = &hs.state[i * state::block];
    double* f = &fs.state[partner[i] * state::block];
    for (int k = 0; k < state::block; ++k) f[k] = h[k];
    if (c[0] > 0) {  // its mirror image in the full model
      c[0] = -c[0];
      double* g = &fs.state[index.at(key(c)) * state::block];
      for (int k = 0; k < state::block; ++k) g[k] = h[k];
      g[state::c] = -h[state::c];
      g[state::p] = -h[state::p];
    }
  }
  std::vector<double> fr(fs.state.size()), hr(hs.state.size());
  ASSERT_TRUE(full->rhs(fs.view(), fs.state.data(), fr.data()));
  ASSERT_TRUE(half->rhs(hs.view(), hs.state.data(), hr.data()));
  // Round-off is judged against the typical size of each component (forces normal to the
  // plane on on-plane particles cancel in the full model only to round-off).
  double typical[state::block] = {0};
  for (std::size_t i = 0; i < fs.size(); ++i)
    for (int k = 0; k < state::block; ++k) typical[k] = std::max(typical[k], std::abs(fr[i * state::block + k]));
  for (std::size_t i = 0; i < hs.size(); ++i)
    for (int k = 0; k < state::block; ++k) {
      const double a = hr[i * state::block + k], b = fr[partner[i] * state::block + k];
      EXPECT_NEAR(a, b, 1e-10 * typical[k]) << "particle " << i << " component " << k;
    }
  // Totals of the mirrored system are the full model's.
  const EnergyBalance eh = half->balance(hs.view(), hs.state.data());
  const EnergyBalance ef = full->balance(fs.view(), fs.state.data());
  EXPECT_NEAR(eh.total(), ef.total(), 1e-12 * std::abs(ef.total()));
  EXPECT_NEAR(eh.mass, ef.mass, 1e-12 * ef.mass);
  EXPECT_NEAR(eh.entropy, ef.entropy, 1e-12 * ef.entropy);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(eh.momentum[d], ef.momentum[d], 1e-12 * ef.mass);
  if (GetParam()) {
    EXPECT_GT(ef.elastic, 0);
    EXPECT_NEAR(eh.elastic, ef.elastic, 1e-12 * ef.elastic);
  }
}
INSTANTIATE_TEST_SUITE_P(WithAndWithoutElements, HalfModel, ::testing::Bool());

// Explicit RK2 (Heun) on the model, as TS rk 2a does.
void rk2_steps(HybridModel& model, ParticleSet& set, int steps, double cfl, double* max_speed) {
  std::vector<double> k1(set.state.size()), k2(set.state.size()), stage(set.state.size());
  const ParticleView v = set.view();
  *max_speed = 0;
  for (int n = 0; n < steps; ++n) {
    ASSERT_TRUE(model.rhs(v, set.state.data(), k1.data()));
    const double dt = cfl * model.characteristic_time();
    for (std::size_t k = 0; k < stage.size(); ++k) stage[k] = set.state[k] + dt * k1[k];
    ASSERT_TRUE(model.rhs(v, stage.data(), k2.data()));
    for (std::size_t k = 0; k < stage.size(); ++k) set.state[k] += 0.5 * dt * (k1[k] + k2[k]);
    for (std::size_t i = 0; i < set.size(); ++i) {
      Eigen::Map<const Eigen::Vector3d> p(&set.state[i * state::block + state::p]);
      *max_speed = std::max(*max_speed, p.norm() / set.mass[i]);
    }
  }
}

TEST(HybridModel, BodyInItsReferenceStateStaysAtRest) {
  auto model = make_model({builtin("al6061t6")});
  ParticleSet set = build_particles({box("block", {0.2, 0.16, 0.12}, {0.01, 0, 0}, 0.02, 0),
                                     sphere("ball", 0.2, {0, 0, 0.5}, 0.02, 0)},
                                    *model, nullptr);
  double vmax = 0;
  rk2_steps(*model, set, 1000, 0.3, &vmax);
  const double c0 = model->materials()[0].material.c0;
  EXPECT_LT(vmax, 1e-8 * c0) << "max speed " << vmax * units::velocity_to_km_per_s << " km/s";
  // And the test can fail: the report's xi = 0.9 pre-stresses the same body, which then moves.
  PairCoefficients report;
  report.contact_xi = 0.9;
  auto prestressed = make_model({builtin("al6061t6")}, {}, report);
  ParticleSet set2 = build_particles({box("block", {0.2, 0.16, 0.12}, {0.01, 0, 0}, 0.02, 0)}, *prestressed, nullptr);
  rk2_steps(*prestressed, set2, 50, 0.3, &vmax);
  EXPECT_GT(vmax, 1e-6 * c0);
}

// Composite bulk modulus (method.md §10): a block confined by mirror planes on all six sides,
// compressed isotropically by strain eps, relaxes its stretch to equilibrium; the stored
// energy per volume 1/2 K (dV/V)^2 gives K.
double confined_energy(const Material& mat, PairCoefficients coef, double a, int cells, double eps,
                       bool strength = false, double bulk_coefficient = 100.0, bool bonded = true) {
  const double L = cells * a;
  std::vector<SymmetryPlane> planes;
  for (int d = 0; d < 3; ++d) {
    planes.push_back({d, 0.0, 1});
    planes.push_back({d, L * (1 - eps), -1});
  }
  if (coef.contact_xi == 0) coef.contact_xi = touching_contact_factor();
  // Build on the reference lattice, then compress positions.
  auto reference = make_model({mat}, [&] {
    std::vector<SymmetryPlane> p;
    for (int d = 0; d < 3; ++d) {
      p.push_back({d, 0.0, 1});
      p.push_back({d, L, -1});
    }
    return p;
  }(), coef);
  BodySpec block = box("block", {L, L, L}, {L / 2, L / 2, L / 2}, a, 0);
  block.strength = strength;
  ParticleSet set = build_particles({block}, *reference, nullptr);
  std::vector<MaterialModel> mm;
  mm.emplace_back(mat);
  ModelSettings settings;
  settings.pair = coef;
  settings.element_bulk_coefficient = bulk_coefficient;
  settings.bonded = bonded;
  auto model = std::make_unique<HybridModel>(std::move(mm), settings, MirrorImages(planes));
  // Flags refer to plane order (lower x, upper x, lower y, ...): same order in both models.
  for (std::size_t i = 0; i < set.size(); ++i)
    for (int d = 0; d < 3; ++d) set.state[i * state::block + d] *= 1 - eps;
  // The stretches relax to where the generalized force on every F vanishes (positions held by
  // the confinement): first one common F by bisection, then each particle by a damped Jacobi
  // iteration (the corners and body centres of elements couple to the tension term unequally).
  std::vector<double> rate(set.state.size());
  auto evaluate = [&] { model->rhs(set.view(), set.state.data(), rate.data()); };
  auto force_on_stretch = [&](double F) {
    for (std::size_t i = 0; i < set.size(); ++i) set.state[i * state::block + state::stretch] = F;
    evaluate();
    return rate[state::H];
  };
  double lo = 0.9, hi = 1.1;
  EXPECT_GT(force_on_stretch(lo), 0);
  EXPECT_LT(force_on_stretch(hi), 0);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (force_on_stretch(mid) > 0 ? lo : hi) = mid;
  }
  force_on_stretch(0.5 * (lo + hi));
  const double V0 = reference_volume(set.h0[0]);
  const double K = mat.rho0 * mat.c0 * mat.c0;
  const double h0 = set.h0[0], A0 = pi * h0 * h0;
  const double k_contact = coef.contact_stiffness * K * A0 * A0 / V0;  // >= a pair's k
  // A bound on each particle's stretch stiffness (EOS, its 8 contacts and their neighbours,
  // its sub-elements: 9/2 c K V0 for a body centre), so that the iteration contracts.
  const double k_bound = 9 * K * V0 + 16 * k_contact * coef.contact_xi * coef.contact_xi * h0 * h0 +
                         (strength ? 4.5 * bulk_coefficient * K * V0 : 0.0);
  const double scale = 3 * V0 * K * std::abs(eps);
  double worst = 0;
  for (int it = 0; it < 20000; ++it) {
    worst = 0;
    for (std::size_t i = 0; i < set.size(); ++i) worst = std::max(worst, std::abs(rate[i * state::block + state::H]));
    if (worst < 1e-9 * scale) break;
    for (std::size_t i = 0; i < set.size(); ++i)
      set.state[i * state::block + state::stretch] += rate[i * state::block + state::H] / k_bound;
    evaluate();
  }
  EXPECT_LT(worst, 1e-9 * scale);
  const EnergyBalance b = model->balance(set.view(), set.state.data());
  return b.total() / (L * L * L);  // per reference volume
}

// With elements the sub-element volumetric term carries an isotropic expansion (method.md §10).
// theta weights each particle by the mass it has inside the sub-element (body centre 1/2, corners
// 1/8 each), so every particle relaxes to the same stretch and the term (modulus c K) and the
// particle EOS act as two springs in series: K c / (1 + c), the method note's 0.5 K for eq. 3's
// c = 1. (Whole-particle mass weights would load the corners 4x: K c / (1 + 1.36 c).) The
// bonded default (two-sided, c = 100) gives the same in compression, where the report's
// tension-only term leaves compression to the contact lattice (0.976 K with c3 = 100).
TEST(HybridModel, CompositeBulkModulusWithElements) {
  const double eps = 2e-4;
  const Material mat = builtin("al6061t6");
  const double K = mat.rho0 * mat.c0 * mat.c0;
  const double dv_tension = std::pow(1 + eps, 3) - 1, dv_compression = 1 - std::pow(1 - eps, 3);
  for (double c : {1.0, 10.0}) {
    const double K_tension = 2 * confined_energy(mat, PairCoefficients{}, 0.02, 3, -eps, true, c, false) /
                             (dv_tension * dv_tension);
    std::printf("tension-only term, c = %g: K_eff/K in tension = %.4f\n", c, K_tension / K);
    EXPECT_NEAR(K_tension / K, c / (1 + c), 0.005);
  }
  const double K_report_compression =
      2 * confined_energy(mat, PairCoefficients{}, 0.02, 3, eps, true, 1.0, false) / (dv_compression * dv_compression);
  std::printf("tension-only term: K_eff/K in compression = %.4f\n", K_report_compression / K);
  EXPECT_NEAR(K_report_compression / K, 0.976, 0.01);
  const double c = ModelSettings{}.element_bulk_coefficient;
  const double K_tension = 2 * confined_energy(mat, PairCoefficients{}, 0.02, 3, -eps, true) / (dv_tension * dv_tension);
  const double K_compression =
      2 * confined_energy(mat, PairCoefficients{}, 0.02, 3, eps, true) / (dv_compression * dv_compression);
  std::printf("bonded, c = %g: K_eff/K in tension %.4f, in compression %.4f\n", c, K_tension / K, K_compression / K);
  EXPECT_NEAR(K_tension / K, c / (1 + c), 0.005);
  EXPECT_NEAR(K_compression / K, c / (1 + c), 0.005);
}

// Shear moduli of the BCC lattice from the energy of a homogeneous shear of a whole block:
// the one-sided nearest-neighbour penalty gives C44 = (c3 xi^2 / 4) K (half the bonds press,
// half open) and no tetragonal stiffness C'. Elements add exactly mu to both; bonded elements
// also switch off the penalty between the particles they bind, which leaves the isotropic mu.
TEST(HybridModel, LatticeShearModuli) {
  const Material mat = builtin("al6061t6");
  const double K = mat.rho0 * mat.c0 * mat.c0, mu = mat.G0;
  const double xi = touching_contact_factor(), c3 = PairCoefficients{}.contact_stiffness;
  const double C44_lattice = c3 * xi * xi / 4 * K;
  struct Case {
    const char* name;
    bool strength, bonded;
    double C44, Cprime;
  };
  for (const Case& cs : {Case{"particles only", false, true, C44_lattice, 0.0},
                         Case{"tension-only elements", true, false, C44_lattice + mu, mu},
                         Case{"bonded elements", true, true, mu, mu}}) {
    ModelSettings settings;
    settings.bonded = cs.bonded;
    const auto model = make_model({mat}, {}, PairCoefficients{}, settings);
    BodySpec b = box("block", {0.2, 0.2, 0.2}, {0, 0, 0}, 0.02, 0);
    b.strength = cs.strength;
    const ParticleSet set = build_particles({b}, *model, nullptr);
    const double g = 1e-4, V = 0.2 * 0.2 * 0.2;
    auto energy = [&](bool simple_shear) {
      ParticleSet s = set;
      for (std::size_t i = 0; i < s.size(); ++i) {
        double* x = &s.state[i * state::block];
        if (simple_shear) x[0] += g * x[2];
        else {
          x[0] *= 1 + g;
          x[1] /= 1 + g;
        }
      }
      return model->balance(s.view(), s.state.data()).total();
    };
    const double C44 = 2 * energy(true) / (V * g * g);        // W = 1/2 C44 gamma^2 V
    const double Cprime = energy(false) / (2 * V * g * g);    // W = 2 C' g^2 V
    std::printf("%s: C44 = %.4f K, C' = %.4f K (mu = %.4f K)\n", cs.name, C44 / K, Cprime / K, mu / K);
    // The block's surface cells lack some elements and bonds: a few per cent.
    EXPECT_NEAR(C44, cs.C44, 0.01 * cs.C44) << cs.name;
    EXPECT_NEAR(Cprime, cs.Cprime, 0.01 * mu) << cs.name;
  }
}

TEST(HybridModel, CompositeBulkModulusInCompression) {
  const double eps = 2e-4;
  const double dv = 1 - std::pow(1 - eps, 3);
  for (const char* name : {"al6061t6", "cu_ofhc"}) {
    const Material mat = builtin(name);
    const double K = mat.rho0 * mat.c0 * mat.c0;
    const double energy = confined_energy(mat, PairCoefficients{}, 0.02, 3, eps);
    const double K_eff = 2 * energy / (dv * dv);
    std::printf("%s: composite bulk modulus in compression K_eff/K = %.4f\n", name, K_eff / K);
    EXPECT_NEAR(K_eff / K, 1.0, 0.03) << name << ": K_eff/K = " << K_eff / K;
    // The report's coefficients give the method note's 0.28 (series, c3 = 1, xi touching).
    PairCoefficients report;
    report.contact_stiffness = 1;
    report.stiffening = false;
    const double K_report = 2 * confined_energy(mat, report, 0.02, 3, eps) / (dv * dv);
    const double xi2 = std::pow(touching_contact_factor(), 2);
    EXPECT_NEAR(K_report / K, xi2 / (2 + xi2), 0.01) << name << ": report's K_eff/K = " << K_report / K;
  }
}

}  // namespace
}  // namespace kessler
