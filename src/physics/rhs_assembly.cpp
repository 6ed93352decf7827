#include "kessler/rhs_assembly.hpp"

#include <algorithm>
#include <cmath>

namespace kessler {
namespace {
// The stable step's cover for the coupling of an element's volumetric springs between
// neighbouring particles (measured on the shaken block of test_strength_dynamics).
constexpr double element_coupling_safety = 2.0;
}  // namespace

void RhsAssembly::add_pairs(const ParticleView& view) {
  sums_.assign(view.n, ParticleSums{});
  contacts_.for_each_pair(view, lattice_.needed(),
                          [&](int i, int j, const PairResult& r, bool real_j) { add_pair(i, j, r, real_j); });
}

void RhsAssembly::add_pair(int i, int j, const PairResult& r, bool real_j) {
  const std::vector<double>& xyz = points_.xyz();
  const std::vector<double>& vel = points_.vel();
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
    const double dx = xyz[3 * i] - xyz[3 * j], dy = xyz[3 * i + 1] - xyz[3 * j + 1], dz = xyz[3 * i + 2] - xyz[3 * j + 2];
    const double s = r.neighbour_stiffness / (dx * dx + dy * dy + dz * dz);
    kee[0] = s * dx * dx, kee[1] = s * dy * dy, kee[2] = s * dz * dz;
    kee[3] = s * dx * dy, kee[4] = s * dy * dz, kee[5] = s * dz * dx;
    for (int c = 0; c < 6; ++c) si.contact_tensor[c] += kee[c];
  }
  const double wx = vel[3 * i] - vel[3 * j], wy = vel[3 * i + 1] - vel[3 * j + 1], wz = vel[3 * i + 2] - vel[3 * j + 2];
  const double w2 = wx * wx + wy * wy + wz * wz;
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
}

// Element strength: deviatoric and tension forces on the 9 centres and stretches. An element
// never lies on a plane (its body centre is half a cell off), but a corner on a plane also
// belongs to the element's mirror images (method.md §11): they add the reflections of the
// element's force on it, i.e. its tangential part once per image, and the same stretch force.
void RhsAssembly::add_elements(const ParticleView& view, const double* X) {
  if (settings_.lattice) compute_lattice_loads(view, X);
  elements_.for_each_element(view, X, [&](const ElementInputs& in, const ElementForces& r) {
    bool on_plane = false;
    if (!mirrors_.empty())
      for (int a = 0; a < 9; ++a) on_plane = on_plane || (view.flags[in.nodes[a]] & flag::on_plane_mask);
    const ElementForces* forces = &r;
    ElementForces with_lattice;
    if (settings_.lattice) {
      with_lattice = r;
      add_lattice_forces(view, X, in, with_lattice);
      forces = &with_lattice;
    }
    // Elements with a node on a symmetry plane take the image factors and constrained axes; for
    // the rest (almost all) they are 1 and none, known at compile time, so the same sums fold.
    if (on_plane)
      scatter_element<true>(view, X, in, *forces);
    else
      scatter_element<false>(view, X, in, *forces);
  });
}

template <bool mirrored>
void RhsAssembly::scatter_element(const ParticleView& view, const double* X, const ElementInputs& in,
                                  const ElementForces& r) {
  ElementImages im;
  add_element_forces<mirrored>(view, in, r, im);
  add_element_stiffness(view, in, im);
  add_tangential_viscosity(X, in, im);
}

template <bool mirrored>
void RhsAssembly::add_element_forces(const ParticleView& view, const ElementInputs& in, const ElementForces& r,
                                     ElementImages& im) {
  for (int a = 0; a < 9; ++a) {
    const int k = in.nodes[a];
    ParticleSums& sk = sums_[k];
    if constexpr (mirrored) {
      mirrors_.constrained_axes(view.flags[k], im.fixed[a]);
      im.images[a] = mirrors_.images_sharing(view.flags[k]);
    }
    for (int d = 0; d < 3; ++d) sk.force[d] += im.fixed[a][d] ? 0.0 : im.images[a] * r.centre_force[a][d];
    sk.stretch_force += im.images[a] * r.stretch_force[a];
    sk.in_element = 1;
  }
}

