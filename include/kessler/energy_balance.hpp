// The energy balance of the mirrored system (method.md §1): kinetic, internal, contact and
// elastic energy, with mass and momentum. PETSc-free.
#pragma once
#include <cstddef>
#include <vector>

#include "kessler/model_settings.hpp"
#include "kessler/particle_state.hpp"
#include "kessler/symmetry.hpp"

namespace kessler {

// Totals of the mirrored system (symmetry.hpp), internal units.
struct EnergyBalance {
  double kinetic = 0;        // sum p^2/2m + H^2/2M
  double internal = 0;       // sum m u(rho, s)
  double contact = 0;        // penalty energy
  double elastic = 0;        // element energy: deviatoric + tension
  double entropy = 0;
  double mass = 0;
  double momentum[3] = {0, 0, 0};
  std::size_t particles = 0;
  double total() const { return kinetic + internal + contact + elastic; }
  std::size_t elements = 0;  // intact elements
};

// Adds the owned particles' kinetic, internal and contact energy, entropy, mass and momentum,
// each counted for its mirror images too. specific_energy and contact_energy: per particle.
void add_particle_energy(const ParticleView& view, const double* X, const MirrorImages& mirrors,
                         const ModelSettings& settings, const std::vector<double>& specific_energy,
                         const std::vector<double>& contact_energy, EnergyBalance& b);

}  // namespace kessler
