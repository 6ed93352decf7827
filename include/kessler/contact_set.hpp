// Which listed pairs are in contact (method.md §3 contact, §10): the pairs the intact lattice
// binds (bonded model: the elements carry them), the corner-centre pairs of eroded elements
// waiting to release (limbo), and the opened pairs kept out of contact until they separate
// (grace), with the contact energy that binding or opening pairs moves. PETSc-free.
#pragma once
#include <array>
#include <cstddef>
#include <functional>
#include <unordered_set>
#include <vector>

#include "kessler/element_responses.hpp"
#include "kessler/lattice_volume.hpp"
#include "kessler/model_settings.hpp"
#include "kessler/pair_forces.hpp"
#include "kessler/particle_points.hpp"
#include "kessler/symmetry.hpp"

namespace kessler {

// Changes of the pairs in grace (lower id, higher id, crossed planes) that a rank decided: the
// pairs opened by the elements whose body centre it owns, and the graces ended of pairs whose
// lower-id particle it owns. Every rank applies everyone's, so all hold the same set.
struct GraceChanges {
  std::vector<std::array<int, 3>> ended, opened;
};

// A pair by the global ids of its particles and the planes an image crosses: it survives
// re-indexing and migration.
struct PairKey {
  int lo, hi, crossed;
  bool operator==(const PairKey& o) const { return lo == o.lo && hi == o.hi && crossed == o.crossed; }
};
struct PairKeyHash {
  std::size_t operator()(const PairKey& k) const {
    return std::hash<long long>()((static_cast<long long>(k.lo) * 1000003LL + k.hi) * 64 + k.crossed);
  }
};
using PairKeySet = std::unordered_set<PairKey, PairKeyHash>;

// The pairs in grace, with the number of them each id is in: a listed pair is looked up only if
// both its ids are in one (the hash lookups were 7 % of a sphere-on-plate run while elements fail).
class GraceSet {
 public:
  bool empty() const { return keys_.empty(); }
  std::size_t size() const { return keys_.size(); }
  const PairKeySet& keys() const { return keys_; }
  bool contains(const PairKey& key) const { return !keys_.empty() && keys_.count(key) > 0; }
  // Can a pair of these two ids be in the set?
  bool may_hold(int a, int b) const { return in_pairs(a) && in_pairs(b); }
  void insert(const PairKey& key) {
    if (keys_.insert(key).second) count(key, 1);
  }
  bool erase(const PairKey& key) {
    if (!keys_.erase(key)) return false;
    count(key, -1);
    return true;
  }
  void assign(const PairKeySet& keys) {
    keys_ = keys;
    pairs_of_id_.clear();
    for (const PairKey& key : keys_) count(key, 1);
  }

 private:
  bool in_pairs(int id) const {
    return id < 0 || static_cast<std::size_t>(id) >= pairs_of_id_.size() || pairs_of_id_[id] > 0;
  }
  void count(const PairKey& key, int change) {
    for (int id : {key.lo, key.hi}) {
      if (id < 0) continue;
      if (static_cast<std::size_t>(id) >= pairs_of_id_.size()) pairs_of_id_.resize(static_cast<std::size_t>(id) + 1, 0);
      pairs_of_id_[id] += change;
    }
  }
  PairKeySet keys_;
  std::vector<int> pairs_of_id_;  // per id: pairs in the set that hold it
};

class ContactSet {
 public:
  ContactSet(const ModelSettings& settings, const MirrorImages& mirrors, const ParticlePoints& points,
             const LatticeVolume& lattice, const ElementResponses& elements)
      : settings_(settings), mirrors_(mirrors), points_(points), lattice_(lattice), elements_(elements) {}
  void set_collective(Collective* collective) { collective_ = collective; }

  // After a list build or a change of bonds, in two passes around the lattice's marks: the
  // elements that hold particles and those in limbo (false: nothing binds, the report's model or
  // no elements), then the listed pairs they bind and those in grace.
  bool mark_elements(const ParticleView& view, const double* X);
  void mark_pairs(const ParticleView& view);
  // Something changed which pairs are bound: mark again at the next evaluation.
  bool bonds_changed() const { return bonds_changed_; }
  void change_bonds() { bonds_changed_ = true; }

  // Every listed pair within range that acts on an owned particle (or, with needed given, on a
  // particle it marks): visit(i, j, result, real_j). Real pairs first, then real-image pairs (j
  // indexes the image point; its share is left to the mirror pair). Bound pairs have no contact.
  template <class Visit>
  void for_each_pair(const ParticleView& view, const std::vector<char>& needed, Visit&& visit) const;

  // Do i and j (or j's image through the planes `crossed`) belong to one intact lattice?
  bool lattice_pair(const ParticleView& view, int i, int j, int crossed) const;
  // Is one of i, j the body centre of an eroded element still waiting to release, the other its corner?
  bool limbo_pair(const ParticleView& view, int i, int j) const;
  bool grace_pair(const ParticleView& view, int i, int j, int crossed) const {
    return grace_.contains(pair_key(view, i, j, crossed));
  }
  PairKey pair_key(const ParticleView& view, int i, int j, int crossed) const {
    const int a = view.id[i], b = view.id[j];
    return PairKey{a < b ? a : b, a < b ? b : a, crossed};
  }
  // Acting, uneroded elements that hold particle k; an eroded element lets go of its particles
  // and waits to release them (limbo) or releases them.
  int holding(std::size_t k) const { return held_[k]; }
  void erode(const std::array<int, 9>& nodes);
  void release(std::size_t e) { limbo_[e] = 0; }

