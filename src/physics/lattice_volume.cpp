#include "kessler/lattice_volume.hpp"

#include <cmath>

namespace kessler {

void LatticeVolume::mark(const ParticleView& view, const double* X) {
  const std::size_t n = points_.n_real();
  held_.assign(n, 0);
  weight_.assign(n, 0.0);
  std::vector<int> all(n, 0), intact(n, 0);
  for (std::size_t e = 0; e < n; ++e) {
    if (!(view.flags[e] & flag::has_element)) continue;
    const bool holds = elements_.acts(view, X, e) && element_intact(X, e);
    for (int a = 0; a < 9; ++a) {
      int k = static_cast<int>(e);
      if (a < 8) {
        k = points_.local_index(view.corners[8 * e + a]);
        if (k < 0) continue;
      }
      all[k]++;
      if (!holds) continue;
      intact[k]++;
      // A corner is in the 3 sub-elements of its faces, in the element and in its mirror images.
      weight_[k] += a == element_body_centre ? 6.0 : 3.0 * mirrors_.images_sharing(view.flags[k]);
    }
  }
  for (std::size_t k = 0; k < n; ++k) held_[k] = all[k] > 0 && all[k] == intact[k];
  // Many ranks: an owned particle's lattice forces read Q_i of every particle of its elements,
  // ghosts too, and Q_i holds the pairs' force on the stretch: their pairs are needed whole.
  needed_.clear();
  if (!view.owned) return;
  needed_.assign(n, 0);
  std::array<int, 9> nodes;
  for (std::size_t e = 0; e < n; ++e) {
    if (view.owned[e]) needed_[e] = 1;
    if (!elements_.acts(view, X, e, &nodes) || !acts_on_owned(view, nodes)) continue;
    for (int k : nodes) needed_[k] = 1;
  }
}

void LatticeVolume::reset_stretches(const ParticleView& view, double* X) {
  if (held_.size() != view.n) return;
  std::vector<double> ratio(view.n, 0.0);
  ElementInputs in;
  for (std::size_t e = 0; e < view.n; ++e) {
    if (!element_intact(X, e) || !elements_.gather(view, X, e, in)) continue;
    const std::array<double, 6> V = sub_element_volume_values(in.x);
    const ElementReference& ref = elements_.reference(view.h0[e]);
    for (int j = 0; j < element_sub_elements; ++j) {
      const double r = V[j] / ref.sub_volume[j];
      ratio[e] += r;
      for (int c = 0; c < 4; ++c) {
        const int k = in.nodes[element_face[j][c]];
        ratio[k] += (mirrors_.empty() ? 1.0 : mirrors_.images_sharing(view.flags[k])) * r;
      }
    }
  }
  for (std::size_t k = 0; k < view.n; ++k) {
    if (!held_[k]) continue;
    double* x = X + k * state::block;
    x[state::stretch] = std::cbrt(ratio[k] / weight_[k]);
    x[state::H] = 0;
  }
}

}  // namespace kessler
