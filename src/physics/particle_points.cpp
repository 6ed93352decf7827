#include "kessler/particle_points.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace kessler {

namespace {
// One test for a whole state row: an integer OR over the exponent checks vectorizes, where
// a branch per entry does not.
inline bool all_finite(const double* x, int n) {
  constexpr std::uint64_t exponent = 0x7ff0000000000000ULL;
  std::uint64_t bad = 0;
  for (int k = 0; k < n; ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, x + k, sizeof bits);
    bad |= static_cast<std::uint64_t>((bits & exponent) == exponent);
  }
  return bad == 0;
}
}  // namespace

void ParticlePoints::flag_trouble(std::size_t i, const char* criterion, double value) {
  if (trouble_.found) return;
  trouble_.found = true;
  trouble_.index = i;
  trouble_.criterion = criterion;
  trouble_.value = value;
}

bool ParticlePoints::evaluate_thermo(const ParticleView& view, const double* X) {
  trouble_ = Trouble{};
  const std::size_t n = view.n;
  n_real_ = n;
  thermo_.density.resize(n);
  thermo_.pressure.resize(n);
  thermo_.temperature.resize(n);
  thermo_.specific_energy.resize(n);
  thermo_.sound_speed.resize(n);
  side_.resize(n);
  xyz_.resize(3 * n);
  vel_.resize(3 * n);
  // The EOS state depends on F and S alone: a particle whose F and S are those of the last
  // evaluation (the first stage of a step after the end-of-step update, outside the elements
  // that yielded) keeps its values. Only trouble-free evaluations are remembered.
  if (thermo_inputs_.size() != 2 * n) thermo_inputs_.assign(2 * n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i) {
    const double* x = X + i * state::block;
    const double m = view.mass[i];
    for (int d = 0; d < 3; ++d) {
      xyz_[3 * i + d] = x[state::c + d];
      vel_[3 * i + d] = x[state::p + d] / m;
    }
    const double F = x[state::stretch];
    // A ghost's trouble is its owner's to report.
    const bool owned = view.is_owned(i);
    if (!all_finite(x, state::block))
      for (int k = 0; k < state::block; ++k)
        if (!std::isfinite(x[k])) {
          if (owned) flag_trouble(i, "non-finite state", x[k]);
          break;
        }
    if (thermo_inputs_[2 * i] == F && thermo_inputs_[2 * i + 1] == x[state::entropy]) continue;
    thermo_inputs_[2 * i] = std::numeric_limits<double>::quiet_NaN();
    if (evaluate_particle(view, x, i, F, owned)) {
      thermo_inputs_[2 * i] = F;
      thermo_inputs_[2 * i + 1] = x[state::entropy];
    }
  }
  return !trouble_.found;
}

bool ParticlePoints::evaluate_particle(const ParticleView& view, const double* x, std::size_t i, double F, bool owned) {
  const MaterialModel& mm = materials_[view.material[i]];
  const double m = view.mass[i], h0 = view.h0[i];
  if (!(F > 0)) {
    if (owned) flag_trouble(i, "stretch F <= 0", F);
    F = 1;
  }
  double rho = m / (reference_volume(h0) * F * F * F);
  bool clean = std::isfinite(x[state::entropy]) && F == x[state::stretch];
  // (A lower bound of 0 is exclusive: every expanded density is in range.)
  const double rho_lo = mm.eos->min_density();
  if (!(rho > rho_lo || (rho_lo > 0 && rho == rho_lo)) || rho > mm.eos->max_density()) {
    if (owned) flag_trouble(i, "density outside the EOS range", rho);
    rho = std::clamp(rho, rho_lo > 0 ? rho_lo : 1e-12 * mm.material.rho0, mm.eos->max_density());
    clean = false;
  }
  const double s = std::isfinite(x[state::entropy]) ? x[state::entropy] / m : 0.0;
  const ThermoState th = mm.eos->evaluate(rho, s);
  const double cs = std::sqrt(th.cs2);
  const double h = F * h0;
  const double area = pi * h * h;
  thermo_.density[i] = rho;
  thermo_.pressure[i] = th.P;
  thermo_.temperature[i] = th.theta;
  thermo_.specific_energy[i] = th.e;
  thermo_.sound_speed[i] = cs;
  side_[i] = PairSide{h,
                      h0,
                      rho * cs * area,
                      rho * cs * th.cv * area,
                      th.theta,
                      contact_modulus(mm.bulk_modulus, mm.modulus_exponent, h0, F, settings_.pair.stiffening),
                      m,
                      view.body[i]};
  if (settings_.pair.contact_stiffness_strength > 0 && (view.flags[i] & flag::strength)) {
    // A particle of a body with strength: its half of a contact spring takes that body's c3.
    const double r = settings_.pair.contact_stiffness_strength / settings_.pair.contact_stiffness;
    side_[i].modulus.a *= r;
    side_[i].modulus.da_dF *= r;
    side_[i].modulus.d2a_dF2 *= r;
  }
  return clean;
}

void ParticlePoints::list_reference(std::vector<double>* xyz, std::vector<double>* h) const {
  xyz->clear();
  h->clear();
  if (!list_valid_) return;
  *xyz = list_xyz_;
  *h = list_h_;
}

ParticlePoints::Placement ParticlePoints::place_at(const std::vector<double>& xyz, const std::vector<double>& h) {
  const std::size_t n = h.size();
  Placement now;
  now.xyz.assign(xyz_.begin(), xyz_.begin() + 3 * n);
  now.h.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    now.h[i] = side_[i].h;
    side_[i].h = h[i];
  }
  std::copy(xyz.begin(), xyz.end(), xyz_.begin());
  return now;
}

