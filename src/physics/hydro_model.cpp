#include "kessler/hydro_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <type_traits>

namespace kessler {
namespace {
constexpr double element_coupling_safety = 2.0;
}  // namespace

const char* step_mode_name(StepMode mode) {
  switch (mode) {
    case StepMode::acoustic: return "acoustic";
    case StepMode::contact: return "contact";
    case StepMode::breathing: return "breathing";
    case StepMode::element: return "element";
    case StepMode::approach: return "approach";
  }
  return "?";
}

MaterialModel::MaterialModel(const Material& m)
    : material(m), eos(make_eos(m)), bulk_modulus(m.reference_bulk_modulus()),
      modulus_exponent(m.bulk_modulus_exponent()), shear_modulus(m.G0) {}

HydroModel::HydroModel(std::vector<MaterialModel> materials, ModelSettings settings, MirrorImages mirrors)
    : materials_(std::move(materials)), settings_(settings), mirrors_(std::move(mirrors)) {
  if (settings_.pair.contact_xi <= 0) throw std::invalid_argument("contact xi must be > 0");
}

void HydroModel::flag_trouble(std::size_t i, const char* criterion, double value) {
  if (trouble_.found) return;
  trouble_.found = true;
  trouble_.index = i;
  trouble_.criterion = criterion;
  trouble_.value = value;
}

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

bool HydroModel::evaluate_thermo(const ParticleView& view, const double* X) {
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
    const MaterialModel& mm = materials_[view.material[i]];
    const double m = view.mass[i], h0 = view.h0[i];
    for (int d = 0; d < 3; ++d) {
      xyz_[3 * i + d] = x[state::c + d];
      vel_[3 * i + d] = x[state::p + d] / m;
    }
    double F = x[state::stretch];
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
                        m};
    if (settings_.pair.contact_stiffness_strength > 0 && (view.flags[i] & flag::strength)) {
      // A particle of a body with strength: its half of a contact spring takes that body's c3.
      const double r = settings_.pair.contact_stiffness_strength / settings_.pair.contact_stiffness;
      side_[i].modulus.a *= r;
      side_[i].modulus.da_dF *= r;
      side_[i].modulus.d2a_dF2 *= r;
    }
    if (clean) {
      thermo_inputs_[2 * i] = F;
      thermo_inputs_[2 * i + 1] = x[state::entropy];
    }
  }
  return !trouble_.found;
}

void HydroModel::list_reference(std::vector<double>* xyz, std::vector<double>* h) const {
  xyz->clear();
  h->clear();
  if (!list_valid_) return;
  *xyz = list_xyz_;
  *h = list_h_;
}

void HydroModel::restore_list(const ParticleView& view, const double* X, const std::vector<double>& xyz,
                              const std::vector<double>& h) {
  const std::size_t n = view.n;
  if (xyz.size() != 3 * n || h.size() != n) return;  // none saved: the next evaluation builds one
  evaluate_thermo(view, X);
  // Build as the saved run did, from its positions and radii of then; then back to now.
  const std::vector<double> now_xyz(xyz_.begin(), xyz_.begin() + 3 * n);
  std::vector<double> now_h(n);
  for (std::size_t i = 0; i < n; ++i) {
    now_h[i] = side_[i].h;
    side_[i].h = h[i];
  }
  std::copy(xyz.begin(), xyz.end(), xyz_.begin());
  list_valid_ = false;
  update_list(view, X);
  std::copy(now_xyz.begin(), now_xyz.end(), xyz_.begin());
  for (std::size_t i = 0; i < n; ++i) side_[i].h = now_h[i];
}

