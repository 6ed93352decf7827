// Scene building (method.md §1, §9, §11): bodies -> BCC particles with their initial state.
// PETSc-free; the application fills a swarm from the ParticleSet.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "kessler/hybrid_model.hpp"
#include "kessler/scene_geometry.hpp"

namespace kessler {

struct BodySpec {
  BodyGeometry geometry;
  int material = 0;                  // index into the model's materials
  bool strength = false;             // build the BCC elements of the body (method.md §2)
  Eigen::Vector3d velocity{0, 0, 0}; // cm/us
  double temperature = 0;            // K (0: the material's reference temperature)
  // Standing-wave velocity, v[component] += amplitude sin(pi waves (x[axis] - lo) / L) (or cos)
  // over the body's extent [lo, lo + L] on that axis: a smooth vibration, longitudinal when
  // component == axis, a shear wave otherwise. The sine has nodes at the ends (fixed or mirror
  // planes normal to the motion), the cosine antinodes (free or mirror planes along it).
  double sine_amplitude = 0;         // cm/us
  int sine_axis = 2;
  int sine_component = 2;
  double sine_waves = 1;
  bool sine_cosine = false;
};

// Particles in plain arrays, the layout of the swarm fields.
struct ParticleSet {
  std::vector<double> state;  // state::block per particle
  std::vector<double> mass, h0;
  std::vector<int> material, body, flags, id;
  std::vector<int> corners;  // 8 per particle (ParticleView::corners)
  std::size_t size() const { return mass.size(); }
  ParticleView view() const {
    return ParticleView{size(),      mass.data(),  h0.data(), material.data(), body.data(),
                        flags.data(), id.data(), corners.data()};
  }
};

struct BodyReport {
  std::string name;
  std::size_t particles = 0;
  std::size_t elements = 0;
  double mass = 0;        // g, of the mirrored body
  double stretch = 1;     // initial F (1 unless the body is pressurized)
  double pressure = 0;    // Mbar, initial particle pressure
};

// Generate the particles of every body. Pressurized bodies (a gas, or a solid away from its
// reference temperature) start at the stretch where the EOS force on F balances the contact
// force of an interior particle, so the run starts without a spurious transient.
ParticleSet build_particles(const std::vector<BodySpec>& bodies, const HybridModel& model,
                            std::vector<BodyReport>* report);

// Stretch at which an interior particle of a uniform BCC body of spacing a is in equilibrium
// (EOS force on F against its 8 touching neighbours, or, in a body of bonded elements, against
// the elements' volumetric term of modulus element_bulk), for specific entropy s.
double equilibrium_stretch(const MaterialModel& mm, const PairCoefficients& coef, double spacing, double s,
                           double element_bulk = 0);

}  // namespace kessler