void ParticlePoints::place_back(const Placement& now) {
  std::copy(now.xyz.begin(), now.xyz.end(), xyz_.begin());
  for (std::size_t i = 0; i < now.h.size(); ++i) side_[i].h = now.h[i];
}

bool ParticlePoints::update_list(const ParticleView& view) {
  const std::size_t n = view.n;
  const double xi_reach = std::max(1.0, settings_.pair.contact_xi);
  const bool rebuild = list_due(view, xi_reach);
  if (rebuild) record_list_reference(view, xi_reach);
  place_images();
  if (rebuild) {
    reach_.resize(n_points_);
    for (std::size_t k = 0; k < n_points_; ++k) reach_[k] = xi_reach * side_[k].h;
    list_.build(xyz_.data(), reach_.data(), n, n_points_, skin_);
    list_valid_ = true;
  }
  return rebuild;
}

// Largest displacement and growth since the build (squared displacement), and whether a
// rebuild is due anyway: over all ranks, so that all rebuild together. A pair can enter range
// only if the two particles closed in or grew by the skin.
bool ParticlePoints::list_due(const ParticleView& view, double xi_reach) {
  const std::size_t n = view.n;
  const bool rebuild = !list_valid_ || list_h_.size() != n;
  double moved[3] = {rebuild ? 1.0 : 0.0, 0, 0};
  if (!rebuild) {
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = xyz_[3 * i] - list_xyz_[3 * i], dy = xyz_[3 * i + 1] - list_xyz_[3 * i + 1],
                   dz = xyz_[3 * i + 2] - list_xyz_[3 * i + 2];
      moved[1] = std::max(moved[1], dx * dx + dy * dy + dz * dz);
      moved[2] = std::max(moved[2], side_[i].h - list_h_[i]);
    }
  }
  if (collective_) collective_->max(moved, 3);
  return moved[0] > 0 || 2 * std::sqrt(moved[1]) + 2 * xi_reach * moved[2] >= skin_;
}

// For a rebuild: the skin, the images within reach of the planes, the positions and radii the
// list is built from, the id map and the planes that cut each body.
void ParticlePoints::record_list_reference(const ParticleView& view, double xi_reach) {
  const std::size_t n = view.n;
  double largest[2] = {0, 0};  // reference radius, reach
  for (std::size_t i = 0; i < n; ++i) {
    largest[0] = std::max(largest[0], view.h0[i]);
    largest[1] = std::max(largest[1], xi_reach * side_[i].h);
  }
  if (collective_) collective_->max(largest, 2);
  const double max_h0 = largest[0], max_reach = largest[1];
  skin_ = settings_.skin * max_h0;
  mirrors_.select(xyz_.data(), n, view.flags, 2 * max_reach + skin_);
  list_xyz_.assign(xyz_.begin(), xyz_.begin() + 3 * n);
  int max_id = -1;
  for (std::size_t i = 0; i < n; ++i) max_id = std::max(max_id, view.id[i]);
  local_of_id_.assign(static_cast<std::size_t>(max_id + 1), -1);
  for (std::size_t i = 0; i < n; ++i) local_of_id_[view.id[i]] = static_cast<int>(i);
  list_h_.resize(n);
  for (std::size_t i = 0; i < n; ++i) list_h_[i] = side_[i].h;
  mark_body_planes(view);
}

// The planes that cut each body (over all ranks: a rank may hold none of a body's particles on a
// plane). At a list build, where every rank rebuilds together, not where bonds change.
void ParticlePoints::mark_body_planes(const ParticleView& view) {
  const std::size_t n = view.n;
  int bodies = 0;
  for (std::size_t i = 0; i < n; ++i) bodies = std::max(bodies, view.body[i] + 1);
  if (collective_) {
    double b = bodies;
    collective_->max(&b, 1);
    bodies = static_cast<int>(b);
  }
  body_planes_.assign(static_cast<std::size_t>(bodies), 0);
  for (std::size_t i = 0; i < n; ++i) body_planes_[view.body[i]] |= view.flags[i] >> flag::on_plane_shift & 0x3f;
  if (collective_ && bodies > 0) collective_->bit_or(body_planes_.data(), bodies);
}

// Images follow their sources.
void ParticlePoints::place_images() {
  const std::size_t n = n_real_;
  const std::size_t n_img = mirrors_.count();
  n_points_ = n + n_img;
  xyz_.resize(3 * n_points_);
  vel_.resize(3 * n_points_);
  side_.resize(n_points_);
  const auto& src = mirrors_.source();
  for (std::size_t q = 0; q < n_img; ++q) {
    const std::size_t g = n + q, s = static_cast<std::size_t>(src[q]);
    mirrors_.place(q, &xyz_[3 * s], &vel_[3 * s], &xyz_[3 * g], &vel_[3 * g]);
    side_[g] = side_[s];
  }
}

ListedPair ParticlePoints::listed_pair(std::size_t p) const {
  const auto& real = list_.real_pairs();
  if (p < real.size()) return ListedPair{real[p][0], real[p][1], real[p][1], 0, true};
  const auto& g = list_.ghost_pairs()[p - real.size()];
  const std::size_t image = static_cast<std::size_t>(g[1]) - n_real_;
  return ListedPair{g[0], g[1], mirrors_.source()[image], mirrors_.crossed()[image], false};
}

}  // namespace kessler
