// Strength elements in motion: an elastic block shaken by random small velocities keeps its
// total energy, and its hourglass modes stay bounded (method.md §2).
#include <array>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "kessler/hybrid_model.hpp"
#include "kessler/scene.hpp"

namespace kessler {
namespace {

// Local index of each particle id (-1 for ids not in the set).
std::vector<int> local_of_id(const ParticleSet& set) {
  int max_id = 0;
  for (std::size_t i = 0; i < set.size(); ++i) max_id = std::max(max_id, set.id[i]);
  std::vector<int> local(max_id + 1, -1);
  for (std::size_t i = 0; i < set.size(); ++i) local[set.id[i]] = static_cast<int>(i);
  return local;
}

// Hourglass amplitude of the elements: corner displacements projected on the four hourglass
// base vectors xi eta, eta zeta, zeta xi, xi eta zeta (orthogonal to every linear field on
// the reference cube), summed in square over elements and components.
double hourglass_measure(const ParticleSet& set, const ParticleSet& reference) {
  const std::vector<int> local = local_of_id(set);
  double sum = 0;
  for (std::size_t e = 0; e < set.size(); ++e) {
    if (!(set.flags[e] & flag::has_element)) continue;
    for (int h = 0; h < 4; ++h)
      for (int d = 0; d < 3; ++d) {
        double q = 0;
        for (int a = 0; a < 8; ++a) {
          const double xi = (a & 1) ? 1 : -1, eta = (a & 2) ? 1 : -1, zeta = (a & 4) ? 1 : -1;
          const double base = h == 0 ? xi * eta : h == 1 ? eta * zeta : h == 2 ? zeta * xi : xi * eta * zeta;
          const int k = local[set.corners[8 * e + a]];
          q += base * (set.state[k * state::block + state::c + d] - reference.state[k * state::block + state::c + d]);
        }
        sum += q * q / 64;
      }
  }
  return sum;
}

// A 4 x 4 x 4-cell aluminium block with strength elements.
BodySpec strength_block() {
  BodySpec block;
  block.geometry.name = "block";
  block.geometry.shape = "box";
  block.geometry.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  block.geometry.spacing = 0.025;
  block.strength = true;
  return block;
}

struct ShakeRun {
  double energy_drift = 0;    // max |E - E0| / E0
  double hourglass_early = 0; // max hourglass measure over the first quarter
  double hourglass_late = 0;  // max over the last quarter
};

ShakeRun shake(Quadrature quadrature, int steps) {
  std::vector<MaterialModel> mm;
  mm.emplace_back(builtin_material("al6061t6"));
  ModelSettings settings;
  settings.pair.contact_xi = touching_contact_factor();
  settings.quadrature = quadrature;
  HybridModel model(std::move(mm), settings, MirrorImages());
  const BodySpec block = strength_block();
  ParticleSet set = build_particles({block}, model, nullptr);
  const ParticleSet reference = set;
  std::mt19937 gen(3);
  std::normal_distribution<double> n(0, 1);
  const double v = 1e-4 * model.materials()[0].material.c0;  // ~0.5 m/s: elastic
  for (std::size_t i = 0; i < set.size(); ++i)
    for (int d = 0; d < 3; ++d) set.state[i * state::block + state::p + d] = set.mass[i] * v * n(gen);
  const ParticleView view = set.view();
  const double E0 = model.balance(view, set.state.data()).total();
  std::vector<double> k1(set.state.size()), k2(set.state.size()), stage(set.state.size());
  ShakeRun run;
  for (int s = 0; s < steps; ++s) {
    EXPECT_TRUE(model.rhs(view, set.state.data(), k1.data()));
    const double dt = 0.3 * model.characteristic_time();
    for (std::size_t k = 0; k < stage.size(); ++k) stage[k] = set.state[k] + dt * k1[k];
    EXPECT_TRUE(model.rhs(view, stage.data(), k2.data()));
    for (std::size_t k = 0; k < stage.size(); ++k) set.state[k] += 0.5 * dt * (k1[k] + k2[k]);
    if (s % 100 == 0 || s == steps - 1) {
      const double E = model.balance(view, set.state.data()).total();
      run.energy_drift = std::max(run.energy_drift, std::abs(E - E0) / E0);
      const double hg = hourglass_measure(set, reference);
      if (s < steps / 4) run.hourglass_early = std::max(run.hourglass_early, hg);
      if (s >= 3 * steps / 4) run.hourglass_late = std::max(run.hourglass_late, hg);
    }
  }
  return run;
}

TEST(StrengthDynamics, ShakenElasticBlockKeepsEnergyAndBoundedHourglassModes) {
  const ShakeRun full = shake(Quadrature::full, 20000);
  std::printf("full quadrature: energy drift %.3e, hourglass measure early %.3e late %.3e (cm^2)\n",
              full.energy_drift, full.hourglass_early, full.hourglass_late);
  EXPECT_LT(full.energy_drift, 0.01);
  EXPECT_GT(full.hourglass_early, 0);
  // Not growing: the late hourglass amplitude is below the early one.
  EXPECT_LT(full.hourglass_late, full.hourglass_early);
  const ShakeRun one = shake(Quadrature::centroid, 20000);
  std::printf("centroid quadrature: energy drift %.3e, hourglass measure early %.3e late %.3e (cm^2)\n",
              one.energy_drift, one.hourglass_early, one.hourglass_late);
  // The measure sees hourglassing: the one-point rule, whose hourglass modes cost no
  // deviatoric energy, ends with far more of it, and growing.
  EXPECT_GT(one.hourglass_late, 10 * full.hourglass_late);
  EXPECT_GT(one.hourglass_late, one.hourglass_early);
  // Stabilized (one point plus 0.1 of the full rule): the hourglass modes are softer than with
  // full quadrature, but bounded.
  const ShakeRun stabilized = shake(Quadrature::stabilized, 20000);
  std::printf("stabilized quadrature: energy drift %.3e, hourglass measure early %.3e late %.3e (cm^2)\n",
              stabilized.energy_drift, stabilized.hourglass_early, stabilized.hourglass_late);
  EXPECT_LT(stabilized.energy_drift, 0.01);
  EXPECT_LT(stabilized.hourglass_late, stabilized.hourglass_early);
  EXPECT_LT(stabilized.hourglass_late, 0.1 * one.hourglass_late);
}

// The once-per-step updates move stored element energy into entropy without changing the
// total: plastic flow of a sheared block, then damage growth to erosion.
TEST(StrengthDynamics, PlasticFlowAndDamageKeepTotalEnergy) {
  Material al = builtin_material("al6061t6");
  al.Y0 = 0.05 * al.Y0;  // weak, so that a 2 % shear yields
  std::vector<MaterialModel> mm;
  mm.emplace_back(al);
  mm[0].yield = make_yield_model("report", al);
  mm[0].failure = default_failure_parameters(al);
  for (bool planes : {false, true}) {
    SCOPED_TRACE(planes ? "half model" : "full model");
    ModelSettings settings;
    settings.pair.contact_xi = touching_contact_factor();
    std::vector<MaterialModel> copy = mm;
    HybridModel model(std::move(copy), settings,
                     planes ? MirrorImages({{0, 0.0, 1}}) : MirrorImages());
    const BodySpec block = strength_block();
    ParticleSet set = build_particles({block}, model, nullptr);
    for (std::size_t i = 0; i < set.size(); ++i) {  // pure shear: x stretched, y squeezed
      set.state[i * state::block + 0] *= 1.02;
      set.state[i * state::block + 1] /= 1.02;
    }
    const ParticleView view = set.view();
    const EnergyBalance b0 = model.balance(view, set.state.data());
    ASSERT_GT(b0.elastic, 0);
    const ElementUpdate u = model.update_elements(view, set.state.data(), 1e-4);
    const EnergyBalance b1 = model.balance(view, set.state.data());
    EXPECT_GT(u.yielded, 0u);
    EXPECT_GT(u.plastic_work, 0.1 * b0.elastic);
    EXPECT_LT(b1.elastic, b0.elastic);
    EXPECT_NEAR(b1.total(), b0.total(), 1e-12 * b0.total());
    // dS = integral of dW / theta from 300 K up: a little below dW / 300 K as the particles warm.
    EXPECT_LE(b1.entropy - b0.entropy, u.plastic_work / 300.0);
    EXPECT_GT(b1.entropy - b0.entropy, 0.9 * u.plastic_work / 300.0);
    double eps_max = 0;
    for (std::size_t i = 0; i < set.size(); ++i)
      eps_max = std::max(eps_max, set.state[i * state::block + state::effective_plastic_strain]);
    EXPECT_GT(eps_max, 0);
  }
  // Damage: fail every element at once (failure strain 0 is exceeded by any flow), ten steps of
  // omega = 0.1 erode them all; the energy they held goes to entropy.
  mm[0].failure.failure_plastic_strain = 0;
  // The 2 % stretch also exceeds the unweakened metal's deviatoric-eigenvalue limit: only the
  // strain criterion stays on, so each failure has one known cause.
  mm[0].failure.max_deviatoric_eigenvalue = FailureParameters::off;
  mm[0].failure.failure_shear_stress = FailureParameters::off;
  ModelSettings settings;
  settings.pair.contact_xi = touching_contact_factor();
  HybridModel model(std::move(mm), settings, MirrorImages());
  const BodySpec block = strength_block();
  ParticleSet set = build_particles({block}, model, nullptr);
  for (std::size_t i = 0; i < set.size(); ++i) set.state[i * state::block + 0] *= 1.02;
  const ParticleView view = set.view();
  const EnergyBalance b0 = model.balance(view, set.state.data());
  std::size_t eroded = 0;
  std::array<std::size_t, failure_mode_count> failed{};
  for (int step = 0; step < 11; ++step) {
    const ElementUpdate u = model.update_elements(view, set.state.data(), 1e-4);
    eroded += u.eroded;
    for (const auto& body : u.failed)
      for (int k = 0; k < failure_mode_count; ++k) failed[k] += body[k];
    if (step == 0) EXPECT_EQ(u.failed.size(), 1u);  // one body
  }
  // Each element began to fail once, in the first step, and by the plastic-strain criterion only.
  for (int k = 0; k < failure_mode_count; ++k) {
    SCOPED_TRACE(failure_mode_name(k));
    EXPECT_EQ(failed[k], (1u << k) == failure_plastic_strain ? b0.elements : 0u);
  }
  const EnergyBalance b1 = model.balance(view, set.state.data());
  EXPECT_EQ(b1.elements, 0u);
  EXPECT_EQ(eroded, b0.elements);
  EXPECT_EQ(b1.elastic, 0);
  EXPECT_NEAR(b1.total(), b0.total(), 1e-12 * b0.total());
  EXPECT_GT(b1.entropy, b0.entropy);
}


// Bonded al6061t6 elements at 5 % of its yield stress (a few % of strain yields them), failing at
// the given plastic strain.
HybridModel weak_aluminium_model(double failure_plastic_strain, MirrorImages mirrors) {
  Material al = builtin_material("al6061t6");
  al.Y0 = 0.05 * al.Y0;
  std::vector<MaterialModel> mm;
  mm.emplace_back(al);
  mm[0].yield = make_yield_model("report", al);
  mm[0].failure = default_failure_parameters(al);
  mm[0].failure.failure_plastic_strain = failure_plastic_strain;
  ModelSettings settings;
  settings.pair.contact_xi = touching_contact_factor();
  return HybridModel(std::move(mm), settings, std::move(mirrors));
}

// The strength block with its positions scaled by `squeeze` along x.
ParticleSet squeezed_block(HybridModel& model, double squeeze) {
  ParticleSet set = build_particles({strength_block()}, model, nullptr);
  for (std::size_t i = 0; i < set.size(); ++i) set.state[i * state::block + 0] *= squeeze;
  return set;
}

// `steps` element updates at fixed positions; the counts summed.
ElementUpdate hold(HybridModel& model, ParticleSet& set, int steps) {
  ElementUpdate sum;
  const ParticleView view = set.view();
  for (int step = 0; step < steps; ++step) {
    const ElementUpdate u = model.update_elements(view, set.state.data(), 1e-4);
    sum.eroded += u.eroded;
    sum.graced += u.graced;
    sum.released += u.released;
  }
  return sum;
}

// Erosion of a compressed lattice: its second neighbours are within contact reach, so the
// contacts erosion opens hold more energy than the damage releases. Erosion completes all the
// same, those pairs stay out of contact (grace) and no energy appears; once the particles have
// separated their grace ends.
TEST(StrengthDynamics, ErosionThatCannotPayKeepsOpenedPairsOutOfContactUntilTheySeparate) {
  HybridModel model = weak_aluminium_model(0.0, MirrorImages());
  ParticleSet set = squeezed_block(model, 0.75);  // second neighbours at 0.75 a
  const ParticleView view = set.view();
  const EnergyBalance b0 = model.balance(view, set.state.data());
  const ElementUpdate held = hold(model, set, 11);
  const std::size_t eroded = held.eroded, graced = held.graced;
  const EnergyBalance b1 = model.balance(view, set.state.data());
  std::printf("eroded %zu of %zu elements, %zu pairs in grace, contact energy %.3e -> %.3e\n", eroded, b0.elements,
              graced, b0.contact, b1.contact);
  EXPECT_EQ(eroded, b0.elements);
  EXPECT_GT(graced, 0u);
  EXPECT_EQ(model.grace_count(), graced);
  EXPECT_NEAR(b1.total(), b0.total(), 1e-12 * b0.total());
  // Pulled apart to twice the spacing along x, no pair is in contact: the next step ends every grace.
  for (std::size_t i = 0; i < set.size(); ++i) set.state[i * state::block + 0] *= 2.0 / 0.75;
  model.update_elements(view, set.state.data(), 1e-4);
  EXPECT_EQ(model.grace_count(), 0u);
}

// An eroded element waits to release its particles until its stored energy covers the contact
// energy of its corner-centre pairs, images across a symmetry plane included; then no energy
// appears. A half model of the compressed, eroding block of the test above, held for 40 steps.
TEST(StrengthDynamics, ReleaseOfErodedElementsAtASymmetryPlaneKeepsEnergy) {
  for (double squeeze : {0.75, 0.85}) {
    SCOPED_TRACE("squeezed to " + std::to_string(squeeze));
    HybridModel model = weak_aluminium_model(0.0, MirrorImages({{0, 0.0, 1}}));
    ParticleSet set = squeezed_block(model, squeeze);
    const ParticleView view = set.view();
    const EnergyBalance b0 = model.balance(view, set.state.data());
    const ElementUpdate held = hold(model, set, 40);
    const std::size_t eroded = held.eroded, released = held.released;
    const EnergyBalance b1 = model.balance(view, set.state.data());
    std::printf("squeezed %.2f: %zu of %zu elements eroded, %zu released, contact %.3e -> %.3e\n", squeeze, eroded,
                b0.elements, released, b0.contact, b1.contact);
    EXPECT_EQ(eroded, b0.elements);
    EXPECT_GT(released, 0u);
    EXPECT_NEAR(b1.total(), b0.total(), 1e-12 * b0.total());
  }
}

// A fully damaged element in tension stores nothing, so a corner that overlaps its body centre
// keeps it waiting. Stretched so far that its compressive term would be far stiffer than the
// stable step counts (volume_stiffening > 4), it releases at once instead, the overlapping pair
// out of contact (grace), and no energy appears. Mildly expanded, it waits.
TEST(StrengthDynamics, AStretchedErodedElementReleasesAtOnceWithItsOverlapInGrace) {
  for (double scale : {1.1, 3.0}) {
    SCOPED_TRACE("expanded by " + std::to_string(scale));
    HybridModel model = weak_aluminium_model(0.5, MirrorImages());
    const BodySpec block = strength_block();
    ParticleSet set = build_particles({block}, model, nullptr);
    const std::vector<int> local = local_of_id(set);
    std::size_t e = set.size();  // the element nearest the block's centre
    double nearest = HUGE_VAL;
    for (std::size_t i = 0; i < set.size(); ++i) {
      double* s = set.state.data() + i * state::block;
      for (int d = 0; d < 3; ++d) s[state::c + d] *= scale;
      if (!(set.flags[i] & flag::has_element)) continue;
      s[state::deviatoric_damage] = s[state::normal_damage] = 1;  // eroded, waiting to release
      const double r = Eigen::Vector3d(s[0], s[1], s[2]).norm();
      if (r < nearest) nearest = r, e = i;
    }
    ASSERT_LT(e, set.size());
    // Its corner 0 moved to 0.8 of the reference nearest-neighbour distance from it: in contact.
    const int k = local[set.corners[8 * e]];
    double* xb = set.state.data() + e * state::block;
    double* xk = set.state.data() + static_cast<std::size_t>(k) * state::block;
    const Eigen::Vector3d towards = (Eigen::Vector3d(xk[0], xk[1], xk[2]) - Eigen::Vector3d(xb[0], xb[1], xb[2])).normalized();
    for (int d = 0; d < 3; ++d) xk[d] = xb[d] + 0.8 * std::sqrt(3.0) / 2 * block.geometry.spacing * towards[d];
    const ParticleView view = set.view();
    const EnergyBalance b0 = model.balance(view, set.state.data());
    ASSERT_GT(b0.elements, 0u);
    const ElementUpdate u = model.update_elements(view, set.state.data(), 1e-4);
    const EnergyBalance b1 = model.balance(view, set.state.data());
    std::printf("expanded %.1f: %zu of %zu eroded elements released, %zu pairs in grace, contact %.3e -> %.3e\n", scale,
                u.released, b0.elements, model.grace_count(), b0.contact, b1.contact);
    if (scale > 2) {
      EXPECT_EQ(u.released, b0.elements);
      EXPECT_GT(model.grace_count(), 0u);
    } else {
      EXPECT_EQ(u.released, b0.elements - 1);  // the others have nothing in contact
      EXPECT_EQ(model.grace_count(), 0u);
      EXPECT_EQ(xb[state::bond], 1);
    }
    EXPECT_NEAR(b1.total(), b0.total(), 1e-12 * b0.total());
  }
}

// On many ranks a rank updates the elements that can reach the particles it owns and leaves the
// others to their owners; between steps its ghosts take their owners' state (the halo). A model
// that owns a slab of an eroding, compressed lattice (every element erodes in the same pass, so
// an erosion changes what its neighbour's erosion opens) must then give its owned particles the
// state the model of the whole lattice gives them, bit for bit, step by step.
TEST(StrengthDynamics, AnOwnerOfPartOfTheLatticeUpdatesItsParticlesAsTheWholeDoes) {
  BodySpec block = strength_block();
  block.geometry.size = Eigen::Vector3d(0.2, 0.1, 0.1);  // 8 cells along x
  // The owner holds the two cell columns at low x, or at high x (elements before and after
  // its own in the order of the update); the rest are its ghosts.
  for (const double side : {-1.0, 1.0}) {
    HybridModel whole = weak_aluminium_model(0.0, MirrorImages());
    HybridModel part = weak_aluminium_model(0.0, MirrorImages());
    ParticleSet set = build_particles({block}, whole, nullptr);
    for (std::size_t i = 0; i < set.size(); ++i) set.state[i * state::block + 0] *= 0.75;
    const ParticleView view = set.view();
    std::vector<char> owned(set.size(), 0);
    std::size_t n_owned = 0;
    for (std::size_t i = 0; i < set.size(); ++i)
      n_owned += owned[i] = side * set.state[i * state::block + 0] > 0.75 * 0.05 - 1e-9;
    ParticleView part_view = view;
    part_view.owned = owned.data();
    std::vector<double> X = set.state, Y = set.state;
    std::size_t eroded = 0, eroded_owned = 0, graced = 0, entropy_changed = 0;
    for (int step = 0; step < 12; ++step) {
      const ElementUpdate a = whole.update_elements(view, X.data(), 1e-4);
      const ElementUpdate b = part.update_elements(part_view, Y.data(), 1e-4);
      eroded += a.eroded;
      eroded_owned += b.eroded;
      graced += a.graced;
      for (std::size_t i = 0; i < set.size(); ++i) {
        const double* x = &X[i * state::block];
        double* y = &Y[i * state::block];
        if (owned[i]) {
          ASSERT_EQ(std::memcmp(x, y, sizeof(double) * state::block), 0)
              << "side " << side << ", owned particle " << i << ", step " << step;
          entropy_changed += x[state::entropy] != set.state[i * state::block + state::entropy];
        } else {
          std::memcpy(y, x, sizeof(double) * state::block);  // the halo
        }
      }
      // The forces on the owned particles follow, with the pairs the erosions opened or kept
      // out of contact (grace).
      std::vector<double> dX(X.size()), dY(Y.size());
      ASSERT_TRUE(whole.rhs(view, X.data(), dX.data()));
      ASSERT_TRUE(part.rhs(part_view, Y.data(), dY.data()));
      for (std::size_t i = 0; i < set.size(); ++i)
        if (owned[i])
          ASSERT_EQ(std::memcmp(&dX[i * state::block], &dY[i * state::block], sizeof(double) * state::block), 0)
              << "side " << side << ", rate of owned particle " << i << ", step " << step;
    }
    std::printf("side %+g: %zu of %zu particles owned; eroded %zu (%zu of owned body centres), %zu pairs in grace\n",
                side, n_owned, set.size(), eroded, eroded_owned, graced);
    EXPECT_EQ(eroded, whole.balance(view, set.state.data()).elements);
    EXPECT_GT(eroded_owned, 0u);
    EXPECT_LT(eroded_owned, eroded);
    EXPECT_GT(graced, 0u);
    EXPECT_GT(entropy_changed, 0u);
  }
}

// The first stage of a step reuses the element responses the end-of-step update computed: the
// right-hand side is bit for bit the one a model without them computes, for elements that
// yielded, failed or stayed elastic.
TEST(StrengthDynamics, ReusedElementResponsesGiveTheSameRightHandSide) {
  auto model_of = [] { return weak_aluminium_model(0.005, MirrorImages({{0, 0.0, 1}})); };
  HybridModel cached = model_of();
  const BodySpec block = strength_block();
  ParticleSet set = build_particles({block}, cached, nullptr);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < set.size(); ++i) {  // a shear growing with y, plus noise: some elements yield
    double* q = &set.state[i * state::block];
    q[0] += 0.03 * q[1] * q[1] / 0.1 + 2e-4 * u(gen);
    q[2] += 2e-4 * u(gen);
  }
  const ParticleView view = set.view();
  std::vector<double> reused(set.state.size()), fresh(set.state.size());
  std::size_t yielded = 0, elastic_steps = 0;
  for (int step = 0; step < 3; ++step) {
    const ElementUpdate up = cached.update_elements(view, set.state.data(), 1e-4);
    yielded += up.yielded;
    elastic_steps += up.yielded == 0;
    const std::size_t hits = cached.element_cache_hits();
    ASSERT_TRUE(cached.rhs(view, set.state.data(), reused.data()));
    EXPECT_GT(cached.element_cache_hits(), hits);
    HybridModel reference = model_of();
    ASSERT_TRUE(reference.rhs(view, set.state.data(), fresh.data()));
    EXPECT_EQ(reference.element_cache_hits(), 0u);
    EXPECT_EQ(std::memcmp(reused.data(), fresh.data(), sizeof(double) * fresh.size()), 0) << "step " << step;
  }
  EXPECT_GT(yielded, 0u);
}

// A run continued by a new model from what a checkpoint holds (the state, the neighbour list's
// reference positions and radii, the pairs in grace) goes on bit for bit as the saved model
// does. The run erodes a compressed lattice that cannot pay for the contacts erosion opens, so
// pairs are in grace at the checkpoint: a new model that forgets them does not go on the same.
TEST(StrengthDynamics, RestoredModelContinuesBitForBit) {
  auto model_of = [] { return weak_aluminium_model(0.0, MirrorImages({{1, 0.0, 1}})); };
  HybridModel saved = model_of();
  BodySpec block = strength_block();
  block.geometry.center = Eigen::Vector3d(0, 0.05, 0);
  ParticleSet set = build_particles({block}, saved, nullptr);
  for (std::size_t i = 0; i < set.size(); ++i) set.state[i * state::block + 0] *= 0.82;
  const ParticleView view = set.view();
  auto steps = [&](HybridModel& model, std::vector<double>& X, int count, std::size_t* eroded) {
    std::vector<double> k1(X.size()), k2(X.size()), stage(X.size());
    for (int n = 0; n < count; ++n) {
      ASSERT_TRUE(model.rhs(view, X.data(), k1.data())) << model.trouble().criterion << " " << model.trouble().value;
      const double dt = 0.3 * model.characteristic_time();
      for (std::size_t k = 0; k < X.size(); ++k) stage[k] = X[k] + dt * k1[k];
      ASSERT_TRUE(model.rhs(view, stage.data(), k2.data())) << model.trouble().criterion << " " << model.trouble().value;
      for (std::size_t k = 0; k < X.size(); ++k) X[k] += 0.5 * dt * (k1[k] + k2[k]);
      *eroded += model.update_elements(view, X.data(), dt).eroded;
    }
  };
  std::size_t eroded = 0;
  steps(saved, set.state, 30, &eroded);
  // The checkpoint.
  const std::vector<double> X = set.state;
  std::vector<double> list_xyz, list_h;
  saved.list_reference(&list_xyz, &list_h);
  const auto grace = saved.grace_pairs();
  ASSERT_EQ(list_xyz.size(), 3 * set.size());

  std::vector<double> original = X, restored = X, forgetful = X;
  std::size_t after = 0, after_restored = 0, after_forgetful = 0;
  steps(saved, original, 200, &after);
  HybridModel restarted = model_of();
  restarted.restore_list(view, restored.data(), list_xyz, list_h);
  restarted.restore_grace(grace);
  steps(restarted, restored, 200, &after_restored);
  HybridModel fresh = model_of();
  fresh.restore_list(view, forgetful.data(), list_xyz, list_h);
  steps(fresh, forgetful, 200, &after_forgetful);
  std::printf("eroded %zu of 64 before the checkpoint; %zu pairs in grace there, %zu at the end\n", eroded, grace.size(),
              saved.grace_count());
  EXPECT_GT(grace.size(), 0u);
  EXPECT_EQ(after_restored, after);
  EXPECT_EQ(restarted.grace_pairs(), saved.grace_pairs());
  EXPECT_EQ(std::memcmp(original.data(), restored.data(), sizeof(double) * original.size()), 0);
  EXPECT_NE(std::memcmp(original.data(), forgetful.data(), sizeof(double) * original.size()), 0);
}

}  // namespace
}  // namespace kessler
