#include "kessler/element_responses.hpp"

namespace kessler {

// Bonded model: an element binds its particles while it acts. An image belongs to the same
// lattice only through planes that cut the body (it continues into its mirror image there).
bool ElementResponses::acts(const ParticleView& view, const double* X, std::size_t e, std::array<int, 9>* nodes) const {
  if (!view.corners || !(view.flags[e] & flag::has_element)) return false;
  if (X[e * state::block + state::bond] == 0) return false;
  for (int a = 0; a < 8; ++a) {
    const int k = points_.local_index(view.corners[8 * e + a]);
    if (k < 0) return false;
    if (nodes) (*nodes)[a] = k;
  }
  if (nodes) (*nodes)[8] = static_cast<int>(e);
  return true;
}

const ElementReference& ElementResponses::reference(double h0) {
  for (const auto& r : element_refs_)
    if (r.first == h0) return r.second;
  const double a = h0 / reference_radius(1.0);
  element_refs_.emplace_back(h0, make_element_reference(cube_element_positions(Eigen::Vector3d::Zero(), a)));
  return element_refs_.back().second;
}

bool ElementResponses::gather(const ParticleView& view, const double* X, std::size_t e, ElementInputs& in) const {
  if (!acts(view, X, e, &in.nodes)) return false;  // released (its particles are hydrodynamic) or a corner gone
  const double* s = X + e * state::block;
  in.internal.d = s[state::deviatoric_damage];
  in.internal.D = s[state::normal_damage];
  for (int a = 0; a < 9; ++a) {
    const double* q = X + static_cast<std::size_t>(in.nodes[a]) * state::block;
    in.x[a] = Eigen::Vector3d(q[state::c], q[state::c + 1], q[state::c + 2]);
    in.stretch[a] = q[state::stretch];
    in.mass[a] = view.mass[in.nodes[a]];
  }
  const double* ep = s + state::plastic_strain;
  in.internal.plastic_strain << ep[0], ep[5], ep[4], ep[5], ep[1], ep[3], ep[4], ep[3], ep[2];
  in.internal.tie_offset = Eigen::Vector3d(s[state::tie_offset], s[state::tie_offset + 1], s[state::tie_offset + 2]);
  return true;
}

double ElementResponses::centre_tie_stiffness(const MaterialModel& mm, double h0) const {
  return settings_.lattice_centre_stiffness * (mm.bulk_modulus + 4.0 / 3.0 * mm.shear_modulus) * h0 / reference_radius(1.0);
}

ElementResult ElementResponses::respond(const ParticleView& view, std::size_t e, const ElementInputs& in) {
  const MaterialModel& mm = materials_[view.material[e]];
  // Lattice volume: no volumetric term in the element (the lattice carries it through J_i).
  const double K = settings_.lattice ? 0.0 : settings_.element_bulk_coefficient * mm.bulk_modulus;
  return element_response(reference(view.h0[e]), in.x, in.stretch, in.mass, in.internal, mm.shear_modulus, K,
                          settings_.quadrature,
                          settings_.bonded ? VolumeLaw::two_sided : VolumeLaw::tension, settings_.hourglass_fraction,
                          settings_.lattice ? centre_tie_stiffness(mm, view.h0[e]) : 0.0);
}

void ElementResponses::response_inputs(const ElementInputs& in, std::array<double, 47>& key) {
  double* k = key.data();
  for (int a = 0; a < 9; ++a)
    for (int d = 0; d < 3; ++d) *k++ = in.x[a][d];
  for (int a = 0; a < 9; ++a) *k++ = in.stretch[a];
  const Eigen::Matrix3d& E = in.internal.plastic_strain;
  *k++ = E(0, 0), *k++ = E(1, 1), *k++ = E(2, 2), *k++ = E(1, 2), *k++ = E(0, 2), *k++ = E(0, 1);
  *k++ = in.internal.d;
  *k++ = in.internal.D;
  for (int d = 0; d < 3; ++d) *k++ = in.internal.tie_offset[d];
}

void ElementResponses::remember(std::size_t e, const ElementInputs& in, const ElementResult& r) {
  if (response_cache_.size() <= e) return;
  CachedResponse& cached = response_cache_[e];
  response_inputs(in, cached.inputs);
  cached.result = r;
  response_cached_[e] = 1;
}

}  // namespace kessler
