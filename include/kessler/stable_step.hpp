// The stable step (method.md §7): the characteristic times of the oscillations and crossings
// that limit the explicit step, particle by particle, and their minimum. PETSc-free.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "kessler/particle_state.hpp"

namespace kessler {

// What sets the stable step (method.md §7): the acoustic crossing h/(c_l + |v_rel|), the
// contact penalty on the centres, the stretch's breathing mode, the element volumetric term,
// the approach of particles that are not neighbours yet, min h / (spread of the velocities)
// over the whole model (the application reduces it over the ranks: ApproachBounds).
enum class StepMode { acoustic, contact, breathing, element, approach };
constexpr int step_mode_count = 5;
const char* step_mode_name(StepMode mode);
// Per mode, the smallest characteristic time over the particles (infinity: no particle has it).
struct StepTimes {
  std::array<double, step_mode_count> time;
  StepTimes() { time.fill(std::numeric_limits<double>::infinity()); }
  double operator[](StepMode m) const { return time[static_cast<int>(m)]; }
  // The mode of the smallest time.
  StepMode limiting() const {
    int k = 0;
    for (int q = 1; q < step_mode_count; ++q)
      if (time[q] < time[k]) k = q;
    return static_cast<StepMode>(k);
  }
  void merge(const StepTimes& o) {
    for (int q = 0; q < step_mode_count; ++q) time[q] = std::min(time[q], o.time[q]);
  }
};

// The owned particles' smallest radius and the box of their velocities: no two particles
// approach faster than the box's diagonal, so a step of C h_min / diagonal lets no pair close by
// more than C h_min, neighbours or not (a projectile still a gap away from its target).
struct ApproachBounds {
  double h_min = std::numeric_limits<double>::infinity();
  std::array<double, 3> v_lo{{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::infinity()}};
  std::array<double, 3> v_hi{{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity()}};
  void merge(const ApproachBounds& o) {
    h_min = std::min(h_min, o.h_min);
    for (int d = 0; d < 3; ++d) v_lo[d] = std::min(v_lo[d], o.v_lo[d]), v_hi[d] = std::max(v_hi[d], o.v_hi[d]);
  }
  // h_min over the spread (infinity when all move alike).
  double time() const {
    double s2 = 0;
    for (int d = 0; d < 3; ++d) s2 += (v_hi[d] - v_lo[d]) * (v_hi[d] - v_lo[d]);
    return s2 > 0 ? h_min / std::sqrt(s2) : std::numeric_limits<double>::infinity();
  }
};

// One particle's inputs to the stable step (internal units).
struct ParticleStepInputs {
  double h;                 // radius h = F h0
  double h0, mass, stretch_inertia;  // m and M
  double stretch;           // F
  double rho, cs;           // density and sound speed
  double shear_modulus;     // mu of the elements that hold it (0: none)
  double relative_speed2;   // largest squared speed relative to a neighbour
  double stiffness;         // sum of the pair penalty stiffnesses
  const double* contact_tensor;  // sum of k e e^T over the pairs (xx, yy, zz, xy, yz, zx)
  double pair_stretch_stiffness;
  double element_stiffness, stretch_stiffness;  // of the elements' volumetric term
  bool in_element;          // an acting element holds it
  bool lattice_held;        // lattice volume: the intact lattice holds it
};

// Per mode, the characteristic times of one particle. xi: the contact reach factor;
// contact_step: the contact time times omega (contact_step_factor).
StepTimes particle_step_times(const ParticleStepInputs& in, double xi, double contact_step);

// The minimum over the owned particles of an evaluation: overall, mode by mode, and the
// approach bounds.
class StableStep {
 public:
  void reset() {
    characteristic_time_ = std::numeric_limits<double>::max();
    characteristic_particle_ = 0;
    step_times_ = StepTimes{};
    approach_ = ApproachBounds{};
  }
  // Particle i, owned, with its times, radius and velocity (3).
  void add(std::size_t i, const StepTimes& mode, double h, const double* velocity) {
    const double t = mode[mode.limiting()];
    step_times_.merge(mode);
    approach_.h_min = std::min(approach_.h_min, h);
    for (int d = 0; d < 3; ++d) {
      approach_.v_lo[d] = std::min(approach_.v_lo[d], velocity[d]);
      approach_.v_hi[d] = std::max(approach_.v_hi[d], velocity[d]);
    }
    if (t < characteristic_time_) {
      characteristic_time_ = t;
      characteristic_particle_ = i;
    }
  }
  double characteristic_time() const { return characteristic_time_; }
  std::size_t characteristic_particle() const { return characteristic_particle_; }
  const StepTimes& step_times() const { return step_times_; }
  const ApproachBounds& approach_bounds() const { return approach_; }

 private:
  double characteristic_time_ = 0;
  std::size_t characteristic_particle_ = 0;
  StepTimes step_times_;
  ApproachBounds approach_;
};

}  // namespace kessler
