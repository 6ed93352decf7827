// The ideal-gas EOS (registered as "ideal_gas"), exposed and final so that a caller that knows
// the kind can call evaluate() without virtual dispatch.
#pragma once
#include <string>

#include "kessler/eos.hpp"

namespace kessler {

// Ideal gas: u = cv theta, theta = theta0 (rho/rho0)^(gamma-1) exp(s/cv), P = (gamma-1) rho u,
// cs2 = gamma P / rho; s = 0 at (rho0, theta0). Valid for 0 < rho < inf.
// Parameters: rho0, cv, theta0, gamma (> 1). K0 = gamma P(rho0, theta0), exponent gamma.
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

}  // namespace kessler
