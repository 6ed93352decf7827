#include "kessler/contact_set.hpp"

#include <algorithm>

namespace kessler {

bool ContactSet::mark_elements(const ParticleView& view, const double* X) {
  bonds_changed_ = false;
  const std::size_t n = points_.n_real();
  bound_real_.assign(points_.list().real_pairs().size(), 0);
  bound_ghost_.assign(points_.list().ghost_pairs().size(), 0);
  held_.assign(n, 0);
  limbo_.assign(n, 0);
  grace_listed_.clear();
  if (!settings_.bonded || !view.corners) return false;
  // Eroded elements that still act (waiting to release) hold only their own corner-centre pairs.
  std::array<int, 9> nodes;
  for (std::size_t e = 0; e < n; ++e) {
    if (!elements_.acts(view, X, e, &nodes)) continue;
    const double* s = X + e * state::block;
    if (eroded(s[state::deviatoric_damage], s[state::normal_damage])) {
      limbo_[e] = 1;
      continue;
    }
    for (int node : nodes) held_[node]++;
  }
  return true;
}

void ContactSet::mark_pairs(const ParticleView& view) {
  const std::size_t real = points_.list().real_pairs().size();
  PairKeySet listed_grace;
  for (std::size_t p = 0; p < points_.listed_pairs(); ++p) {
    const ListedPair q = points_.listed_pair(p);
    char& bound = q.real ? bound_real_[p] : bound_ghost_[p - real];
    bound = lattice_pair(view, q.i, q.partner, q.crossed) || limbo_pair(view, q.i, q.partner);
    if (listed_in_grace(view, q, p, listed_grace)) bound = 1;
  }
  if (listed_grace.size() != grace_.size()) end_unlisted_grace(view, listed_grace);
  index_pairs_by_particle();
}

bool ContactSet::listed_in_grace(const ParticleView& view, const ListedPair& q, std::size_t p, PairKeySet& listed) {
  if (grace_.empty() || !grace_.may_hold(view.id[q.i], view.id[q.partner])) return false;
  const PairKey key = pair_key(view, q.i, q.partner, q.crossed);
  if (!grace_.contains(key)) return false;
  listed.insert(key);
  grace_listed_.push_back(p);
  return true;
}

// An unlisted pair in grace has separated beyond reach if its lower-id particle is owned here
// (its owner lists what one rank would) or both its particles are here; else it stays, as its
// owner decides.
void ContactSet::end_unlisted_grace(const ParticleView& view, const PairKeySet& listed) {
  std::vector<PairKey> ended;
  for (const PairKey& key : grace_.keys()) {
    if (listed.count(key)) continue;
    const bool here = points_.local_index(key.lo) >= 0 && points_.local_index(key.hi) >= 0;
    const bool owner = owns_lower(view, key);
    if (!collective_ || owner || here) {
      ended.push_back(key);
      if (collective_ && owner) grace_changes_.ended.push_back({key.lo, key.hi, key.crossed});
    }
  }
  for (const PairKey& key : ended) grace_.erase(key);
}

// Per particle, the listed pairs it is in (real pairs q, then ghost pairs real.size() + q, by
// their real particle and by the image's source): what a release of its element unbinds.
void ContactSet::index_pairs_by_particle() {
  const std::size_t n = points_.n_real();
  const auto& real = points_.list().real_pairs();
  const auto& ghost = points_.list().ghost_pairs();
  const auto& src = mirrors_.source();
  pairs_start_.assign(n + 1, 0);
  for (const auto& pr : real) pairs_start_[pr[0] + 1]++, pairs_start_[pr[1] + 1]++;
  for (const auto& pr : ghost) {
    const int s = src[static_cast<std::size_t>(pr[1]) - n];
    pairs_start_[pr[0] + 1]++;
    if (s != pr[0]) pairs_start_[s + 1]++;
  }
  for (std::size_t i = 0; i < n; ++i) pairs_start_[i + 1] += pairs_start_[i];
  pairs_of_.resize(pairs_start_[n]);
  std::vector<int> fill(pairs_start_.begin(), pairs_start_.end() - 1);
  for (std::size_t q = 0; q < real.size(); ++q) pairs_of_[fill[real[q][0]]++] = static_cast<int>(q), pairs_of_[fill[real[q][1]]++] = static_cast<int>(q);
  for (std::size_t q = 0; q < ghost.size(); ++q) {
    const int p = static_cast<int>(real.size() + q);
    pairs_of_[fill[ghost[q][0]]++] = p;
    const int s = src[static_cast<std::size_t>(ghost[q][1]) - n];
    if (s != ghost[q][0]) pairs_of_[fill[s]++] = p;
  }
}

// Bonded model: the contact penalty is off between two particles of one body that intact
// elements hold (each is a corner or the body centre of an acting element). The elements carry
// the whole interaction of the intact lattice: its second neighbours (corners along an edge,
// neighbouring body centres, a apart) come within contact reach (0.866 a) once the lattice is
// compressed by 13 % along a cube axis, and their penalty would then resist plastic flow like
// an elastic spring that never yields. An image belongs to the same lattice only through planes
// that cut the body (it continues into its mirror image there); a body off a plane meets its
// image, e.g. the anvil of a Taylor test, by contact.
bool ContactSet::lattice_pair(const ParticleView& view, int i, int j, int crossed) const {
  if (settings_.lattice) {
    if (!lattice_.holds(i) || !lattice_.holds(j) || view.body[i] != view.body[j]) return false;
  } else if (held_[i] == 0 || held_[j] == 0 || view.body[i] != view.body[j]) {
    return false;
  }
  return (crossed & ~points_.body_planes(view.body[i])) == 0;
}

bool ContactSet::limbo_pair(const ParticleView& view, int i, int j) const {
  auto binds = [&](int centre, int k) {
    if (!limbo_[centre]) return false;
    const int* c = view.corners + 8 * static_cast<std::size_t>(centre);
    for (int a = 0; a < 8; ++a)
      if (c[a] == view.id[k]) return true;
    return false;
  };
  return binds(i, j) || binds(j, i);
}

void ContactSet::erode(const std::array<int, 9>& nodes) {
  for (int a = 0; a < 9; ++a) held_[nodes[a]]--;
  limbo_[nodes[8]] = 1;
}

// Contact energy of listed pair (i, j) as the energy balance counts it: a real pair by the mean
// multiplicity of its two particles, a real-image pair (j an image point) by half its real
// particle's.
double ContactSet::weighted_contact_energy(const ParticleView& view, int i, int j, bool real_j) const {
  using V3 = Eigen::Map<const Eigen::Vector3d>;
  const std::vector<double>& xyz = points_.xyz();
  const std::vector<double>& vel = points_.vel();
  const std::vector<PairSide>& side = points_.side();
  PairResult pr;
  if (!pair_interaction(V3(&xyz[3 * i]), V3(&xyz[3 * j]), V3(&vel[3 * i]), V3(&vel[3 * j]), side[i], side[j],
                        settings_.pair, pr))
    return 0.0;
  const double w = real_j ? mirrors_.multiplicity(view.flags[i]) + mirrors_.multiplicity(view.flags[j])
                          : mirrors_.multiplicity(view.flags[i]);
  return 0.5 * w * pr.contact_energy;
}

double ContactSet::released_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes,
                                           std::vector<PairKey>* opened) const {
  const int b = nodes[8];
  double energy = 0;
  for (int t = pairs_start_[b]; t < pairs_start_[b + 1]; ++t) {
    const ListedPair q = points_.listed_pair(static_cast<std::size_t>(pairs_of_[t]));
    const int other = q.i == b ? q.partner : q.i;
    if (std::find(nodes.begin(), nodes.begin() + 8, other) == nodes.begin() + 8) continue;  // not a corner
    if (lattice_pair(view, q.i, q.partner, q.crossed) || grace_pair(view, q.i, q.partner, q.crossed))
      continue;  // stays bound (only this element binds a corner to its body centre)
    const double w = weighted_contact_energy(view, q);
    if (opened && w > 0) opened->push_back(pair_key(view, q.i, q.partner, q.crossed));
    energy += w;
  }
  return energy;
}

