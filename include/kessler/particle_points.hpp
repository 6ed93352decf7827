// The points one evaluation of the particle model works on: the particles here (owned, and ghosts
// on many ranks) followed by their mirror images, with their positions, velocities,
// thermodynamic state and pair sides, and the neighbour list over them. PETSc-free.
#pragma once
#include <cstddef>
#include <vector>

#include "kessler/model_settings.hpp"
#include "kessler/neighbour_search.hpp"
#include "kessler/pair_forces.hpp"
#include "kessler/particle_state.hpp"
#include "kessler/symmetry.hpp"

namespace kessler {

// Per-particle thermodynamic output of the last evaluation (local particles).
struct ParticleThermo {
  std::vector<double> density, pressure, temperature, specific_energy, sound_speed;
};

// Listed pair p (the real pairs, then the ghost pairs at real_pairs().size() + q): the real
// particle i, the point j it meets (a real index, or an image index >= n_real), the real
// particle behind j (j itself, or the image's source) and the planes the image crosses.
struct ListedPair {
  int i, j, partner, crossed;
  bool real;
};

class ParticlePoints {
 public:
  ParticlePoints(const std::vector<MaterialModel>& materials, const ModelSettings& settings, MirrorImages& mirrors)
      : materials_(materials), settings_(settings), mirrors_(mirrors) {}
  void set_collective(Collective* collective) { collective_ = collective; }

  // Positions, velocities, thermo and pair sides of the particles of a state. Returns false on
  // numerical trouble (trouble()).
  bool evaluate_thermo(const ParticleView& view, const double* X);
  // Images placed, the neighbour list rebuilt when the particles have moved or grown by the skin
  // (on all ranks together). Returns whether it was rebuilt. After evaluate_thermo.
  bool update_list(const ParticleView& view);
  // The list is rebuilt at the next update.
  void invalidate_list() { list_valid_ = false; }
  // After particles move in memory: the list and the remembered thermo inputs refer to indices.
  void forget_indices() {
    list_valid_ = false;
    thermo_inputs_.clear();
  }
  bool list_valid() const { return list_valid_; }
  // What the list was built from (positions, 3 per particle, and radii; empty without a list).
  void list_reference(std::vector<double>* xyz, std::vector<double>* h) const;
  // Positions and radii of the particles (the first 3 n and n of xyz() and the sides' h).
  struct Placement {
    std::vector<double> xyz, h;
  };
  // Puts the particles at the given positions and radii, returning where they were.
  Placement place_at(const std::vector<double>& xyz, const std::vector<double>& h);
  void place_back(const Placement& now);

  std::size_t n_real() const { return n_real_; }
  std::size_t n_points() const { return n_points_; }
  const std::vector<double>& xyz() const { return xyz_; }
  const std::vector<double>& vel() const { return vel_; }
  const std::vector<PairSide>& side() const { return side_; }
  const ParticleThermo& thermo() const { return thermo_; }
  const NeighbourList& list() const { return list_; }
  std::size_t listed_pairs() const { return list_.real_pairs().size() + list_.ghost_pairs().size(); }
  ListedPair listed_pair(std::size_t p) const;
  // Local index of a global id (-1: not here). Valid from the last list build on.
  int local_index(int id) const {
    return id < 0 || static_cast<std::size_t>(id) >= local_of_id_.size() ? -1 : local_of_id_[id];
  }
  std::size_t id_range() const { return local_of_id_.size(); }
  // Per body: the planes that cut it (bit k).
  int body_planes(int body) const { return body_planes_[body]; }
  const Trouble& trouble() const { return trouble_; }

 private:
  void flag_trouble(std::size_t i, const char* criterion, double value);
  // Particle i's thermo and pair side; false if its state is not clean (not to be remembered).
  bool evaluate_particle(const ParticleView& view, const double* x, std::size_t i, double F, bool owned);
  bool list_due(const ParticleView& view, double xi_reach);
  void record_list_reference(const ParticleView& view, double xi_reach);
  void mark_body_planes(const ParticleView& view);
  void place_images();

  const std::vector<MaterialModel>& materials_;
  const ModelSettings& settings_;
  MirrorImages& mirrors_;
  Collective* collective_ = nullptr;
  NeighbourList list_;
  bool list_valid_ = false;
  std::vector<double> list_xyz_, list_h_;  // positions and radii when the list was built
  double skin_ = 0;
  std::vector<int> body_planes_;
  std::vector<int> local_of_id_;  // global id -> local index (-1: not here)
  // Points: n real particles followed by the images.
  std::size_t n_real_ = 0, n_points_ = 0;
  std::vector<double> xyz_, vel_;
  std::vector<PairSide> side_;
  std::vector<double> reach_;
  ParticleThermo thermo_;
  std::vector<double> thermo_inputs_;  // per particle: F and S of its thermo_ values (NaN: none)
  Trouble trouble_;
};

}  // namespace kessler