void HydroModel::update_list(const ParticleView& view, const double* X) {
  const std::size_t n = view.n;
  const double xi_reach = std::max(1.0, settings_.pair.contact_xi);
  bool rebuild = !list_valid_ || list_h_.size() != n;
  // Largest displacement and growth since the build (squared displacement), and whether a
  // rebuild is due anyway: over all ranks, so that all rebuild together.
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
  // A pair can enter range only if the two particles closed in or grew by the skin.
  rebuild = moved[0] > 0 || 2 * std::sqrt(moved[1]) + 2 * xi_reach * moved[2] >= skin_;
  if (rebuild) {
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
    // The planes that cut each body (over all ranks: a rank may hold none of a body's particles
    // on a plane). Here, where every rank rebuilds together, not where bonds change.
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
  if (rebuild) {
    reach_.resize(n_points_);
    for (std::size_t k = 0; k < n_points_; ++k) reach_[k] = xi_reach * side_[k].h;
    list_.build(xyz_.data(), reach_.data(), n, n_points_, skin_);
    list_valid_ = true;
  }
  if (rebuild || bonds_changed_) mark_bound_pairs(view, X);
}

// Bonded model: the contact penalty is off between two particles of one body that intact
// elements hold (each is a corner or the body centre of an acting element). The elements carry
// the whole interaction of the intact lattice: its second neighbours (corners along an edge,
// neighbouring body centres, a apart) come within contact reach (0.866 a) once the lattice is
// compressed by 13 % along a cube axis, and their penalty would then resist plastic flow like
// an elastic spring that never yields. An image belongs to the same lattice only through planes
// that cut the body (it continues into its mirror image there); a body off a plane meets its
// image, e.g. the anvil of a Taylor test, by contact.
bool HydroModel::element_acts(const ParticleView& view, const double* X, std::size_t e,
                              std::array<int, 9>* nodes) const {
  if (!view.corners || !(view.flags[e] & flag::has_element)) return false;
  if (X[e * state::block + state::bond] == 0) return false;
  for (int a = 0; a < 8; ++a) {
    const int id = view.corners[8 * e + a];
    if (id < 0 || static_cast<std::size_t>(id) >= local_of_id_.size() || local_of_id_[id] < 0) return false;
    if (nodes) (*nodes)[a] = local_of_id_[id];
  }
  if (nodes) (*nodes)[8] = static_cast<int>(e);
  return true;
}

bool HydroModel::limbo_pair(const ParticleView& view, int i, int j) const {
  auto binds = [&](int centre, int k) {
    if (!limbo_[centre]) return false;
    const int* c = view.corners + 8 * static_cast<std::size_t>(centre);
    for (int a = 0; a < 8; ++a)
      if (c[a] == view.id[k]) return true;
    return false;
  };
  return binds(i, j) || binds(j, i);
}

bool HydroModel::lattice_pair(const ParticleView& view, int i, int j, int crossed) const {
  if (settings_.lattice) {
    if (!slaved_[i] || !slaved_[j] || view.body[i] != view.body[j]) return false;
  } else if (held_[i] == 0 || held_[j] == 0 || view.body[i] != view.body[j]) {
    return false;
  }
  return (crossed & ~body_planes_[view.body[i]]) == 0;
}

void HydroModel::mark_bound_pairs(const ParticleView& view, const double* X) {
  bonds_changed_ = false;
  const auto& real = list_.real_pairs();
  const auto& ghost = list_.ghost_pairs();
  bound_real_.assign(real.size(), 0);
  bound_ghost_.assign(ghost.size(), 0);
  held_.assign(n_real_, 0);
  limbo_.assign(n_real_, 0);
  grace_listed_.clear();
  if (!settings_.bonded || !view.corners) return;
  // Eroded elements that still act (waiting to release) hold only their own corner-centre pairs.
  std::array<int, 9> nodes;
  for (std::size_t e = 0; e < n_real_; ++e) {
    if (!element_acts(view, X, e, &nodes)) continue;
    const double* s = X + e * state::block;
    if (eroded(s[state::deviatoric_damage], s[state::normal_damage])) {
      limbo_[e] = 1;
      continue;
    }
    for (int node : nodes) held_[node]++;
  }
  if (settings_.lattice) mark_lattice(view, X);
  // Pairs in grace that are not listed have separated beyond reach: their grace ends here.
  decltype(grace_) listed_grace;
  // The ids with a pair in grace: a listed pair is looked up only if both have one (the hash
  // lookups were 7 % of a sphere-on-plate run while elements fail).
  std::vector<char> has_grace;
  if (!grace_.empty()) {
    has_grace.assign(local_of_id_.size(), 0);
    for (const PairKey& key : grace_)
      for (int id : {key.lo, key.hi})
        if (id >= 0 && static_cast<std::size_t>(id) < has_grace.size()) has_grace[id] = 1;
  }
  auto may_be_in_grace = [&](int id) {
    return id < 0 || static_cast<std::size_t>(id) >= has_grace.size() || has_grace[id];
  };
  auto in_grace = [&](int i, int j, int crossed_planes, std::size_t p) {
    if (grace_.empty() || !may_be_in_grace(view.id[i]) || !may_be_in_grace(view.id[j])) return false;
    const PairKey key = pair_key(view, i, j, crossed_planes);
    if (!grace_.count(key)) return false;
    listed_grace.insert(key);
    grace_listed_.push_back(p);
    return true;
  };
  for (std::size_t p = 0; p < real.size() + ghost.size(); ++p) {
    const ListedPair q = listed_pair(p);
    char& bound = q.real ? bound_real_[p] : bound_ghost_[p - real.size()];
    bound = lattice_pair(view, q.i, q.partner, q.crossed) || limbo_pair(view, q.i, q.partner);
    if (in_grace(q.i, q.partner, q.crossed, p)) bound = 1;
  }
  const auto& src = mirrors_.source();
  if (listed_grace.size() != grace_.size()) {
    // An unlisted pair in grace has separated beyond reach if its lower-id particle is owned
    // here (its owner lists what one rank would) or both its particles are here; else it
    // stays, as its owner decides.
    for (const PairKey& key : grace_) {
      if (listed_grace.count(key)) continue;
      const bool here = key.lo < static_cast<int>(local_of_id_.size()) && key.hi < static_cast<int>(local_of_id_.size()) &&
                        local_of_id_[key.lo] >= 0 && local_of_id_[key.hi] >= 0;
      const bool owner = owns_lower(view, key);
      if (!collective_ || owner || here) {
        if (collective_ && owner) grace_changes_.ended.push_back({key.lo, key.hi, key.crossed});
      } else {
        listed_grace.insert(key);
      }
    }
  }
  grace_.swap(listed_grace);
  // Per particle, the listed pairs it is in (real pairs q, then ghost pairs real.size() + q, by
  // their real particle and by the image's source): what a release of its element unbinds.
  pairs_start_.assign(n_real_ + 1, 0);
  for (const auto& pr : real) pairs_start_[pr[0] + 1]++, pairs_start_[pr[1] + 1]++;
  for (const auto& pr : ghost) {
    const int s = src[static_cast<std::size_t>(pr[1]) - n_real_];
    pairs_start_[pr[0] + 1]++;
    if (s != pr[0]) pairs_start_[s + 1]++;
  }
  for (std::size_t i = 0; i < n_real_; ++i) pairs_start_[i + 1] += pairs_start_[i];
  pairs_of_.resize(pairs_start_[n_real_]);
  std::vector<int> fill(pairs_start_.begin(), pairs_start_.end() - 1);
  for (std::size_t q = 0; q < real.size(); ++q) pairs_of_[fill[real[q][0]]++] = static_cast<int>(q), pairs_of_[fill[real[q][1]]++] = static_cast<int>(q);
  for (std::size_t q = 0; q < ghost.size(); ++q) {
    const int p = static_cast<int>(real.size() + q);
    pairs_of_[fill[ghost[q][0]]++] = p;
    const int s = src[static_cast<std::size_t>(ghost[q][1]) - n_real_];
    if (s != ghost[q][0]) pairs_of_[fill[s]++] = p;
  }
}

void HydroModel::mark_lattice(const ParticleView& view, const double* X) {
  slaved_.assign(n_real_, 0);
  lattice_weight_.assign(n_real_, 0.0);
  // A particle is held by the lattice when every element it belongs to acts and is intact.
  std::vector<int> all(n_real_, 0), intact(n_real_, 0);
  for (std::size_t e = 0; e < n_real_; ++e) {
    if (!(view.flags[e] & flag::has_element)) continue;
    const bool holds = element_acts(view, X, e) && intact_element(X, e);
    for (int a = 0; a < 9; ++a) {
      int k = static_cast<int>(e);
      if (a < 8) {
        const int id = view.corners[8 * e + a];
        if (id < 0 || static_cast<std::size_t>(id) >= local_of_id_.size() || local_of_id_[id] < 0) continue;
        k = local_of_id_[id];
      }
      all[k]++;
      if (!holds) continue;
      intact[k]++;
      // A corner is in the 3 sub-elements of its faces, in the element and in its mirror images.
      lattice_weight_[k] += a == element_body_centre ? 6.0 : 3.0 * mirrors_.images_sharing(view.flags[k]);
    }
  }
  for (std::size_t k = 0; k < n_real_; ++k) slaved_[k] = all[k] > 0 && all[k] == intact[k];
  // Many ranks: an owned particle's lattice forces read Q_i of every particle of its elements,
  // ghosts too, and Q_i holds the pairs' force on the stretch: their pairs are needed whole.
  lattice_needed_.clear();
  if (!view.owned) return;
  lattice_needed_.assign(n_real_, 0);
  std::array<int, 9> nodes;
  for (std::size_t e = 0; e < n_real_; ++e) {
    if (view.owned[e]) lattice_needed_[e] = 1;
    if (!element_acts(view, X, e, &nodes) || !acts_on_owned(view, nodes)) continue;
    for (int k : nodes) lattice_needed_[k] = 1;
  }
}

void HydroModel::reset_lattice_stretches(const ParticleView& view, double* X) {
  if (slaved_.size() != view.n) return;
  std::vector<double> ratio(view.n, 0.0);
  ElementInputs in;
  for (std::size_t e = 0; e < view.n; ++e) {
    if (!intact_element(X, e) || !gather_element(view, X, e, in)) continue;
    const std::array<double, 6> V = sub_element_volume_values(in.x);
    const ElementReference& ref = element_reference(view.h0[e]);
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
    if (!slaved_[k]) continue;
    double* x = X + k * state::block;
    x[state::stretch] = std::cbrt(ratio[k] / lattice_weight_[k]);
    x[state::H] = 0;
  }
}

bool HydroModel::prepare(const ParticleView& view, const double* X) {
  if (response_cache_.size() != view.n) {
    response_cache_.assign(view.n, CachedResponse());
    response_cached_.assign(view.n, 0);
  }
  bool ok;
  {
    PhaseScope phase(observer_, Phase::thermo);
    ok = evaluate_thermo(view, X);
  }
  PhaseScope phase(observer_, Phase::neighbours);
  update_list(view, X);
  return ok;
}

// Every listed pair within range that acts on an owned particle: visit(i, j, result, real_j).
// Real pairs first, then real-image pairs (j indexes the image point; its share is left to the
// mirror pair).
template <class Visit>
void HydroModel::for_each_pair(const ParticleView& view, Visit&& visit) const {
  using V3 = Eigen::Map<const Eigen::Vector3d>;
  PairResult r;
  auto sweep = [&](const std::vector<std::array<int, 2>>& pairs, const std::vector<char>& bound, bool real) {
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const int i = pairs[q][0], j = pairs[q][1];
      if (lattice_needed_.empty() ? !acts_on_owned(view, i, j, real) : !(lattice_needed_[i] || (real && lattice_needed_[j])))
        continue;
      if (pair_interaction(V3(&xyz_[3 * i]), V3(&xyz_[3 * j]), V3(&vel_[3 * i]), V3(&vel_[3 * j]), side_[i], side_[j],
                           settings_.pair, r, !bound[q]))
        visit(i, j, r, real);
    }
  };
  sweep(list_.real_pairs(), bound_real_, true);
  sweep(list_.ghost_pairs(), bound_ghost_, false);
}