// Stiffness of the volumetric term for the stable step, from the reference element of edge a:
// sum_j |dV_j/dx|^2 / V0_j is 4 a for the body centre and about a/2 for a corner; on the
// stretches sum_j V0_j (3 w_k / W_j)^2 is 9/4 a^3 and 9/128 a^3. Each sub-element's term moves
// the centres and stretches of its 5 particles together, so the particle's two frequencies add
// (StableStep) and the coupling between its neighbours is covered by element_coupling_safety.
// Lattice volume: the centre tie instead, k on the body centre, k/64 on each corner.
void RhsAssembly::add_element_stiffness(const ParticleView& view, const ElementInputs& in, const ElementImages& im) {
  const std::array<int, 9>& nodes = in.nodes;
  const double* images = im.images;
  const MaterialModel& mm = materials_[view.material[nodes[8]]];
  const double Kv = settings_.lattice ? 0.0 : element_coupling_safety * settings_.element_bulk_coefficient * mm.bulk_modulus;
  const double edge = view.h0[nodes[8]] / reference_radius(1.0);
  for (int a = 0; a < 9; ++a) {
    const bool centre = a == element_body_centre;
    ParticleSums& sk = sums_[nodes[a]];
    sk.element_stiffness += images[a] * Kv * edge * (centre ? 4.0 : 0.5);
    sk.stretch_stiffness += images[a] * Kv * edge * edge * edge * (centre ? 9.0 / 4.0 : 9.0 / 128.0);
  }
  if (settings_.lattice) {
    const double tie = elements_.centre_tie_stiffness(mm, view.h0[nodes[8]]);
    for (int a = 0; a < 9; ++a) sums_[nodes[a]].element_stiffness += images[a] * tie * (a == element_body_centre ? 1.0 : 1.0 / 64.0);
  }
}

// Tangential viscosity between each corner and the body centre (method.md §6), the pair
// viscosity's counterpart for the relative motion the contacts do not damp. A corner on a plane
// has this pair in the element's images too, like the elastic forces. Centres from the gathered
// inputs, velocities p/m from the state rows the gather brought into cache (the same numbers as
// the points' velocities). The body centre's sums are carried in registers over its 8 corners (a
// corner is never the body centre), added in the same order.
void RhsAssembly::add_tangential_viscosity(const double* X, const ElementInputs& in, const ElementImages& im) {
  const std::array<int, 9>& nodes = in.nodes;
  const std::vector<PairSide>& side = points_.side();
  const int b = nodes[8];
  const double* pb = X + static_cast<std::size_t>(b) * state::block + state::p;
  const double mb = in.mass[8];
  const Eigen::Vector3d vb(pb[0] / mb, pb[1] / mb, pb[2] / mb);
  const double rho_cs_A_b = side[b].rho_cs_A;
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
    const double nu = settings_.tangential_viscosity * 0.5 * (side[k].rho_cs_A + rho_cs_A_b);
    ParticleSums& sk = sums_[k];
    for (int d = 0; d < 3; ++d) {
      if (!im.fixed[a][d]) sk.force[d] -= im.images[a] * nu * w[d];
      force_b[d] += nu * w[d];
    }
    const double dissipation = nu * w.squaredNorm();
    sk.dissipation += im.images[a] * 0.5 * dissipation;
    dissipation_b += 0.5 * dissipation;
  }
  for (int d = 0; d < 3; ++d) sb.force[d] = force_b[d];
  sb.dissipation = dissipation_b;
}

// Lattice volume of an intact element (docs/method.md §2a). U = sum_i m_i u(rho0_i / J_i, s_i)
// for the particles it holds, J_i = (1/Omega_i) sum over their sub-elements j of V^(j)/V0^(j),
// so the force on centre k is sum_j pi_j dV^(j)/dx_k with pi_j = (1/V0^(j)) sum_{i in j} Q_i /
// Omega_i, where Q_i = -dU/dJ_i = V0_i P_i plus the pairs' force on the stretch through
// dF_i/dJ_i = 1/(3 F_i^2). A sub-element bulk viscosity p_v = -c1 rho cs h (dV^(j)/dt)/(3 V0^(j))
// stands for the particle's, whose stretch the lattice now sets; its dissipation goes to the
// five particles by mass share.
// Q_i / Omega_i of each held particle, once: its sums hold the pairs' stretch force by now (the
// elements add none to a held particle's stretch without the bonded volumetric term).
void RhsAssembly::compute_lattice_loads(const ParticleView& view, const double* X) {
  const std::size_t n_real = points_.n_real();
  const std::vector<double>& pressure = points_.thermo().pressure;
  lattice_load_.assign(n_real, 0.0);
  for (std::size_t k = 0; k < n_real && k < view.n; ++k) {
    if (!lattice_.holds(k)) continue;
    const double F = X[k * state::block + state::stretch];
    const double Q = reference_volume(view.h0[k]) * pressure[k] + sums_[k].stretch_force / (3 * F * F);
    lattice_load_[k] = Q / lattice_.weight(k);
  }
}

