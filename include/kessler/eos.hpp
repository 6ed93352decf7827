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
// Valid for rho in (0, rho0 / (1 - 0.9/s1)] (and <= 0.97 of the singular compression). The table
// covers eta >= table_eta_min; below it (rho < rho0/3.33) the tension isentrope is evaluated in
// closed form, e_s = c0^2 eta^2 / 2 (exact for P_H = rho0 c0^2 eta), so an expanding particle
// stays in range: its tension grows with the expansion and costs it energy, and only a state
// that has the energy goes on expanding.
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