  // Contact energy of the listed pair (i, point j) as the energy balance counts it.
  double weighted_contact_energy(const ParticleView& view, int i, int j, bool real_j) const;
  double weighted_contact_energy(const ParticleView& view, const ListedPair& q) const {
    return weighted_contact_energy(view, q.i, q.j, q.real);
  }
  // Weighted contact energy of the pairs that stop being bound when the particles with
  // freed[k] leave the lattice. keep_element_pairs: the element's own corner-centre pairs stay
  // bound (it erodes, it does not release). opened: if given, receives the pairs counted (those
  // with contact energy).
  double unbound_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes, const std::vector<char>& freed,
                                bool keep_element_pairs, std::vector<PairKey>* opened = nullptr) const;
  // Weighted contact energy of the listed pairs between body centre nodes[8] and its corners
  // (images through the planes included) that neither the lattice nor grace binds: what appears
  // when an eroded element releases its particles. opened as above.
  double released_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes,
                                 std::vector<PairKey>* opened) const;

  // Grace: opened pairs that could not be paid for stay out of contact until their particles
  // separate. owned: the element that opened them is owned here (its owner tells the others).
  void keep_out_of_contact(const std::vector<PairKey>& pairs, bool owned);
  // Ends the grace of the listed pairs no longer in contact (once per step, at fixed positions).
  void end_grace(const ParticleView& view);
  std::size_t grace_count() const { return grace_.size(); }
  // The pairs in grace as (lower id, higher id, crossed planes), sorted, and back (restart).
  std::vector<std::array<int, 3>> grace_pairs() const;
  void restore_grace(const std::vector<std::array<int, 3>>& pairs);
  // Many ranks: this rank's grace decisions since the last call, and the set made the same on
  // every rank from everyone's (in rank order).
  GraceChanges take_grace_changes();
  void apply_grace_changes(const GraceChanges& all);

 private:
  // The listed pair is in grace: it is kept (and its listed index recorded).
  bool listed_in_grace(const ParticleView& view, const ListedPair& q, std::size_t p, PairKeySet& listed);
  // The pairs in grace that are not listed have separated beyond reach, unless their owner
  // (another rank) decides otherwise.
  void end_unlisted_grace(const ParticleView& view, const PairKeySet& listed);
  // Per particle, its listed pairs (pairs_start_, pairs_of_).
  void index_pairs_by_particle();
  bool owns_lower(const ParticleView& view, const PairKey& key) const {
    const int k = points_.local_index(key.lo);
    return k >= 0 && view.is_owned(static_cast<std::size_t>(k));
  }

  const ModelSettings& settings_;
  const MirrorImages& mirrors_;
  const ParticlePoints& points_;
  const LatticeVolume& lattice_;
  const ElementResponses& elements_;
  Collective* collective_ = nullptr;
  std::vector<char> bound_real_, bound_ghost_;  // per listed pair: no contact
  std::vector<int> held_;                       // per particle: acting, uneroded elements that hold it
  std::vector<char> limbo_;                     // per body centre: eroded, acting (not yet released)
  std::vector<int> pairs_start_, pairs_of_;     // per particle: its listed pairs
  GraceSet grace_;
  std::vector<std::size_t> grace_listed_;  // listed pairs (real q, ghost real.size() + q) in grace
  bool bonds_changed_ = true;
  // Many ranks: the grace set as last agreed, and this rank's decisions since.
  PairKeySet grace_agreed_;
  GraceChanges grace_changes_;
};

// Does a pair act on a particle owned here?
inline bool pair_acts_on_owned(const ParticleView& view, int i, int j, bool real_j) {
  return !view.owned || view.owned[i] || (real_j && view.owned[j]);
}

template <class Visit>
void ContactSet::for_each_pair(const ParticleView& view, const std::vector<char>& needed, Visit&& visit) const {
  using V3 = Eigen::Map<const Eigen::Vector3d>;
  const std::vector<double>& xyz = points_.xyz();
  const std::vector<double>& vel = points_.vel();
  const std::vector<PairSide>& side = points_.side();
  PairResult r;
  auto sweep = [&](const std::vector<std::array<int, 2>>& pairs, const std::vector<char>& bound, bool real) {
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const int i = pairs[q][0], j = pairs[q][1];
      if (needed.empty() ? !pair_acts_on_owned(view, i, j, real) : !(needed[i] || (real && needed[j]))) continue;
      if (pair_interaction(V3(&xyz[3 * i]), V3(&xyz[3 * j]), V3(&vel[3 * i]), V3(&vel[3 * j]), side[i], side[j],
                           settings_.pair, r, !bound[q]))
        visit(i, j, r, real);
    }
  };
  sweep(points_.list().real_pairs(), bound_real_, true);
  sweep(points_.list().ghost_pairs(), bound_ghost_, false);
}

}  // namespace kessler