const ElementReference& HydroModel::element_reference(double h0) {
  for (const auto& r : element_refs_)
    if (r.first == h0) return r.second;
  const double a = h0 / reference_radius(1.0);
  element_refs_.emplace_back(h0, make_element_reference(cube_element_positions(Eigen::Vector3d::Zero(), a)));
  return element_refs_.back().second;
}

bool HydroModel::gather_element(const ParticleView& view, const double* X, std::size_t e, ElementInputs& in) const {
  if (!element_acts(view, X, e, &in.nodes)) return false;  // released (its particles are hydrodynamic) or a corner gone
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

// Lattice volume: the body centre's tie to its corners, lattice_centre_stiffness (K + 4/3 mu) a.
double HydroModel::centre_tie_stiffness(const MaterialModel& mm, double h0) const {
  return settings_.lattice_centre_stiffness * (mm.bulk_modulus + 4.0 / 3.0 * mm.shear_modulus) * h0 / reference_radius(1.0);
}

ElementResult HydroModel::respond(const ParticleView& view, std::size_t e, const ElementInputs& in) {
  const MaterialModel& mm = materials_[view.material[e]];
  // Lattice volume: no volumetric term in the element (the lattice carries it through J_i).
  const double K = settings_.lattice ? 0.0 : settings_.element_bulk_coefficient * mm.bulk_modulus;
  return element_response(element_reference(view.h0[e]), in.x, in.stretch, in.mass, in.internal, mm.shear_modulus, K,
                          settings_.quadrature,
                          settings_.bonded ? VolumeLaw::two_sided : VolumeLaw::tension, settings_.hourglass_fraction,
                          settings_.lattice ? centre_tie_stiffness(mm, view.h0[e]) : 0.0);
}

// Every acting element of the particles here with an owned particle: visit(inputs, forces),
// the inputs holding the 9 local indices (corners 0..7, body centre 8). An element acts until
// it releases its particles (bonded: once fully damaged and its stored energy covers the
// contact energy that appears; report: when fully damaged) and while all its particles exist
// (a deleted corner removes the element).
// After prepare() (which sizes the response cache).
template <class Visit>
void HydroModel::for_each_element(const ParticleView& view, const double* X, Visit&& visit) {
  ElementInputs in;
  std::array<double, 47> key;
  for (std::size_t e = 0; e < view.n; ++e) {
    if (!gather_element(view, X, e, in) || !acts_on_owned(view, in.nodes)) continue;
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

void HydroModel::response_inputs(const ElementInputs& in, std::array<double, 47>& key) {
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

void HydroModel::remember_response(std::size_t e, const ElementInputs& in, const ElementResult& r) {
  if (response_cache_.size() <= e) return;
  CachedResponse& cached = response_cache_[e];
  response_inputs(in, cached.inputs);
  cached.result = r;
  response_cached_[e] = 1;
}

bool HydroModel::rhs(const ParticleView& view, const double* X, double* Xdot) {
  const bool ok = prepare(view, X);
  const std::size_t n = view.n;
  const PairCoefficients& coef = settings_.pair;
  sums_.assign(n, ParticleSums{});

  auto relative_speed2 = [&](int i, int j) {
    const double dx = vel_[3 * i] - vel_[3 * j], dy = vel_[3 * i + 1] - vel_[3 * j + 1],
                 dz = vel_[3 * i + 2] - vel_[3 * j + 2];
    return dx * dx + dy * dy + dz * dz;
  };
  std::optional<PhaseScope> phase;
  phase.emplace(observer_, Phase::pair_forces);
  for_each_pair(view, [&](int i, int j, const PairResult& r, bool real_j) {
    ParticleSums& si = sums_[i];
    for (int d = 0; d < 3; ++d) si.force[d] += r.force_i[d];
    si.stretch_force += r.stretch_force_i;
    // The pair's dissipation is split half and half (frame-independent, >= 0 for each).
    si.dissipation += 0.5 * r.dissipation;
    si.heat += r.heat_to_i;
    si.stiffness += r.neighbour_stiffness;
    si.pair_stretch_stiffness += r.stretch_stiffness_i;
    double kee[6] = {0, 0, 0, 0, 0, 0};  // k e e^T
    if (r.neighbour_stiffness > 0) {
      const double dx = xyz_[3 * i] - xyz_[3 * j], dy = xyz_[3 * i + 1] - xyz_[3 * j + 1],
                   dz = xyz_[3 * i + 2] - xyz_[3 * j + 2];
      const double s = r.neighbour_stiffness / (dx * dx + dy * dy + dz * dz);
      kee[0] = s * dx * dx, kee[1] = s * dy * dy, kee[2] = s * dz * dz;
      kee[3] = s * dx * dy, kee[4] = s * dy * dz, kee[5] = s * dz * dx;
      for (int c = 0; c < 6; ++c) si.contact_tensor[c] += kee[c];
    }
    const double w2 = relative_speed2(i, j);
    si.relative_speed2 = std::max(si.relative_speed2, w2);
    if (!real_j) return;  // an image: its share belongs to the mirror pair
    ParticleSums& sj = sums_[j];
    for (int d = 0; d < 3; ++d) sj.force[d] -= r.force_i[d];
    sj.stretch_force += r.stretch_force_j;
    sj.dissipation += 0.5 * r.dissipation;
    sj.heat -= r.heat_to_i;
    sj.stiffness += r.neighbour_stiffness;
    sj.pair_stretch_stiffness += r.stretch_stiffness_j;
    for (int c = 0; c < 6; ++c) sj.contact_tensor[c] += kee[c];
    sj.relative_speed2 = std::max(sj.relative_speed2, w2);
  });
  // Element strength: deviatoric and tension forces on the 9 centres and stretches. An element
  // never lies on a plane (its body centre is half a cell off), but a corner on a plane also
  // belongs to the element's mirror images (method.md §11): they add the reflections of the
  // element's force on it, i.e. its tangential part once per image, and the same stretch force.
  phase.reset();
  phase.emplace(observer_, Phase::element_forces);
  const double radius_per_edge = reference_radius(1.0);
  // Elements with a node on a symmetry plane take the image factors and constrained axes; for
  // the rest (almost all) they are 1 and none, known at compile time, so the same sums fold.
  auto scatter = [&](const ElementInputs& in, const ElementForces& r, auto on_plane) {
    constexpr bool mirrored = decltype(on_plane)::value;
    const std::array<int, 9>& nodes = in.nodes;
    bool fixed[9][3] = {};
    double images[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    for (int a = 0; a < 9; ++a) {
      const int k = nodes[a];
      ParticleSums& sk = sums_[k];
      if constexpr (mirrored) {
        mirrors_.constrained_axes(view.flags[k], fixed[a]);
        images[a] = mirrors_.images_sharing(view.flags[k]);
      }
      for (int d = 0; d < 3; ++d) sk.force[d] += fixed[a][d] ? 0.0 : images[a] * r.centre_force[a][d];
      sk.stretch_force += images[a] * r.stretch_force[a];
      sk.in_element = 1;
    }
    // Stiffness of the volumetric term for the stable step, from the reference element of edge
    // a: sum_j |dV_j/dx|^2 / V0_j is 4 a for the body centre and about a/2 for a corner; on the
    // stretches sum_j V0_j (3 w_k / W_j)^2 is 9/4 a^3 and 9/128 a^3. Each sub-element's term
    // moves the centres and stretches of its 5 particles together, so the particle's two
    // frequencies add (below) and the coupling between its neighbours is covered by a factor
    // element_coupling_safety (measured on the shaken block of test_strength_dynamics).
    const MaterialModel& mm = materials_[view.material[nodes[8]]];
    const double Kv = settings_.lattice ? 0.0 : element_coupling_safety * settings_.element_bulk_coefficient * mm.bulk_modulus;
    const double edge = view.h0[nodes[8]] / radius_per_edge;
    for (int a = 0; a < 9; ++a) {
      const bool centre = a == element_body_centre;
      ParticleSums& sk = sums_[nodes[a]];
      sk.element_stiffness += images[a] * Kv * edge * (centre ? 4.0 : 0.5);
      sk.stretch_stiffness += images[a] * Kv * edge * edge * edge * (centre ? 9.0 / 4.0 : 9.0 / 128.0);
    }
    if (settings_.lattice) {
      // The centre tie: k on the body centre, k/64 on each corner.
      const double tie = centre_tie_stiffness(mm, view.h0[nodes[8]]);
      for (int a = 0; a < 9; ++a) sums_[nodes[a]].element_stiffness += images[a] * tie * (a == element_body_centre ? 1.0 : 1.0 / 64.0);
    }
    // Tangential viscosity between each corner and the body centre (method.md §6), the pair
    // viscosity's counterpart for the relative motion the contacts do not damp. A corner on a
    // plane has this pair in the element's images too, like the elastic forces above.
    // Centres from the gathered inputs, velocities p/m from the state rows the gather brought
    // into cache (the same numbers as xyz_ and vel_). The body centre's sums are carried in
    // registers over its 8 corners (a corner is never the body centre), added in the same order.
    const int b = nodes[8];
    const double* pb = X + static_cast<std::size_t>(b) * state::block + state::p;
    const double mb = in.mass[8];
    const Eigen::Vector3d vb(pb[0] / mb, pb[1] / mb, pb[2] / mb);
    const double rho_cs_A_b = side_[b].rho_cs_A;
    ParticleSums& sb = sums_[b];
    double force_b[3] = {sb.force[0], sb.force[1], sb.force[2]};
    double dissipation_b = sb.dissipation;
    for (int a = 0; a < 8; ++a) {
      const int k = nodes[a];
      Eigen::Vector3d e = in.x[a] - in.x[8];
      const double r2 = e.squaredNorm();
      if (!(r2 > 0)) continue;
      e /= std::sqrt(r2);
      const double* pk = X + static_cast<std::size_t>(k) * state::block + state::p;
      const double mk = in.mass[a];
      Eigen::Vector3d w(pk[0] / mk - vb[0], pk[1] / mk - vb[1], pk[2] / mk - vb[2]);
      w -= w.dot(e) * e;
      const double nu = settings_.tangential_viscosity * 0.5 * (side_[k].rho_cs_A + rho_cs_A_b);
      ParticleSums& sk = sums_[k];
      for (int d = 0; d < 3; ++d) {
        if (!fixed[a][d]) sk.force[d] -= images[a] * nu * w[d];
        force_b[d] += nu * w[d];
      }
      const double dissipation = nu * w.squaredNorm();
      sk.dissipation += images[a] * 0.5 * dissipation;
      dissipation_b += 0.5 * dissipation;
    }
    for (int d = 0; d < 3; ++d) sb.force[d] = force_b[d];
    sb.dissipation = dissipation_b;
  };
  // Lattice volume of an intact element (method: docs/method.md §2a). U = sum_i m_i u(rho0_i / J_i,
  // s_i) for the particles it holds, J_i = (1/Omega_i) sum over their sub-elements j of
  // V^(j)/V0^(j), so the force on centre k is sum_j pi_j dV^(j)/dx_k with
  // pi_j = (1/V0^(j)) sum_{i in j} Q_i / Omega_i, where Q_i = -dU/dJ_i = V0_i P_i plus the pairs'
  // force on the stretch through dF_i/dJ_i = 1/(3 F_i^2). A sub-element bulk viscosity
  // p_v = -c1 rho cs h (dV^(j)/dt)/(3 V0^(j)) stands for the particle's, whose stretch the
  // lattice now sets; its dissipation goes to the five particles by mass share.
  // Q_i / Omega_i of each held particle, once: its sums hold the pairs' stretch force by now (the
  // elements add none to a held particle's stretch without the bonded volumetric term).
  if (settings_.lattice) {
    lattice_load_.assign(n_real_, 0.0);
    for (std::size_t k = 0; k < n_real_ && k < n; ++k) {
      if (!slaved_[k]) continue;
      const double F = X[k * state::block + state::stretch];
      const double Q = reference_volume(view.h0[k]) * thermo_.pressure[k] + sums_[k].stretch_force / (3 * F * F);
      lattice_load_[k] = Q / lattice_weight_[k];
    }
  }
  auto add_lattice_forces = [&](const ElementInputs& in, ElementForces& f) {
    const int b = in.nodes[8];
    if (!intact_element(X, static_cast<std::size_t>(b))) return;  // its sub-elements hold no particle's volume
    const SubElementVolumes sv = sub_element_volumes(in.x);
    const ElementReference& ref = element_reference(view.h0[b]);
    double q[9], images[9], share[9], rho[9], h[9], cs[9];
    // The element's shares of the particles' sums, added to them once at the end.
    double dissipation_of[9] = {}, ratio_of[9] = {}, rate_of[9] = {};
    std::array<Eigen::Vector3d, 9> v;
    for (int a = 0; a < 9; ++a) {
      const int k = in.nodes[a];
      const double* x = X + static_cast<std::size_t>(k) * state::block;
      v[a] = Eigen::Vector3d(x[state::p], x[state::p + 1], x[state::p + 2]) / in.mass[a];
      images[a] = mirrors_.empty() ? 1.0 : mirrors_.images_sharing(view.flags[k]);
      q[a] = lattice_load_[k];
      rho[a] = thermo_.density[k];
      h[a] = side_[k].h;
      cs[a] = thermo_.sound_speed[k];
      share[a] = in.mass[a] * (a == element_body_centre ? 1.0 / 6.0 : 1.0 / 24.0);
    }
    for (int j = 0; j < element_sub_elements; ++j) {
      const int* face = element_face[j];
      const int nodes_j[5] = {face[0], face[1], face[2], face[3], element_body_centre};
      const double V0 = ref.sub_volume[j];
      double rate = 0, pi = 0, rho_j = 0, h_j = 0, cs_j = 0, total_share = 0;
      for (int c = 0; c < 5; ++c) {
        const int a = nodes_j[c];
        rate += sv.gradient[j][c].dot(v[a]);
        pi += q[a];
        rho_j += share[a] * rho[a];
        h_j += share[a] * h[a];
        cs_j += share[a] * cs[a];
        total_share += share[a];
      }
      rate /= V0;  // dJ^(j)/dt
      const double per_share = 1.0 / total_share;
      rho_j *= per_share;
      h_j *= per_share;
      cs_j *= per_share;
      // Shock viscosity: linear in the rate, and quadratic in compression (von Neumann-Richtmyer).
      const double l = 2 * h_j;
      const double p_v = -rho_j * l *
                         (settings_.lattice_linear_viscosity * cs_j + settings_.lattice_quadratic_viscosity * l * std::max(-rate, 0.0)) *
                         rate;
      pi = pi / V0 + p_v;
      for (int c = 0; c < 5; ++c) f.centre_force[nodes_j[c]] += pi * sv.gradient[j][c];
      const double dissipation_per_share = -p_v * rate * V0 * per_share;  // >= 0
      const double ratio = sv.V[j] / V0;
      for (int a : nodes_j) {
        dissipation_of[a] += dissipation_per_share * share[a];
        ratio_of[a] += ratio;
        rate_of[a] += rate;
      }
    }
    for (int a = 0; a < 9; ++a) {
      ParticleSums& sk = sums_[in.nodes[a]];
      sk.dissipation += images[a] * dissipation_of[a];
      sk.lattice_ratio += images[a] * ratio_of[a];
      sk.lattice_rate += images[a] * rate_of[a];
    }
  };
  for_each_element(view, X, [&](const ElementInputs& in, const ElementForces& r) {
    bool on_plane = false;
    if (!mirrors_.empty())
      for (int a = 0; a < 9; ++a) on_plane = on_plane || (view.flags[in.nodes[a]] & flag::on_plane_mask);
    const ElementForces* forces = &r;
    ElementForces with_lattice;
    if (settings_.lattice) {
      with_lattice = r;
      add_lattice_forces(in, with_lattice);
      forces = &with_lattice;
    }
    if (on_plane)
      scatter(in, *forces, std::true_type{});
    else
      scatter(in, *forces, std::false_type{});
  });
  phase.reset();

  double tmin = std::numeric_limits<double>::max();
  std::size_t imin = 0;
  step_times_ = StepTimes{};
  approach_ = ApproachBounds{};
  const double xi = coef.contact_xi;
  const double contact_step = contact_step_factor(coef.contact_damping);  // contact time x omega
  for (std::size_t i = 0; i < n; ++i) {
    const double* x = X + i * state::block;
    double* f = Xdot + i * state::block;
    const ParticleSums& sum = sums_[i];
    const double m = view.mass[i], h0 = view.h0[i];
    const double V0 = reference_volume(h0), M = inertia_scale(view.flags[i]) * stretch_inertia(m, h0);
    const double F = x[state::stretch], H = x[state::H];
    const double rho = thermo_.density[i], cs = thermo_.sound_speed[i], P = thermo_.pressure[i];
    const double theta = thermo_.temperature[i];
    // A particle the lattice holds follows its volume, 3 F^2 Fdot = dJ_i/dt; the pressure and
    // the pairs' stretch force act on the centres (above), and the sub-element viscosity
    // stands for its bulk viscosity.
    const bool slaved = settings_.lattice && slaved_[i];
    const double Fdot = slaved ? sum.lattice_rate / (lattice_weight_[i] * 3 * F * F) : H / M;
    const double dVdF = 3 * F * F * V0;
    // Bulk viscosity p_B = -c1 rho cs h Fdot acts as a pressure on F.
    const double pB = slaved ? 0.0 : -coef.bulk_viscosity * rho * cs * side_[i].h * Fdot;
    const double bulk_dissipation = -dVdF * pB * Fdot;
    bool fixed[3];
    mirrors_.constrained_axes(view.flags[i], fixed);
    for (int d = 0; d < 3; ++d) {
      f[state::c + d] = x[state::p + d] / m;
      f[state::p + d] = fixed[d] ? 0.0 : sum.force[d];
    }
    f[state::stretch] = Fdot;
    f[state::H] = slaved ? 0.0 : dVdF * P + sum.stretch_force + dVdF * pB;
    f[state::entropy] = (sum.dissipation + bulk_dissipation + sum.heat) / theta;
    for (int k = 0; k < state::element_size; ++k) f[state::element + k] = 0.0;

    // Stable step. Acoustic crossing h/(cs + relative speed), and the two oscillations the
    // penalty drives: the centres against their neighbours (below, omega^2 <= 2 lambda_max / m)
    // and the stretch in the breathing mode (in-phase neighbours double the contact term,
    // omega^2 = (k_eos + 2 sum k xi^2 h0^2) / M). RK2 amplifies an undamped oscillation by
    // (omega dt)^4 / 4 per step, which the report's bulk viscosity (c1 = 0.01) outweighs only
    // for omega dt < ~0.2: the oscillation times are 1 / (2 omega), so C = 0.3 gives 0.15. The
    // contacts carry their own damping and take up to 1 / omega (contact_step_factor).
    // In an element the longitudinal wave speed sqrt(cs^2 + 4/3 mu/rho) sets the crossing time,
    // and the volumetric term adds its springs on the centre and the stretch.
    const double mu = sum.in_element != 0 ? materials_[view.material[i]].shear_modulus : 0.0;
    const double cl = std::sqrt(cs * cs + 4.0 / 3.0 * mu / rho);
    StepTimes mode;
    mode.time[static_cast<int>(StepMode::acoustic)] = side_[i].h / (cl + std::sqrt(sum.relative_speed2));
    const double ksum = sum.stiffness;
    // Contacts: the Rayleigh quotient of the pair springs, sum_pairs k (e.(u_i - u_j))^2 <=
    // 2 sum_pairs k ((e.u_i)^2 + (e.u_j)^2), bounds every contact frequency of the system by
    // max_i 2 lambda_max(S_i) / m_i, S_i = sum_j k e e^T (lambda_max by Gershgorin: exact for a
    // cubic neighbourhood, 2/3 of sum k there, and sum k for a single pair).
    if (ksum > 0) {
      const double* S = sum.contact_tensor;
      const double lambda = std::max({S[0] + std::abs(S[3]) + std::abs(S[5]), S[1] + std::abs(S[3]) + std::abs(S[4]),
                                      S[2] + std::abs(S[4]) + std::abs(S[5])});
      mode.time[static_cast<int>(StepMode::contact)] = contact_step / std::sqrt(2.0 * lambda / m);
    }
    const double k_stretch = 9.0 * V0 * F * rho * cs * cs + 2 * ksum * xi * xi * h0 * h0 + sum.pair_stretch_stiffness;
    if (!slaved) mode.time[static_cast<int>(StepMode::breathing)] = 0.5 / std::sqrt(k_stretch / M);
    if (slaved && sum.element_stiffness > 0)
      mode.time[static_cast<int>(StepMode::element)] = 0.5 / std::sqrt(sum.element_stiffness / m);
    if (sum.in_element != 0 && !slaved)
      mode.time[static_cast<int>(StepMode::element)] =
          0.5 / std::sqrt(4.0 / 3.0 * sum.element_stiffness / m + (k_stretch + sum.stretch_stiffness) / M);
    const double t = mode[mode.limiting()];
    if (view.is_owned(i)) {  // a ghost lacks the neighbours beyond the halo
      step_times_.merge(mode);
      approach_.h_min = std::min(approach_.h_min, side_[i].h);
      for (int d = 0; d < 3; ++d) {
        approach_.v_lo[d] = std::min(approach_.v_lo[d], vel_[3 * i + d]);
        approach_.v_hi[d] = std::max(approach_.v_hi[d], vel_[3 * i + d]);
      }
      if (t < tmin) {
        tmin = t;
        imin = i;
      }
    }
  }
  characteristic_time_ = tmin;
  characteristic_particle_ = imin;
  return ok && !trouble_.found;
}

EnergyBalance HydroModel::balance(const ParticleView& view, const double* X) {
  prepare(view, X);
  const std::size_t n = view.n;
  contact_energy_.assign(n, 0.0);
  for_each_pair(view, [&](int i, int j, const PairResult& r, bool real_j) {
    contact_energy_[i] += 0.5 * r.contact_energy;
    if (real_j) contact_energy_[j] += 0.5 * r.contact_energy;
  });
  EnergyBalance b;
  for_each_element(view, X, [&](const ElementInputs& in, const ElementForces& r) {
    if (!view.is_owned(static_cast<std::size_t>(in.nodes[8]))) return;  // its owner counts it
    // Each element stands for its mirror images too: counted like a particle off every plane.
    b.elastic += mirrors_.multiplicity(0) * (r.deviatoric_energy + r.volumetric_energy);
    b.elements++;
  });
  for (std::size_t i = 0; i < n; ++i) {
    if (!view.is_owned(i)) continue;
    b.particles++;
    const double* x = X + i * state::block;
    const double w = mirrors_.multiplicity(view.flags[i]);
    const double m = view.mass[i], M = inertia_scale(view.flags[i]) * stretch_inertia(m, view.h0[i]);
    const double p2 = x[state::p] * x[state::p] + x[state::p + 1] * x[state::p + 1] + x[state::p + 2] * x[state::p + 2];
    b.kinetic += w * (0.5 * p2 / m + 0.5 * x[state::H] * x[state::H] / M);
    b.internal += w * m * thermo_.specific_energy[i];
    b.contact += w * contact_energy_[i];
    b.entropy += w * x[state::entropy];
    b.mass += w * m;
    for (int d = 0; d < 3; ++d) b.momentum[d] += w * x[state::p + d];
  }
  for (int d = 0; d < 3; ++d)
    if (mirrors_.momentum_cancels(d)) b.momentum[d] = 0;
  return b;
}

HydroModel::Overlap HydroModel::max_body_overlap(const ParticleView& view, const double* X) {
  prepare(view, X);
  Overlap o;
  const double xi = settings_.pair.contact_xi;
  // Pairs within one body may start pressed together (a pressurized body in equilibrium).
  auto check = [&](int i, int j, std::size_t report_j) {
    if (view.body[i] == view.body[report_j]) return;
    if (!view.is_owned(static_cast<std::size_t>(i)) && !view.is_owned(report_j)) return;
    const double dx = xyz_[3 * i] - xyz_[3 * j], dy = xyz_[3 * i + 1] - xyz_[3 * j + 1],
                 dz = xyz_[3 * i + 2] - xyz_[3 * j + 2];
    const double reach = side_[i].h + side_[j].h;
    const double rel = (xi * reach - std::sqrt(dx * dx + dy * dy + dz * dz)) / reach;
    if (rel > o.relative) o = Overlap{rel, static_cast<std::size_t>(i), report_j};
  };
  for (const auto& pr : list_.real_pairs()) check(pr[0], pr[1], pr[1]);
  const auto& src = mirrors_.source();
  for (const auto& pr : list_.ghost_pairs()) check(pr[0], pr[1], src[pr[1] - n_real_]);
  return o;
}

}  // namespace kessler
