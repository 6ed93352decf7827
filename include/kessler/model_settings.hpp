// What the particle model is built from (materials and settings), and what it reports to and asks
// of the application (trouble, phases, reductions over the ranks). PETSc-free.
#pragma once
#include <cstddef>
#include <memory>
#include <string>

#include "kessler/element.hpp"
#include "kessler/eos.hpp"
#include "kessler/material.hpp"
#include "kessler/pair_forces.hpp"
#include "kessler/particle_state.hpp"
#include "kessler/plasticity.hpp"

namespace kessler {

// A material as the model uses it: parameters, EOS and the contact modulus law.
struct MaterialModel {
  Material material;
  std::shared_ptr<const Eos> eos;
  double bulk_modulus = 0;   // K0, Mbar
  double modulus_exponent = 0;
  double shear_modulus = 0;  // mu of the element deviatoric term (G0), Mbar
  // Strength beyond elasticity (set for materials of bodies with elements).
  std::shared_ptr<const YieldModel> yield;
  FailureParameters failure;
  explicit MaterialModel(const Material& m);
};

struct ModelSettings {
  PairCoefficients pair;
  double skin = 0.3;         // Verlet skin as a fraction of the largest reference radius
  // Elements (method.md §3, §10). The sub-element volumetric term has the modulus
  // element_bulk_coefficient * K0. Bonded (default): the term is two-sided, and while an element
  // binds its particles the contact penalty between its corners and its body centre is off (the
  // element, not the contact lattice, carries them): the particle Jacobians then follow the
  // lattice volume in every strain state, so the particle EOS gives the body's bulk response and
  // Hugoniot (c K/(1 + c) for small strains), and the shear stiffness is the elements' mu. The
  // contact lattice alone is anisotropic: under uniaxial strain its particle stretch follows the
  // nearest-neighbour distance, not the volume, and in shear it has C44 = (c3 xi^2 / 4) K.
  // Not bonded (the report's construction, eq. 3): tension-only term of modulus c K0 (c = 1),
  // contact everywhere.
  bool bonded = true;
  // Lattice volume (bonded, docs/method.md §2a): a particle that only intact elements hold takes
  // its volume from them, F^3 = J_i, the mean of V^(j)/V0^(j) over the sub-elements around it,
  // and the EOS pressure acts on the centres through J_i; no penalty term, no breathing mode.
  // A particle leaves the lattice (own F, contact with its neighbours) when an element of it
  // begins to fail; an eroded element releases at once.
  bool lattice = false;
  // ... and its shock viscosity on each sub-element, a pressure
  // q = -rho l (linear cs + quadratic l <-dJ/dt>) dJ/dt with l = 2h (about the cell edge).
  double lattice_linear_viscosity = 0.1;
  double lattice_quadratic_viscosity = 1.0;
  // ... and the tie of each body centre to its corners' mean, this times (K + 4/3 mu) a: the
  // volumetric penalty that held it is gone (element.hpp, centre tie).
  double lattice_centre_stiffness = 1.0;
  // ... which yields when its stretch |t| exceeds this times a Y / (3 mu) (the von Mises elastic
  // strain at yield over the cell edge): plastic flow does not store energy in it (inf: elastic).
  double lattice_tie_yield = 1.0;
  // ... plus this friction coefficient times the element's pressure (compression only): the tie
  // then holds the body centre in its cube in a strong shock, where Y is small against P or zero
  // in a melt. With Y alone the tie yielded in the front, the centres lagged a quarter cell behind
  // their corners and stayed there, and the shocked column lost 20 % of its stress at 8 km/s.
  double lattice_tie_friction = 0.3;
  // ... on the pressure above this fraction of the material's bulk modulus K0: below it (a Taylor
  // rod, 1-7 GPa against K0 = 137 GPa for copper) the tie flows at Y as it must, or it stores
  // the energy of large plastic flow (the 210 m/s rod 5.7 % too long with the friction from P = 0).
  double lattice_tie_friction_onset = 0.1;
  // Failure criteria on the stress after the step's plastic flow (true), or on the elastic trial
  // stress before it (the report's order: the trial overshoot grows with the step, and in a shock
  // front it exceeds the failure shear stress of material that is only flowing).
  bool failure_after_flow = false;
  double element_bulk_coefficient = 100.0;
  // Selective mass scaling of the particles of bodies with strength: their stretch inertia
  // M = scale (3/5) m h0^2. The breathing mode is sub-grid motion that carries no momentum; more
  // inertia slows it without touching p. (Hydrodynamic bodies keep the sphere's M.)
  double stretch_inertia_scale = 1.0;
  double tangential_viscosity = 0.01;  // coefficient of the corner-centre tangential viscosity (as c0)
  Quadrature quadrature = Quadrature::full;
  double hourglass_fraction = 0.1;  // Quadrature::stabilized: share of the full rule
  // Yield when sqrt(3) tau > Y (von Mises, the convention of the tabulated yield data), or the
  // report's tau > Y.
  bool von_mises_yield = true;
  // Judge yield on the Cauchy stress (spatial_shear_stress) instead of the material-frame S of
  // method.md §4: the flow rule is the same, its target Y is scaled by tau(S) / tau(sigma').
  bool spatial_yield = false;
};

// The scale of a particle's stretch inertia M (flag::strength: stretch_inertia_scale).
inline double stretch_inertia_scale(const ModelSettings& settings, int flags) {
  return flags & flag::strength ? settings.stretch_inertia_scale : 1.0;
}

// First numerical trouble met in an evaluation.
struct Trouble {
  bool found = false;
  std::size_t index = 0;     // local particle index
  std::string criterion;
  double value = 0;
};

// Phases of the model's work, reported to an observer (the application maps them to PETSc log
// events, so that -log_view shows where an evaluation spends its time).
enum class Phase { thermo, neighbours, pair_forces, element_forces, element_update };
struct PhaseObserver {
  virtual void begin(Phase phase) = 0;
  virtual void end(Phase phase) = 0;
  virtual ~PhaseObserver() = default;
};

// Reports a phase to the observer for the life of the scope (nullptr: none).
struct PhaseScope {
  PhaseObserver* observer;
  Phase phase;
  PhaseScope(PhaseObserver* o, Phase p) : observer(o), phase(p) {
    if (observer) observer->begin(phase);
  }
  ~PhaseScope() {
    if (observer) observer->end(phase);
  }
  PhaseScope(const PhaseScope&) = delete;
  PhaseScope& operator=(const PhaseScope&) = delete;
};

// Reductions over the ranks that share a run (the application provides them on many ranks):
// the decisions every rank must take alike (when to rebuild the neighbour list, its skin and
// image range, the planes that cut a body).
struct Collective {
  virtual void max(double* values, int n) = 0;
  virtual void bit_or(int* values, int n) = 0;
  virtual ~Collective() = default;
};

}  // namespace kessler
