// Lattice volume (bonded, docs/method.md §2a): which particles the intact lattice holds, their
// weights Omega_i (the sub-elements around them), and their stretches put on the lattice's
// volume, F^3 = J_i. PETSc-free.
#pragma once
#include <cstddef>
#include <vector>

#include "kessler/element_responses.hpp"
#include "kessler/particle_points.hpp"
#include "kessler/symmetry.hpp"

namespace kessler {

class LatticeVolume {
 public:
  LatticeVolume(const MirrorImages& mirrors, const ParticlePoints& points, ElementResponses& elements)
      : mirrors_(mirrors), points_(points), elements_(elements) {}

  // Marks the particles the intact lattice holds (every element they belong to acts and is
  // intact), their weights Omega_i (sub-elements around them, images counted), and on many
  // ranks the particles whose pairs the lattice forces of owned particles read.
  void mark(const ParticleView& view, const double* X);
  // Sets, for the particles the lattice holds, F = J_i^(1/3) and H = 0 (once per step: the
  // integrated F then never drifts from the lattice's volume).
  void reset_stretches(const ParticleView& view, double* X);

  bool holds(std::size_t k) const { return held_[k] != 0; }
  // A particle leaves the lattice (its element begins to fail).
  void release(std::size_t k) { held_[k] = 0; }
  std::size_t count() const {
    std::size_t n = 0;
    for (char s : held_) n += s != 0;
    return n;
  }
  double weight(std::size_t k) const { return weight_[k]; }
  // Many ranks: per particle, whether the lattice forces of owned particles read its pairs
  // (empty: all pairs that act on an owned particle are needed).
  const std::vector<char>& needed() const { return needed_; }

 private:
  const MirrorImages& mirrors_;
  const ParticlePoints& points_;
  ElementResponses& elements_;
  std::vector<char> held_;     // per particle: held by the intact lattice
  std::vector<double> weight_;  // ... and its Omega_i
  std::vector<char> needed_;
};

}  // namespace kessler