double ContactSet::unbound_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes,
                                          const std::vector<char>& freed, bool keep_element_pairs,
                                          std::vector<PairKey>* opened) const {
  // A pair of two freed particles counts once.
  // Pairs that stay bound (an eroded element's own corner-centre pairs) do not count.
  const int b = nodes[8];
  auto own = [&](int i, int j) {
    if (!keep_element_pairs || (i != b && j != b)) return false;
    const int other = i == b ? j : i;
    for (int a = 0; a < 8; ++a)
      if (nodes[a] == other) return true;
    return false;
  };
  double energy = 0;
  for (int a = 0; a < 9; ++a) {
    const int k = nodes[a];
    if (!freed[k]) continue;
    for (int t = pairs_start_[k]; t < pairs_start_[k + 1]; ++t) {
      const ListedPair q = points_.listed_pair(static_cast<std::size_t>(pairs_of_[t]));
      const int other = q.i == k ? q.partner : q.i;
      if (other != k && freed[other] && other < k) continue;
      if (!lattice_pair(view, q.i, q.partner, q.crossed) || own(q.i, q.partner) || limbo_pair(view, q.i, q.partner) ||
          grace_pair(view, q.i, q.partner, q.crossed))
        continue;  // in contact already, or stays bound
      const double w = weighted_contact_energy(view, q);
      if (opened && w > 0) opened->push_back(pair_key(view, q.i, q.partner, q.crossed));
      energy += w;
    }
  }
  return energy;
}

