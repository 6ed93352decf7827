// The Mie-Gruneisen EOS (registered as "mie_gruneisen"), exposed and final so that a caller that
// knows the kind can call evaluate() without virtual dispatch.
#pragma once
#include <string>
#include <vector>

#include "kessler/eos.hpp"

namespace kessler {

// Mie-Gruneisen with a linear Us-up Hugoniot and Gamma rho = gamma0 rho0 (method.md section 8), in
// entropy form with s = 0 at (rho0, theta0). With eta = 1 - rho0/rho:
//   theta = theta0 exp(gamma0 eta + s/cv),  e = e_s(eta) + cv theta0 exp(gamma0 eta) (exp(s/cv) - 1),
// and P = rho0 de/deta = rho^2 de/drho|s. The reference isentrope e_s is integrated once (exact
// solution of the linear ODE de_s/deta = gamma0 e_s + P_H/rho0 - gamma0 e_H, Gauss-Legendre
// quadrature per interval) and stored as quintic Hermite polynomials on a uniform grid in eta, so
// P and cs2 are the analytic derivatives of the returned e (thermodynamically exact to round-off).
// Valid for rho in (0, rho0 / (1 - 0.9/s1)] (and <= 0.97 of the singular compression). The table
// covers eta >= table_eta_min; below it (rho < rho0/3.33) the tension isentrope is evaluated in
// closed form, e_s = c0^2 eta^2 / 2 (exact for P_H = rho0 c0^2 eta), so an expanding particle
// stays in range: its tension grows with the expansion and costs it energy, and only a state
// that has the energy goes on expanding.
// Parameters: rho0, c0 (> 0), s1 (>= 0), gamma0, b (tabulated, unused: Gamma rho is constant), cv,
// theta0. K0 = rho0 c0^2; exponent K' = 4 s1 - 1 (the pressure derivative of the modulus).
class MieGruneisenEos final : public Eos {
 public:
  static constexpr double table_eta_min = 1.0 - 1.0 / 0.3;
  explicit MieGruneisenEos(const Material& material, int intervals_per_unit_eta = 512);
  ThermoState evaluate(double rho, double s) const override;
  double entropy(double rho, double theta) const override;
  double min_density() const override { return rho_min_; }  // 0, exclusive
  double max_density() const override { return rho_max_; }

 private:
  struct Interval { double c[6]; };  // e_s on one interval as a quintic in t in [0, 1)
  [[noreturn]] void throw_out_of_range(double rho) const;
  std::string name_;
  std::vector<Interval> coef_;
  double rho0_, theta0_, cv_, inv_cv_, gamma0_, c0_;
  double rho_min_, rho_max_;
  double eta_lo_, h_, inv_h_;  // table grid: eta_lo + i h, i = 0..coef_.size()
  double cs2_floor_;
};

}  // namespace kessler
