// The right-hand side of Hamilton's equations (method.md §1, §3, §6): what the pairs and the
// elements add up for each particle, and the rates Xdot from those sums. PETSc-free.
#pragma once
#include <cstddef>
#include <vector>

#include "kessler/contact_set.hpp"
#include "kessler/element_responses.hpp"
#include "kessler/lattice_volume.hpp"
#include "kessler/model_settings.hpp"
#include "kessler/particle_points.hpp"
#include "kessler/stable_step.hpp"
#include "kessler/symmetry.hpp"

namespace kessler {

// What the pairs and elements add up for each real particle in the right-hand side, one record
// per particle: a pair or an element then touches one or two cache lines of each of its
// particles instead of one per sum.
struct ParticleSums {
  double force[3];
  double stretch_force, dissipation, heat;
  double stiffness;          // sum of the pair penalty stiffnesses (stable step)
  double contact_tensor[6];  // sum of k e e^T over the pairs (xx, yy, zz, xy, yz, zx; stable step)
  double pair_stretch_stiffness;  // the overlaps' further terms on the stretch (PairResult)
  double relative_speed2;    // largest squared speed relative to a neighbour (stable step)
  double element_stiffness;  // of the volumetric term, on the centre and on the stretch
  double stretch_stiffness;
  double in_element;         // 1 if an acting element holds the particle
  double lattice_ratio;      // lattice volume: sum of V^(j)/V0^(j) over the sub-elements around it
  double lattice_rate;       // ... and of their rates
};

class RhsAssembly {
 public:
  RhsAssembly(const std::vector<MaterialModel>& materials, const ModelSettings& settings, const MirrorImages& mirrors,
              const ParticlePoints& points, const ContactSet& contacts, const LatticeVolume& lattice,
              ElementResponses& elements)
      : materials_(materials), settings_(settings), mirrors_(mirrors), points_(points), contacts_(contacts),
        lattice_(lattice), elements_(elements) {}

  // The three steps of a right-hand side, in this order (after the thermo and the list):
  // the pairs' sums, the elements' sums, then Xdot and each owned particle's stable step.
  void add_pairs(const ParticleView& view);
  void add_elements(const ParticleView& view, const double* X);
  void write_rates(const ParticleView& view, const double* X, double* Xdot, StableStep& step);

 private:
  void add_pair(int i, int j, const PairResult& r, bool real_j);
  // Image factors and constrained axes of an element's particles.
  struct ElementImages {
    bool fixed[9][3] = {};
    double images[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  };
  template <bool mirrored>
  void scatter_element(const ParticleView& view, const double* X, const ElementInputs& in, const ElementForces& r);
  template <bool mirrored>
  void add_element_forces(const ParticleView& view, const ElementInputs& in, const ElementForces& r, ElementImages& im);
  void add_element_stiffness(const ParticleView& view, const ElementInputs& in, const ElementImages& im);
  void add_tangential_viscosity(const double* X, const ElementInputs& in, const ElementImages& im);
  // Lattice volume: Q_i / Omega_i of each held particle, and the forces and rates of the
  // sub-elements of an intact element.
  void compute_lattice_loads(const ParticleView& view, const double* X);
  void add_lattice_forces(const ParticleView& view, const double* X, const ElementInputs& in, ElementForces& f);
  // Xdot of particle i from its sums.
  void particle_rates(const ParticleView& view, const double* X, std::size_t i, double* f) const;
  ParticleStepInputs step_inputs(const ParticleView& view, const double* X, std::size_t i) const;

  const std::vector<MaterialModel>& materials_;
  const ModelSettings& settings_;
  const MirrorImages& mirrors_;
  const ParticlePoints& points_;
  const ContactSet& contacts_;
  const LatticeVolume& lattice_;
  ElementResponses& elements_;
  std::vector<ParticleSums> sums_;
  std::vector<double> lattice_load_;  // lattice volume: per particle, Q_i / Omega_i in this right-hand side
};

}  // namespace kessler