void ContactSet::keep_out_of_contact(const std::vector<PairKey>& pairs, bool owned) {
  for (const PairKey& key : pairs) grace_.insert(key);
  if (collective_ && owned)
    for (const PairKey& key : pairs) grace_changes_.opened.push_back({key.lo, key.hi, key.crossed});
}

void ContactSet::end_grace(const ParticleView& view) {
  for (const std::size_t p : grace_listed_) {
    const ListedPair q = points_.listed_pair(p);
    // Out of contact: the pair has no contact energy, so letting it interact again adds none.
    const PairKey key = pair_key(view, q.i, q.partner, q.crossed);
    if (!(weighted_contact_energy(view, q) > 0) && grace_.erase(key)) {
      bonds_changed_ = true;
      if (collective_ && owns_lower(view, key)) grace_changes_.ended.push_back({key.lo, key.hi, key.crossed});
    }
  }
}

std::vector<std::array<int, 3>> ContactSet::grace_pairs() const {
  std::vector<std::array<int, 3>> out;
  out.reserve(grace_.size());
  for (const PairKey& k : grace_.keys()) out.push_back({k.lo, k.hi, k.crossed});
  std::sort(out.begin(), out.end());
  return out;
}

void ContactSet::restore_grace(const std::vector<std::array<int, 3>>& pairs) {
  PairKeySet keys;
  for (const auto& p : pairs) keys.insert(PairKey{p[0], p[1], p[2]});
  grace_.assign(keys);
  grace_agreed_ = keys;
  grace_changes_ = GraceChanges{};
  bonds_changed_ = true;  // the pairs are bound again at the next evaluation
}

GraceChanges ContactSet::take_grace_changes() {
  GraceChanges out;
  std::swap(out, grace_changes_);
  return out;
}

void ContactSet::apply_grace_changes(const GraceChanges& all) {
  // From the set last agreed: what this rank decided for pairs of others is dropped.
  PairKeySet agreed = grace_agreed_;
  for (const auto& p : all.ended) agreed.erase(PairKey{p[0], p[1], p[2]});
  for (const auto& p : all.opened) agreed.insert(PairKey{p[0], p[1], p[2]});
  if (agreed != grace_.keys()) bonds_changed_ = true;
  grace_.assign(agreed);
  grace_agreed_ = std::move(agreed);
}

}  // namespace kessler
