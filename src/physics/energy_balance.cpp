#include "kessler/energy_balance.hpp"

namespace kessler {

void add_particle_energy(const ParticleView& view, const double* X, const MirrorImages& mirrors,
                         const ModelSettings& settings, const std::vector<double>& specific_energy,
                         const std::vector<double>& contact_energy, EnergyBalance& b) {
  for (std::size_t i = 0; i < view.n; ++i) {
    if (!view.is_owned(i)) continue;
    b.particles++;
    const double* x = X + i * state::block;
    const double w = mirrors.multiplicity(view.flags[i]);
    const double m = view.mass[i], M = stretch_inertia_scale(settings, view.flags[i]) * stretch_inertia(m, view.h0[i]);
    const double p2 = x[state::p] * x[state::p] + x[state::p + 1] * x[state::p + 1] + x[state::p + 2] * x[state::p + 2];
    b.kinetic += w * (0.5 * p2 / m + 0.5 * x[state::H] * x[state::H] / M);
    b.internal += w * m * specific_energy[i];
    b.contact += w * contact_energy[i];
    b.entropy += w * x[state::entropy];
    b.mass += w * m;
    for (int d = 0; d < 3; ++d) b.momentum[d] += w * x[state::p + d];
  }
  // A plane normal to axis d makes the mirrored momentum along d cancel.
  for (int d = 0; d < 3; ++d)
    if (mirrors.momentum_cancels(d)) b.momentum[d] = 0;
}

}  // namespace kessler