void RhsAssembly::add_lattice_forces(const ParticleView& view, const double* X, const ElementInputs& in,
                                     ElementForces& f) {
  const int b = in.nodes[8];
  if (!element_intact(X, static_cast<std::size_t>(b))) return;  // its sub-elements hold no particle's volume
  const ParticleThermo& thermo = points_.thermo();
  const std::vector<PairSide>& side = points_.side();
  const SubElementVolumes sv = sub_element_volumes(in.x);
  const ElementReference& ref = elements_.reference(view.h0[b]);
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
    rho[a] = thermo.density[k];
    h[a] = side[k].h;
    cs[a] = thermo.sound_speed[k];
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
}

void RhsAssembly::write_rates(const ParticleView& view, const double* X, double* Xdot, StableStep& step) {
  step.reset();
  const double xi = settings_.pair.contact_xi;
  const double contact_step = contact_step_factor(settings_.pair.contact_damping);  // contact time x omega
  const std::vector<double>& vel = points_.vel();
  for (std::size_t i = 0; i < view.n; ++i) {
    particle_rates(view, X, i, Xdot + i * state::block);
    if (!view.is_owned(i)) continue;  // a ghost lacks the neighbours beyond the halo
    const StepTimes mode = particle_step_times(step_inputs(view, X, i), xi, contact_step);
    step.add(i, mode, points_.side()[i].h, &vel[3 * i]);
  }
}

// A particle the lattice holds follows its volume, 3 F^2 Fdot = dJ_i/dt; the pressure and the
// pairs' stretch force act on the centres (add_lattice_forces), and the sub-element viscosity
// stands for its bulk viscosity. Else the bulk viscosity p_B = -c1 rho cs h Fdot acts as a
// pressure on F.
void RhsAssembly::particle_rates(const ParticleView& view, const double* X, std::size_t i, double* f) const {
  const double* x = X + i * state::block;
  const ParticleSums& sum = sums_[i];
  const ParticleThermo& thermo = points_.thermo();
  const double m = view.mass[i], h0 = view.h0[i];
  const double V0 = reference_volume(h0), M = stretch_inertia_scale(settings_, view.flags[i]) * stretch_inertia(m, h0);
  const double F = x[state::stretch], H = x[state::H];
  const double rho = thermo.density[i], cs = thermo.sound_speed[i], P = thermo.pressure[i];
  const double theta = thermo.temperature[i];
  const bool held = settings_.lattice && lattice_.holds(i);
  const double Fdot = held ? sum.lattice_rate / (lattice_.weight(i) * 3 * F * F) : H / M;
  const double dVdF = 3 * F * F * V0;
  const double pB = held ? 0.0 : -settings_.pair.bulk_viscosity * rho * cs * points_.side()[i].h * Fdot;
  const double bulk_dissipation = -dVdF * pB * Fdot;
  bool fixed[3];
  mirrors_.constrained_axes(view.flags[i], fixed);
  for (int d = 0; d < 3; ++d) {
    f[state::c + d] = x[state::p + d] / m;
    f[state::p + d] = fixed[d] ? 0.0 : sum.force[d];
  }
  f[state::stretch] = Fdot;
  f[state::H] = held ? 0.0 : dVdF * P + sum.stretch_force + dVdF * pB;
  f[state::entropy] = (sum.dissipation + bulk_dissipation + sum.heat) / theta;
  for (int k = 0; k < state::element_size; ++k) f[state::element + k] = 0.0;
}

ParticleStepInputs RhsAssembly::step_inputs(const ParticleView& view, const double* X, std::size_t i) const {
  const ParticleSums& sum = sums_[i];
  const double m = view.mass[i], h0 = view.h0[i];
  ParticleStepInputs in;
  in.h = points_.side()[i].h;
  in.h0 = h0;
  in.mass = m;
  in.stretch_inertia = stretch_inertia_scale(settings_, view.flags[i]) * stretch_inertia(m, h0);
  in.stretch = X[i * state::block + state::stretch];
  in.rho = points_.thermo().density[i];
  in.cs = points_.thermo().sound_speed[i];
  in.shear_modulus = materials_[view.material[i]].shear_modulus;
  in.relative_speed2 = sum.relative_speed2;
  in.stiffness = sum.stiffness;
  in.contact_tensor = sum.contact_tensor;
  in.pair_stretch_stiffness = sum.pair_stretch_stiffness;
  in.element_stiffness = sum.element_stiffness;
  in.stretch_stiffness = sum.stretch_stiffness;
  in.in_element = sum.in_element != 0;
  in.lattice_held = settings_.lattice && lattice_.holds(i);
  return in;
}

}  // namespace kessler
