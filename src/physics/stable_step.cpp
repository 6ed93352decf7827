#include "kessler/stable_step.hpp"

namespace kessler {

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

// Acoustic crossing h/(cs + relative speed), and the two oscillations the penalty drives: the
// centres against their neighbours (omega^2 <= 2 lambda_max / m) and the stretch in the breathing
// mode (in-phase neighbours double the contact term, omega^2 = (k_eos + 2 sum k xi^2 h0^2) / M).
// RK2 amplifies an undamped oscillation by (omega dt)^4 / 4 per step, which the report's bulk
// viscosity (c1 = 0.01) outweighs only for omega dt < ~0.2: the oscillation times are
// 1 / (2 omega), so C = 0.3 gives 0.15. The contacts carry their own damping and take up to
// 1 / omega (contact_step_factor). In an element the longitudinal wave speed
// sqrt(cs^2 + 4/3 mu/rho) sets the crossing time, and the volumetric term adds its springs on
// the centre and the stretch.
StepTimes particle_step_times(const ParticleStepInputs& in, double xi, double contact_step) {
  const double m = in.mass, M = in.stretch_inertia, h0 = in.h0, F = in.stretch;
  const double rho = in.rho, cs = in.cs;
  const double V0 = reference_volume(h0);
  const double mu = in.in_element ? in.shear_modulus : 0.0;
  const double cl = std::sqrt(cs * cs + 4.0 / 3.0 * mu / rho);
  StepTimes mode;
  mode.time[static_cast<int>(StepMode::acoustic)] = in.h / (cl + std::sqrt(in.relative_speed2));
  const double ksum = in.stiffness;
  // Contacts: the Rayleigh quotient of the pair springs, sum_pairs k (e.(u_i - u_j))^2 <=
  // 2 sum_pairs k ((e.u_i)^2 + (e.u_j)^2), bounds every contact frequency of the system by
  // max_i 2 lambda_max(S_i) / m_i, S_i = sum_j k e e^T (lambda_max by Gershgorin: exact for a
  // cubic neighbourhood, 2/3 of sum k there, and sum k for a single pair).
  if (ksum > 0) {
    const double* S = in.contact_tensor;
    const double lambda = std::max({S[0] + std::abs(S[3]) + std::abs(S[5]), S[1] + std::abs(S[3]) + std::abs(S[4]),
                                    S[2] + std::abs(S[4]) + std::abs(S[5])});
    mode.time[static_cast<int>(StepMode::contact)] = contact_step / std::sqrt(2.0 * lambda / m);
  }
  const bool held = in.lattice_held;
  const double k_stretch = 9.0 * V0 * F * rho * cs * cs + 2 * ksum * xi * xi * h0 * h0 + in.pair_stretch_stiffness;
  if (!held) mode.time[static_cast<int>(StepMode::breathing)] = 0.5 / std::sqrt(k_stretch / M);
  if (held && in.element_stiffness > 0)
    mode.time[static_cast<int>(StepMode::element)] = 0.5 / std::sqrt(in.element_stiffness / m);
  if (in.in_element && !held)
    mode.time[static_cast<int>(StepMode::element)] =
        0.5 / std::sqrt(4.0 / 3.0 * in.element_stiffness / m + (k_stretch + in.stretch_stiffness) / M);
  return mode;
}

}  // namespace kessler
