// Particle pair interactions (method.md §3 contact term, §6 pair viscosity and conduction).
// Pointwise and PETSc-free: the neighbour loop calls pair_interaction() for every listed pair.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "kessler/particle_state.hpp"

namespace kessler {

struct PairCoefficients {
  double viscosity = 0.01;       // c0, pair viscosity
  double bulk_viscosity = 0.01;  // c1, particle bulk viscosity
  double conduction = 0.1;       // c2, numerical conduction
  double contact_stiffness = 100;// c3, penalty coefficient (calibrated default, method.md §10)
  // c3 of the particles of bodies with strength (0: the same as contact_stiffness). A pair's
  // stiffness is the series (or parallel) connection of its two particles' c3-scaled springs.
  double contact_stiffness_strength = 0;
  double contact_xi = 0;         // xi, contact distance factor (0: touching-at-rest value)
  bool series = true;            // series (12e) or parallel (12f) penalty springs
  bool stiffening = true;        // penalty stiffness follows K(rho) of the particles
  // zeta, damping of a contact (a pair pressed together) as a fraction of its critical damping
  // 2 sqrt(k m_i m_j / (m_i + m_j)), on the normal relative velocity.
  double contact_damping = 0;
  // The damping grows linearly over this fraction of the contact reach, so that its force is
  // continuous where the contact begins: the pairs of a body at rest touch exactly, and with a
  // step at delta = 0 round-off switched the damping on and off (two frames of one collision
  // differed by 3e-8 instead of 1e-11).
  double contact_damping_onset = 1e-3;
  // zeta_t, damping of a pressed contact's tangential relative velocity (fraction of the same
  // critical damping), capped at contact_friction times the pair's normal penalty force (a
  // Coulomb limit, so fast sliding feels friction, not a viscosity that grows with the speed).
  // It acts between particles of different bodies only: two lattices that meet corner on corner
  // are laterally unstable under pressure (a central force on a stacked pair pushes an offset
  // further) and the damper keeps that mode from growing; within a body it would be a shear
  // viscosity on every contact (it damped a standing acoustic wave of a contact lattice by 4x).
  double contact_tangential_damping = 0;
  double contact_friction = 0;
};

// Contact modulus a = K(F) A0^2 / V0 of one particle and its derivative in F.
// With stiffening, K(F) = K0 (rho/rho0)^n = K0 F^(-3n): the penalty then stiffens with the
// EOS so its share of the compliance stays small in strong shocks. The stiffness depends only
// on F, so the contact energy 1/2 k(F_i, F_j) delta^2 stays a potential and its F-gradient
// carries the extra term 1/2 delta^2 dk/dF.
struct ContactModulus {
  double a = 0;
  double da_dF = 0;
  double d2a_dF2 = 0;
};
inline ContactModulus contact_modulus(double K0, double exponent, double h0, double F, bool stiffening) {
  const double A0 = pi * h0 * h0;
  const double base = K0 * A0 * A0 / reference_volume(h0);
  if (!stiffening) return {base, 0.0, 0.0};
  const double a = base * std::pow(F, -3.0 * exponent);
  return {a, -3.0 * exponent * a / F, 3.0 * exponent * (3.0 * exponent + 1.0) * a / (F * F)};
}

// Pair penalty stiffness k_ij and its derivatives in the two moduli.
struct PairStiffness {
  double k, dk_dai, dk_daj, d2k_dai2, d2k_daj2;
};
inline PairStiffness pair_stiffness(double ai, double aj, const PairCoefficients& coef) {
  if (coef.series) {
    const double s = ai + aj, c = coef.contact_stiffness;
    const double k = c * ai * aj / s;
    return {k, c * aj * aj / (s * s), c * ai * ai / (s * s), -2.0 * c * aj * aj / (s * s * s), -2.0 * c * ai * ai / (s * s * s)};
  }
  return {0.5 * coef.contact_stiffness * (ai + aj), 0.5 * coef.contact_stiffness, 0.5 * coef.contact_stiffness, 0.0, 0.0};
}

// What a pair needs of each of its particles, evaluated once per particle per RHS.
struct PairSide {
  double h;          // current radius F h0
  double h0;
  double rho_cs_A;   // rho cs pi h^2, for the viscosity
  double rho_cs_cv_A;// rho cs cv pi h^2, for the conduction
  double theta;      // temperature
  ContactModulus modulus;
  double mass = 0;   // for the contact damping
  int body = -1;     // the tangential contact damping acts between different bodies only
};

struct PairResult {
  Eigen::Vector3d force_i;  // on particle i; particle j gets -force_i
  double stretch_force_i;   // generalized force on F_i (-dE/dF_i)
  double stretch_force_j;
  double dissipation;       // viscous dissipation of the pair, >= 0
  double heat_to_i;         // conducted heat flow from j into i
  double contact_energy;    // 1/2 k delta^2
  double neighbour_stiffness; // k of the pair whether or not it touches now, for the stable step
  // The overlap's terms of d2E/dF^2 on each stretch beyond k (xi h0)^2, in magnitude:
  // 2 delta xi h0 |dk/dF| + 1/2 delta^2 |d2k/dF^2| (stable step: a soft particle deep in contact).
  double stretch_stiffness_i, stretch_stiffness_j;
  double viscosity;         // nu (0 when out of range)
};

// Pair coefficient from the two particles' own (viscosity rho cs A, conductance rho cs cv A):
// their mean, bounded by twice the weaker side's. The bound leaves pairs of like particles alone
// (it acts when one side exceeds three times the other) and keeps a light particle's exchange
// rate with a heavy neighbour at its own rate, c0 cs/h; the plain mean let a gas particle
// against a solid one relax at the solid's rate, faster than the step (method.md §6).
inline double pair_coefficient_mean(double side_i, double side_j) {
  const double mean = 0.5 * (side_i + side_j);
  const double bound = 2.0 * std::min(side_i, side_j);
  return mean < bound ? mean : bound;
}

// Characteristic time of a contact oscillation of frequency omega, damped at zeta (the stable
// step is C times it). RK2 on an oscillation damped at zeta is stable for omega dt < (8 zeta)^(1/3)
// (an undamped one gains energy at every step): 0.19 for the pair viscosity's own zeta of ~1e-3
// at an impact interface, 0.80 at zeta = 0.05. The time, s / omega with
// s = (zeta / 0.05)^(1/3) clamped to [1/2, 1], follows that range: 1/(2 omega) (omega dt = 0.15
// at C = 0.3) up to zeta = 1/160, 1/omega (omega dt = 0.3, 2.7x inside the range) from 0.05.
inline double contact_step_factor(double zeta) {
  const double s = std::cbrt(zeta / 0.05);
  return s < 0.5 ? 0.5 : s > 1 ? 1.0 : s;
}
inline double contact_oscillation_time(double omega, double zeta) { return contact_step_factor(zeta) / omega; }

// Interaction of particles i and j; returns false (and leaves out untouched) when the pair is
// out of range. vi, vj are the centre velocities. contact = false leaves out the penalty (a pair
// an intact element binds); viscosity and conduction still act.
inline bool pair_interaction(const Eigen::Vector3d& ci, const Eigen::Vector3d& cj,
                             const Eigen::Vector3d& vi, const Eigen::Vector3d& vj, const PairSide& a,
                             const PairSide& b, const PairCoefficients& coef, PairResult& out,
                             bool contact = true) {
  const Eigen::Vector3d d = ci - cj;
  const double r2 = d.squaredNorm();
  const double reach = a.h + b.h;
  const double contact_reach = coef.contact_xi * reach;
  const double range = reach > contact_reach ? reach : contact_reach;
  if (r2 >= range * range) return false;
  const double r = std::sqrt(r2);
  // Coincident centres have no normal: no directional force, conduction still acts.
  const Eigen::Vector3d e = r > 1e-12 * reach ? Eigen::Vector3d(d / r) : Eigen::Vector3d::Zero();

  out.force_i.setZero();
  out.stretch_force_i = out.stretch_force_j = 0;
  out.stretch_stiffness_i = out.stretch_stiffness_j = 0;
  out.contact_energy = 0;
  const double delta = contact_reach - r;
  // A bound pair (contact off: most pairs of an intact lattice) skips the penalty altogether.
  const PairStiffness k = contact ? pair_stiffness(a.modulus.a, b.modulus.a, coef) : PairStiffness{0, 0, 0, 0, 0};
  out.neighbour_stiffness = k.k;
  if (contact && delta > 0) {
    out.force_i = (k.k * delta) * e;
    out.contact_energy = 0.5 * k.k * delta * delta;
    out.stretch_force_i = -(k.k * delta * coef.contact_xi * a.h0 + 0.5 * delta * delta * k.dk_dai * a.modulus.da_dF);
    out.stretch_force_j = -(k.k * delta * coef.contact_xi * b.h0 + 0.5 * delta * delta * k.dk_daj * b.modulus.da_dF);
    const double dk_i = k.dk_dai * a.modulus.da_dF, dk_j = k.dk_daj * b.modulus.da_dF;
    const double d2k_i = k.d2k_dai2 * a.modulus.da_dF * a.modulus.da_dF + k.dk_dai * a.modulus.d2a_dF2;
    const double d2k_j = k.d2k_daj2 * b.modulus.da_dF * b.modulus.da_dF + k.dk_daj * b.modulus.d2a_dF2;
    out.stretch_stiffness_i = 2.0 * delta * coef.contact_xi * a.h0 * std::abs(dk_i) + 0.5 * delta * delta * std::abs(d2k_i);
    out.stretch_stiffness_j = 2.0 * delta * coef.contact_xi * b.h0 * std::abs(dk_j) + 0.5 * delta * delta * std::abs(d2k_j);
  }
  out.dissipation = 0;
  out.heat_to_i = 0;
  out.viscosity = 0;
  const double w = (vi - vj).dot(e);  // normal relative velocity, for the dampers below
  const bool tangential = coef.contact_tangential_damping > 0 && a.body != b.body;
  if (contact && delta > 0 && (coef.contact_damping > 0 || tangential)) {
    // Both contact dampers are fractions of the critical damping 2 sqrt(k m_i m_j / (m_i + m_j)),
    // ramped in over the onset.
    const double onset = std::min(1.0, delta / (coef.contact_damping_onset * contact_reach));
    const double root = std::sqrt(k.k * a.mass * b.mass / (a.mass + b.mass));
    if (coef.contact_damping > 0) {
      const double nu = onset * 2.0 * coef.contact_damping * root;
      out.force_i -= (nu * w) * e;
      out.dissipation += nu * w * w;
      out.viscosity += nu;
    }
    if (tangential) {
      const Eigen::Vector3d slip = (vi - vj) - w * e;  // tangential relative velocity
      const double slip2 = slip.squaredNorm();
      double nu = onset * 2.0 * coef.contact_tangential_damping * root;
      const double limit = coef.contact_friction * k.k * delta;  // Coulomb cap on |nu slip|
      if (nu * nu * slip2 > limit * limit) nu = limit / std::sqrt(slip2);
      out.force_i -= nu * slip;
      out.dissipation += nu * slip2;
      out.viscosity += nu;
    }
  }
  if (r <= reach) {
    const double nu = coef.viscosity * pair_coefficient_mean(a.rho_cs_A, b.rho_cs_A);
    out.force_i -= (nu * w) * e;
    out.dissipation += nu * w * w;
    out.viscosity += nu;
    const double R = coef.conduction * pair_coefficient_mean(a.rho_cs_cv_A, b.rho_cs_cv_A);
    out.heat_to_i = R * (b.theta - a.theta);
  }
  return true;
}

}  // namespace kessler
