// The once-per-step element updates (method.md §4-§6): plastic flow by the report's rule,
// failure and damage growth, and the released stored energy into particle entropy.
#include <algorithm>
#include <cmath>
#include <optional>

#include "kessler/hydro_model.hpp"

namespace kessler {
namespace {
// How much stiffer than the reference (ElementReference::centre_volume_stiffness) an eroded
// element's compressive term may grow while it waits to release: twice the frequency the stable
// step is built for (a cube stretched 2.35x along one axis, or crushed to 0.30 with its volume kept).
constexpr double limbo_stiffening_limit = 4.0;
}  // namespace

ElementUpdate HydroModel::update_elements(const ParticleView& view, double* X, double dt) {
  ElementUpdate out;
  // Only materials of bodies with elements have a yield model: a hydrodynamic run skips the
  // extra thermodynamic pass this update needs.
  bool any_strength = false;
  for (const auto& mm : materials_) any_strength = any_strength || static_cast<bool>(mm.yield);
  if (!view.corners) return out;
  PhaseScope phase(observer_, Phase::element_update);
  // Lattice volume: the held particles' stretches back onto the lattice's volume (the step's
  // integration of F^3 = J_i leaves an error of the integrator's order), before anything reads them.
  // (After a re-indexing the list, the id map and the lattice marks are rebuilt first.)
  if (settings_.lattice) {
    if (!list_valid_ && !prepare(view, X)) return out;
    reset_lattice_stretches(view, X);
  }
  if (!any_strength) return out;
  // Thermo (pressure, temperature) and the id map. A state in numerical trouble is left as it
  // is: the next evaluation reports it.
  if (!prepare(view, X)) return out;
  out.largest_extent = 0;
  end_grace(view);
  std::vector<double>& received = released_energy_;  // per particle, added to its entropy at the end
  received.assign(view.n, 0.0);
  ElementInputs in;
  std::vector<char> freed;  // particles a releasing element alone holds
  std::vector<PairKey> opened_pairs;
  // Released element energy goes to the element's particles by mass; a corner on a plane also
  // takes its share from the element's mirror images (as it takes their forces).
  auto release_to_particles = [&](double released) {
    double msum = 0;
    for (int a = 0; a < 9; ++a) msum += in.mass[a];
    for (int a = 0; a < 9; ++a) {
      const int k = in.nodes[a];
      received[k] += mirrors_.images_sharing(view.flags[k]) * released * in.mass[a] / msum;
    }
  };
  // Pairs whose contact energy cannot be paid for stay out of contact until their particles
  // separate (grace); the body centre's owner tells the other ranks.
  auto keep_out_of_contact = [&](const std::vector<PairKey>& pairs, bool owned, ElementUpdate& tally) {
    for (const PairKey& key : pairs) grace_.insert(key);
    if (collective_ && owned)
      for (const PairKey& key : pairs) grace_changes_.opened.push_back({key.lo, key.hi, key.crossed});
    tally.graced += pairs.size();
  };
  // On many ranks, the elements whose update can reach an owned particle: those with an owned
  // node (their energy goes to it) and those that share a node with one (an erosion changes what
  // a neighbour's erosion opens). The halo holds these whole; the others are their owners' work.
  std::vector<char> near;
  if (view.owned) {
    near.assign(view.n, 0);
    for (std::size_t e = 0; e < view.n; ++e) {
      std::array<int, 9> nodes;
      if (!element_acts(view, X, e, &nodes)) continue;
      if (acts_on_owned(view, nodes))
        for (int k : nodes) near[k] = 1;
    }
    if (settings_.lattice) {
      // An element that begins to fail frees its particles, and whether their pairs open
      // depends on whether the partners are still held: the elements of those partners too.
      std::vector<char> partners = near;
      const std::size_t listed = list_.real_pairs().size() + list_.ghost_pairs().size();
      for (std::size_t p = 0; p < listed; ++p) {
        const ListedPair q = listed_pair(p);
        if (near[q.i]) partners[q.partner] = 1;
        if (near[q.partner]) partners[q.i] = 1;
      }
      near.swap(partners);
    }
  }
  ElementUpdate ghost_tally;  // the elements of ghost body centres
  for (std::size_t e = 0; e < view.n; ++e) {
    if (!gather_element(view, X, e, in)) continue;
    const bool owned = view.is_owned(e);
    if (owned)
      for (int a = 0; a < 8; ++a) out.largest_extent = std::max(out.largest_extent, (in.x[a] - in.x[8]).norm());
    if (view.owned) {
      bool reaches = false;
      for (int a = 0; a < 9; ++a) reaches = reaches || near[in.nodes[a]];
      if (!reaches) continue;
    }
    const MaterialModel& mm = materials_[view.material[e]];
    if (!mm.yield) continue;
    double* s = X + e * state::block;
    // Only the owner of the body centre counts an element and reports its grace.
    ElementUpdate& tally = owned ? out : ghost_tally;
    const ElementResult before = respond(view, e, in);
    const double W0 = before.deviatoric_energy + before.volumetric_energy;
    if (eroded(in.internal.d, in.internal.D)) {
      // Fully damaged: only the compressive volumetric term is left (bonded), or nothing. It no
      // longer holds the lattice (its particles met the rest of the lattice by contact when it
      // eroded), only the contacts between its corners and its body centre are still off. It
      // lets them go once its stored energy covers their contact energy; the difference is
      // released.
      opened_pairs.clear();
      double contact = settings_.bonded ? released_contact_energy(view, in.nodes, &opened_pairs) : 0.0;
      const double weight = mirrors_.multiplicity(0);  // the element and its mirror images
      if (weight * W0 < contact) {
        // Its one-sided compressive term stiffens with the area of its faces. Once distortion has
        // made it much stiffer than the stable step counts, waiting on lets the body centre strike
        // a spring the step does not resolve (each strike adding energy): such an element lets go
        // at once, and its pairs in contact stay out of contact until they separate (grace).
        if (volume_stiffening(element_reference(view.h0[e]), in.x) <= limbo_stiffening_limit) {
          remember_response(e, in, before);
          continue;
        }
        keep_out_of_contact(opened_pairs, owned, tally);
        contact = 0;
      }
      const double released = W0 - contact / weight;
      release_to_particles(released);
      tally.damage_energy += weight * released;
      s[state::bond] = 0;
      if (settings_.bonded) limbo_[e] = 0;
      tally.released++;
      bonds_changed_ = true;
      continue;
    }

    // Mass-weighted state of the element for yield and failure.
    double msum = 0, rho = 0, P = 0, theta = 0;
    for (int a = 0; a < 9; ++a) {
      const int k = in.nodes[a];
      msum += in.mass[a];
      rho += in.mass[a] * thermo_.density[k];
      P += in.mass[a] * thermo_.pressure[k];
      theta += in.mass[a] * thermo_.temperature[k];
    }
    rho /= msum;
    P /= msum;
    theta /= msum;
    YieldState ys;
    ys.J = before.J;
    ys.rho = rho;
    ys.P = P;
    ys.theta = theta;
    const double eps_p = s[state::effective_plastic_strain];
    const double strain_scale = settings_.von_mises_yield ? von_mises_strain_per_eps_p : 1.0;
    const double stress_scale = settings_.von_mises_yield ? von_mises_stress_per_tau : 1.0;
    ys.effective_plastic_strain = strain_scale * eps_p;

    ElementInternal next = in.internal;
    const bool damaged = in.internal.d > 0 || in.internal.D > 0;
    if (!damaged) {
      // Judged on the Cauchy stress, the material-frame flow rule returns S to Y scaled by
      // tau(S) / tau(sigma'), so that sigma' comes back to Y (to first order in the step).
      double measure = 1.0;
      if (settings_.spatial_yield) {
        const double tau = effective_shear_stress(before.deviatoric_stress);
        const double tau_spatial = spatial_shear_stress(
            before.deviatoric_stress,
            element_deformation_gradient(element_reference(view.h0[e]), in.x, ElementReference::centroid_point));
        if (tau > 0 && tau_spatial > 0) measure = tau / tau_spatial;
      }
      // Rate-dependent yield: the rate of this step's own increment, by one fixed-point pass.
      double Y = measure * mm.yield->yield_stress(ys) / stress_scale;
      PlasticFlowIncrement flow = plastic_flow_increment(before.deviatoric_stress, in.internal.plastic_strain,
                                                         mm.shear_modulus, in.internal.d, Y);
      if (flow.yielded && dt > 0) {
        ys.effective_plastic_strain_rate = strain_scale * flow.effective_plastic_strain_increment / dt;
        Y = measure * mm.yield->yield_stress(ys) / stress_scale;
        flow = plastic_flow_increment(before.deviatoric_stress, in.internal.plastic_strain, mm.shear_modulus,
                                      in.internal.d, Y);
      }
      if (flow.yielded) {
        // Symmetric to the last bit, as it is written back: the response evaluated with it below
        // is kept for the next evaluation, whose gathered Ep must be the same matrix.
        const Eigen::Matrix3d E = next.plastic_strain + flow.plastic_strain_increment;
        next.plastic_strain = 0.5 * (E + E.transpose());
        s[state::effective_plastic_strain] = eps_p + flow.effective_plastic_strain_increment;
      }
      // Lattice volume: the centre tie flows at the yield stress of its element plus a friction
      // on its pressure (element.hpp), so that it holds the body centre in a shocked or molten cube.
      if (settings_.lattice && std::isfinite(settings_.lattice_tie_yield)) {
        const double a = view.h0[e] / reference_radius(1.0);
        const double yield_length =
            settings_.lattice_tie_yield * centre_tie_yield_length(a, mm.yield->yield_stress(ys), P, settings_.lattice_tie_friction,
                                                                  settings_.lattice_tie_friction_onset * mm.bulk_modulus,
                                                                  mm.shear_modulus);
        relax_centre_tie(element_reference(view.h0[e]), in.x, yield_length, next.tie_offset);
      }
    }
    // Failure is judged on the stress the step's flow leaves (the material's state), or on the
    // elastic trial stress before it (the report's order; its overshoot grows with the step).
    const bool flowed_now = next.plastic_strain != in.internal.plastic_strain || next.tie_offset != in.internal.tie_offset;
    std::optional<ElementResult> after_flow;
    if (settings_.failure_after_flow && flowed_now) {
      ElementInputs flowed_inputs = in;
      flowed_inputs.internal = next;
      after_flow = respond(view, e, flowed_inputs);
    }
    FailureState fs;
    fs.P = P;
    fs.deviatoric_stress = after_flow ? after_flow->deviatoric_stress : before.deviatoric_stress;
    fs.effective_plastic_strain = s[state::effective_plastic_strain];
    fs.J = before.J;
    // Erosion (bonded): the element stops holding the lattice, and the contacts between the
    // particles it alone held and the rest of the lattice open. Their energy is paid from the
    // energy this step's damage releases; what a step cannot pay for stays out of contact (grace).
    double opened = 0;
    bool erodes = false, opens = false;
    const unsigned modes = damaged ? failure_none : failure_modes(mm.failure, fs);
    if (modes != failure_none) {
      const std::size_t b = static_cast<std::size_t>(view.body[e]);
      if (tally.failed.size() <= b) tally.failed.resize(b + 1, {});
      for (int k = 0; k < failure_mode_count; ++k)
        if (modes & (1u << k)) tally.failed[b][k]++;
    }
    if (damaged || modes != failure_none) {
      advance_damage(next.d, next.D, mm.failure.omega);
      tally.damaging++;
      erodes = eroded(next.d, next.D);
      // Lattice volume: the element's particles leave the lattice when it begins to fail (they
      // keep their volume as their own stretch, so no energy appears) and meet their
      // neighbours by contact; bonded: when it erodes, the particles it alone held.
      opens = settings_.lattice ? !damaged : erodes && settings_.bonded;
      if (opens) {
        freed.resize(view.n, 0);
        for (int a = 0; a < 9; ++a) {
          const int k = in.nodes[a];
          freed[k] = settings_.lattice ? slaved_[k] : held_[k] == 1;
        }
        opened_pairs.clear();
        opened = unbound_contact_energy(view, in.nodes, freed, !settings_.lattice, &opened_pairs);
        for (int a = 0; a < 9; ++a) freed[in.nodes[a]] = 0;
        if (settings_.lattice) {
          for (int a = 0; a < 9; ++a) slaved_[in.nodes[a]] = 0;
          bonds_changed_ = true;
        }
      }
    }
    if (!flowed_now && next.d == in.internal.d && next.D == in.internal.D) {
      remember_response(e, in, before);
      continue;  // elastic this step: nothing released
    }
    // Energy released at fixed positions. A plastic increment that would store energy (a large
    // overshoot at large plastic strain) is dropped, so the entropy never decreases (the tie's
    // return only lowers its energy and is kept).
    ElementInputs after = in;
    after.internal = next;
    const bool damage_grew = next.d != in.internal.d || next.D != in.internal.D;
    ElementResult r1 = after_flow && !damage_grew ? *after_flow : respond(view, e, after);
    double released = W0 - (r1.deviatoric_energy + r1.volumetric_energy);
    if (released < 0 && next.plastic_strain != in.internal.plastic_strain) {
      after_flow.reset();
      next.plastic_strain = in.internal.plastic_strain;
      s[state::effective_plastic_strain] = eps_p;
      after.internal = next;
      r1 = respond(view, e, after);
      released = W0 - (r1.deviatoric_energy + r1.volumetric_energy);
    }
    const double weight = mirrors_.multiplicity(0);
    if (opens && weight * released < opened) {
      // It cannot pay: it erodes all the same, and the pairs it opens stay out of contact until
      // their particles separate, so no contact energy appears. (Waiting for a step that can pay
      // left elements crushed at d = 0.9 inside the lattice, with the lattice's contact off.)
      keep_out_of_contact(opened_pairs, owned, tally);
      opened = 0;
    }
    remember_response(e, after, r1);  // after.internal is the final next
    // (After the drop above.)
    const bool flowed = next.plastic_strain != in.internal.plastic_strain || next.tie_offset != in.internal.tie_offset;
    if (flowed) tally.yielded++;
    if (erodes) {
      tally.eroded++;
      if (settings_.lattice) {
        // Its particles left the lattice when it began to fail: nothing is left to hold.
        s[state::bond] = 0;
        tally.released++;
        bonds_changed_ = true;
      } else if (settings_.bonded) {
        for (int a = 0; a < 9; ++a) held_[in.nodes[a]]--;
        limbo_[e] = 1;
        bonds_changed_ = true;
      }
    }
    released = std::max(released, 0.0);
    // Book-keeping of the two sources (a third response only when both acted).
    double plastic_part = flowed ? released : 0.0;
    if (flowed && damage_grew) {
      ElementInputs plastic_only = in;
      plastic_only.internal.plastic_strain = next.plastic_strain;
      plastic_only.internal.tie_offset = next.tie_offset;
      const ElementResult rp = after_flow ? *after_flow : respond(view, e, plastic_only);
      plastic_part = std::clamp(W0 - (rp.deviatoric_energy + rp.volumetric_energy), 0.0, released);
    }
    tally.plastic_work += weight * plastic_part;
    tally.damage_energy += weight * (released - plastic_part) - opened;
    released -= opened / weight;
    if (released > 0) release_to_particles(released);
    // Write back the element variables.
    const Eigen::Matrix3d& E = next.plastic_strain;
    double* ep = s + state::plastic_strain;
    ep[0] = E(0, 0);
    ep[1] = E(1, 1);
    ep[2] = E(2, 2);
    ep[3] = 0.5 * (E(1, 2) + E(2, 1));
    ep[4] = 0.5 * (E(0, 2) + E(2, 0));
    ep[5] = 0.5 * (E(0, 1) + E(1, 0));
    s[state::deviatoric_damage] = next.d;
    s[state::normal_damage] = next.D;
    for (int d = 0; d < 3; ++d) s[state::tie_offset + d] = next.tie_offset[d];
  }
  out.ghosts_changed = ghost_tally.changed();
  // Into entropy, once per particle: u(rho, s_new) = u(rho, s) + received / m exactly.
  for (std::size_t k = 0; k < view.n; ++k) {
    if (!(received[k] > 0)) continue;
    double* q = X + k * state::block;
    const double m = view.mass[k];
    const double rho_k = m / (reference_volume(view.h0[k]) * std::pow(q[state::stretch], 3));
    q[state::entropy] = m * entropy_for_energy(*materials_[view.material[k]].eos, rho_k, q[state::entropy] / m,
                                               received[k] / m);
  }
  return out;
}

double HydroModel::released_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes,
                                           std::vector<PairKey>* opened) const {
  const int b = nodes[8];
  double energy = 0;
  for (int t = pairs_start_[b]; t < pairs_start_[b + 1]; ++t) {
    const ListedPair q = listed_pair(static_cast<std::size_t>(pairs_of_[t]));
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

// Contact energy of listed pair (i, j) as balance() counts it: a real pair by the mean
// multiplicity of its two particles, a real-image pair (j an image point) by half its real
// particle's.
double HydroModel::weighted_contact_energy(const ParticleView& view, int i, int j, bool real_j) const {
  using V3 = Eigen::Map<const Eigen::Vector3d>;
  PairResult pr;
  if (!pair_interaction(V3(&xyz_[3 * i]), V3(&xyz_[3 * j]), V3(&vel_[3 * i]), V3(&vel_[3 * j]), side_[i], side_[j],
                        settings_.pair, pr))
    return 0.0;
  const double w = real_j ? mirrors_.multiplicity(view.flags[i]) + mirrors_.multiplicity(view.flags[j])
                          : mirrors_.multiplicity(view.flags[i]);
  return 0.5 * w * pr.contact_energy;
}

HydroModel::ListedPair HydroModel::listed_pair(std::size_t p) const {
  const auto& real = list_.real_pairs();
  if (p < real.size()) return ListedPair{real[p][0], real[p][1], real[p][1], 0, true};
  const auto& g = list_.ghost_pairs()[p - real.size()];
  const std::size_t image = static_cast<std::size_t>(g[1]) - n_real_;
  return ListedPair{g[0], g[1], mirrors_.source()[image], mirrors_.crossed()[image], false};
}

std::vector<std::array<int, 3>> HydroModel::grace_pairs() const {
  std::vector<std::array<int, 3>> out;
  out.reserve(grace_.size());
  for (const PairKey& k : grace_) out.push_back({k.lo, k.hi, k.crossed});
  std::sort(out.begin(), out.end());
  return out;
}

void HydroModel::restore_grace(const std::vector<std::array<int, 3>>& pairs) {
  grace_.clear();
  for (const auto& p : pairs) grace_.insert(PairKey{p[0], p[1], p[2]});
  grace_agreed_ = grace_;
  grace_changes_ = GraceChanges{};
  bonds_changed_ = true;  // the pairs are bound again at the next evaluation
}

void HydroModel::end_grace(const ParticleView& view) {
  for (const std::size_t p : grace_listed_) {
    const ListedPair q = listed_pair(p);
    // Out of contact: the pair has no contact energy, so letting it interact again adds none.
    const PairKey key = pair_key(view, q.i, q.partner, q.crossed);
    if (!(weighted_contact_energy(view, q) > 0) && grace_.erase(key)) {
      bonds_changed_ = true;
      if (collective_ && owns_lower(view, key)) grace_changes_.ended.push_back({key.lo, key.hi, key.crossed});
    }
  }
}

GraceChanges HydroModel::take_grace_changes() {
  GraceChanges out;
  std::swap(out, grace_changes_);
  return out;
}

void HydroModel::apply_grace_changes(const GraceChanges& all) {
  // From the set last agreed: what this rank decided for pairs of others is dropped.
  decltype(grace_) agreed = grace_agreed_;
  for (const auto& p : all.ended) agreed.erase(PairKey{p[0], p[1], p[2]});
  for (const auto& p : all.opened) agreed.insert(PairKey{p[0], p[1], p[2]});
  if (agreed != grace_) bonds_changed_ = true;
  grace_ = agreed;
  grace_agreed_ = std::move(agreed);
}

double HydroModel::unbound_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes,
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
      const ListedPair q = listed_pair(static_cast<std::size_t>(pairs_of_[t]));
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

HydroModel::ElementFields HydroModel::element_fields(const ParticleView& view, const double* X) {
  prepare(view, X);
  ElementFields f;
  const std::size_t n = view.n;
  f.plastic_strain.assign(n, 0.0);
  f.damage.assign(n, 0.0);
  f.equivalent_stress.assign(n, 0.0);
  f.intact.assign(n, 0.0);
  std::vector<double> count(n, 0.0);
  ElementInputs in;
  for (std::size_t e = 0; e < n; ++e) {
    if (!view.corners || !(view.flags[e] & flag::has_element)) continue;
    const double* s = X + e * state::block;
    // An eroded element still reports its damage on its body centre.
    f.damage[e] = std::max(s[state::deviatoric_damage], s[state::normal_damage]);
    f.plastic_strain[e] = s[state::effective_plastic_strain];
    if (!gather_element(view, X, e, in)) continue;
    const ElementResult r = respond(view, e, in);
    const double sigma = von_mises_stress_per_tau * effective_shear_stress(r.deviatoric_stress);
    for (int a = 0; a < 9; ++a) {
      const int k = in.nodes[a];
      if (a < 8) {  // corners average over their elements
        f.plastic_strain[k] += s[state::effective_plastic_strain];
        f.damage[k] += std::max(s[state::deviatoric_damage], s[state::normal_damage]);
        count[k] += 1;
      }
      f.equivalent_stress[k] += sigma;
      f.intact[k] = 1;
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] > 0 && !(view.flags[k] & flag::body_centre)) {
      f.plastic_strain[k] /= count[k];
      f.damage[k] /= count[k];
      f.equivalent_stress[k] /= count[k];
    }
  }
  return f;
}

}  // namespace kessler
