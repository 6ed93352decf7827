// The elements as the model evaluates them (method.md §3, §4): which act, their inputs gathered
// from the state, their response, and the responses kept from the once-per-step update for the
// next evaluation. PETSc-free.
#pragma once
#include <array>
#include <cstddef>
#include <cstring>
#include <utility>
#include <vector>

#include "kessler/element.hpp"
#include "kessler/model_settings.hpp"
#include "kessler/particle_points.hpp"
#include "kessler/particle_state.hpp"

namespace kessler {

// The inputs of one element's response, gathered from the state: the local indices of its
// particles (corners 0..7, body centre 8), their centres, stretches and masses, and its
// internal variables.
struct ElementInputs {
  std::array<int, 9> nodes;
  std::array<Eigen::Vector3d, 9> x;
  std::array<double, 9> stretch, mass;
  ElementInternal internal;
};

// Is the element of body centre e undamaged?
inline bool element_intact(const double* X, std::size_t e) {
  const double* s = X + e * state::block;
  return s[state::deviatoric_damage] == 0 && s[state::normal_damage] == 0;
}

// Does an element act on a particle owned here? (Else only ghosts would get its forces.)
inline bool acts_on_owned(const ParticleView& view, const std::array<int, 9>& nodes) {
  if (!view.owned) return true;
  for (int k : nodes)
    if (view.owned[k]) return true;
  return false;
}

class ElementResponses {
 public:
  ElementResponses(const std::vector<MaterialModel>& materials, const ModelSettings& settings,
                   const ParticlePoints& points)
      : materials_(materials), settings_(settings), points_(points) {}

  // Does element e act (bonded, all its particles here)? If so and nodes is given, it receives
  // the local indices of its particles: corners 0..7, body centre 8.
  bool acts(const ParticleView& view, const double* X, std::size_t e, std::array<int, 9>* nodes = nullptr) const;
  // The inputs of element e, if it acts.
  bool gather(const ParticleView& view, const double* X, std::size_t e, ElementInputs& in) const;
  ElementResult respond(const ParticleView& view, std::size_t e, const ElementInputs& in);
  // Lattice volume: the body centre's tie to its corners, lattice_centre_stiffness (K + 4/3 mu) a.
  double centre_tie_stiffness(const MaterialModel& mm, double h0) const;
  // The reference element of particles of reference radius h0 (made once).
  const ElementReference& reference(double h0);

  // Every acting element of the particles here with an owned particle: visit(inputs, forces).
  template <class Visit>
  void for_each_element(const ParticleView& view, const double* X, Visit&& visit);

  // The once-per-step update evaluates every element at the end of the step; an element it
  // leaves unchanged (or whose change it evaluated) is evaluated at the same inputs by the first
  // stage of the next step. The response is kept with its inputs and reused when they match
  // bit for bit.
  void remember(std::size_t e, const ElementInputs& in, const ElementResult& r);
  // One slot per particle (the cache is by body-centre index); clear: after re-indexing.
  void size_cache(std::size_t n) {
    if (response_cache_.size() != n) {
      response_cache_.assign(n, CachedResponse());
      response_cached_.assign(n, 0);
    }
  }
  void clear_cache() { response_cache_.clear(); }
  // Element evaluations taken from the cache instead of being recomputed.
  std::size_t cache_hits() const { return cache_hits_; }

 private:
  struct CachedResponse {
    std::array<double, 47> inputs;  // centres, stretches, Ep (upper triangle), d, D, tie offset
    ElementForces result;           // only what the visitors of for_each_element read
  };
  static void response_inputs(const ElementInputs& in, std::array<double, 47>& key);

  const std::vector<MaterialModel>& materials_;
  const ModelSettings& settings_;
  const ParticlePoints& points_;
  std::vector<std::pair<double, ElementReference>> element_refs_;  // by reference radius
  std::vector<CachedResponse> response_cache_;                     // by body-centre index
  std::vector<char> response_cached_;                              // ... and whether it holds one
  std::size_t cache_hits_ = 0;
};

// An element acts until it releases its particles (bonded: once fully damaged and its stored
// energy covers the contact energy that appears; report: when fully damaged) and while all its
// particles exist (a deleted corner removes the element). After size_cache().
template <class Visit>
void ElementResponses::for_each_element(const ParticleView& view, const double* X, Visit&& visit) {
  ElementInputs in;
  std::array<double, 47> key;
  for (std::size_t e = 0; e < view.n; ++e) {
    if (!gather(view, X, e, in) || !acts_on_owned(view, in.nodes)) continue;
    if (response_cached_[e]) {
      const CachedResponse& cached = response_cache_[e];
      response_inputs(in, key);
      if (std::memcmp(key.data(), cached.inputs.data(), sizeof key) == 0) {
        ++cache_hits_;
        visit(in, cached.result);
        continue;
      }
      response_cached_[e] = 0;
    }
    visit(in, respond(view, e, in));
  }
}

}  // namespace kessler
