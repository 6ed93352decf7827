// Equations of state in (rho, s) form (method.md section 8).
// Pointwise, PETSc-free. Internal units (units.hpp).
#pragma once
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "kessler/material.hpp"

namespace kessler {

// Everything a particle needs from its EOS at (rho, s).
struct ThermoState {
  double e = 0;      // specific internal energy u(rho, s)
  double P = 0;      // pressure rho^2 du/drho|s
  double theta = 0;  // temperature du/ds|rho
  double cs2 = 0;    // isentropic sound speed squared dP/drho|s (>= a small floor)
  double cv = 0;     // specific heat at constant volume
};

class Eos {
 public:
  virtual ~Eos() = default;
  // Thermodynamic state at density rho and specific entropy s. Throws std::domain_error
  // when rho is outside the range the EOS is valid for (the caller reports it as numerical trouble).
  virtual ThermoState evaluate(double rho, double s) const = 0;
  // Specific entropy of the state (rho, theta); inverse of evaluate(...).theta.
  virtual double entropy(double rho, double theta) const = 0;
  // Range of densities where evaluate() is valid.
  virtual double min_density() const = 0;
  virtual double max_density() const = 0;
};

// Build the EOS of a material (tabulates the reference isentrope for Mie-Gruneisen).
// Throws std::invalid_argument for unphysical parameters (rho0, cv, theta0, c0 <= 0, gamma <= 1).
std::unique_ptr<Eos> make_eos(const Material& material);

// The two implementations are exposed (and final) so that a caller that knows the kind can call
// evaluate() without virtual dispatch.

// Ideal gas: u = cv theta, theta = theta0 (rho/rho0)^(gamma-1) exp(s/cv), P = (gamma-1) rho u,
// cs2 = gamma P / rho; s = 0 at (rho0, theta0). Valid for 0 < rho < inf.
class IdealGasEos final : public Eos {
 public:
  explicit IdealGasEos(const Material& material);
  ThermoState evaluate(double rho, double s) const override;
  double entropy(double rho, double theta) const override;
  double min_density() const override { return 0.0; }  // exclusive bound
  double max_density() const override;                // +infinity
 private:
  [[noreturn]] void throw_out_of_range(double rho) const;
  std::string name_;
  double rho0_, theta0_, cv_, gamma_, inv_cv_, inv_rho0_;
};

// Mie-Gruneisen with a linear Us-up Hugoniot and Gamma rho = gamma0 rho0 (method.md section 8), in
// entropy form with s = 0 at (rho0, theta0). With eta = 1 - rho0/rho:
//   theta = theta0 exp(gamma0 eta + s/cv),  e = e_s(eta) + cv theta0 exp(gamma0 eta) (exp(s/cv) - 1),
// and P = rho0 de/deta = rho^2 de/drho|s. The reference isentrope e_s is integrated once (exact
// solution of the linear ODE de_s/deta = gamma0 e_s + P_H/rho0 - gamma0 e_H, Gauss-Legendre
// quadrature per interval) and stored as quintic Hermite polynomials on a uniform grid in eta, so
// P and cs2 are the analytic derivatives of the returned e (thermodynamically exact to round-off).
// Valid for rho in (0, rho0 / (1 - 0.9/s1)] (and <= 0.97 of the singular compression).
// Expanded states, eta < expanded_eta (rho < rho0/1.1): the tension isentrope c0^2 eta^2/2 (its
// pressure rho0 c0^2 eta grows without bound) gives way, C2, to e_c = E + A w + B w^2,
// w = exp(expanded_kappa (eta - expanded_eta)): the cold tension peaks (-0.245 rho0 c0^2 at
// rho = 0.68 rho0) and returns to 0 as rho -> 0, and the energy to the cohesive energy
// E = 0.327 c0^2 (al6061t6 9.0 MJ/kg, cu_ofhc 5.1, tungsten 5.3; heats of vaporization 10.9, 4.7,
// 4.5). The thermal part keeps Gruneisen's Gamma at its value there, Gamma_x = gamma0 rho0/rho_x
// (Gamma rho = gamma0 rho0 would cool an expanding state as exp(gamma0 eta), without bound): a
// gas-like P_th = Gamma_x rho e_th (e and P continuous at rho_x, cs2 jumps by rho dGamma/drho e_th).
// Debris clouds expand to vapour densities with it.
class MieGruneisenEos final : public Eos {
 public:
  static constexpr double expanded_eta = -0.1;
  static constexpr double expanded_kappa = 1.5;
  explicit MieGruneisenEos(const Material& material, int intervals_per_unit_eta = 512);
  ThermoState evaluate(double rho, double s) const override;
  double entropy(double rho, double theta) const override;
  double min_density() const override { return rho_min_; }  // 0, exclusive
  double max_density() const override { return rho_max_; }
  std::size_t table_intervals() const { return coef_.size(); }

 private:
  struct Interval { double c[6]; };  // e_s on one interval as a quintic in t in [0, 1)
  [[noreturn]] void throw_out_of_range(double rho) const;
  std::string name_;
  std::vector<Interval> coef_;
  double rho0_, theta0_, cv_, inv_cv_, gamma0_, c0_;
  double rho_min_, rho_max_;
  double expanded_E_ = 0, expanded_A_ = 0, expanded_B_ = 0;
  double theta_x_ = 0, inv_x_x_ = 0, gamma_x_ = 0;
  double eta_lo_, h_, inv_h_;  // table grid: eta_lo + i h, i = 0..coef_.size()
  double cs2_floor_;
};

}  // namespace kessler
