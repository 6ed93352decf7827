// The ideal-gas EOS and its registration data (see eos_ideal_gas.hpp).
#include "kessler/eos_ideal_gas.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "kessler/units.hpp"

namespace kessler {

// ---------------------------------------------------------------------------------------------
// Ideal gas

IdealGasEos::IdealGasEos(const Material& m)
    : name_(m.name), rho0_(m.rho0), theta0_(m.theta0), cv_(m.cv), gamma_(m.gamma) {
  eos_require(m.rho0 > 0 && std::isfinite(m.rho0), m, "rho0 must be positive");
  eos_require(m.cv > 0 && std::isfinite(m.cv), m, "cv must be positive");
  eos_require(m.theta0 > 0 && std::isfinite(m.theta0), m, "theta0 must be positive");
  eos_require(m.gamma > 1 && std::isfinite(m.gamma), m, "gamma must exceed 1");
  inv_cv_ = 1.0 / cv_;
  inv_rho0_ = 1.0 / rho0_;
}

double IdealGasEos::max_density() const { return std::numeric_limits<double>::infinity(); }

void IdealGasEos::throw_out_of_range(double rho) const {
  throw std::domain_error(eos_range_message("ideal-gas", name_, rho, rho0_, 0.0, max_density()) +
                          " (lower bound exclusive)");
}

ThermoState IdealGasEos::evaluate(double rho, double s) const {
  if (!(rho > 0.0 && rho < std::numeric_limits<double>::infinity())) throw_out_of_range(rho);
  // One log and one exp instead of pow and exp.
  const double theta = theta0_ * std::exp((gamma_ - 1.0) * std::log(rho * inv_rho0_) + s * inv_cv_);
  ThermoState st;
  st.theta = theta;
  st.e = cv_ * theta;
  st.P = (gamma_ - 1.0) * rho * st.e;
  st.cs2 = gamma_ * (gamma_ - 1.0) * st.e;  // gamma P / rho
  st.cv = cv_;
  return st;
}

double IdealGasEos::entropy(double rho, double theta) const {
  if (!(rho > 0.0 && rho < std::numeric_limits<double>::infinity())) throw_out_of_range(rho);
  if (!(theta > 0.0 && std::isfinite(theta)))
    throw std::domain_error("ideal-gas EOS of '" + name_ + "': temperature must be positive and finite");
  return cv_ * (std::log(theta / theta0_) - (gamma_ - 1.0) * std::log(rho * inv_rho0_));
}

// ---------------------------------------------------------------------------------------------
// Registration data

namespace {

std::unique_ptr<Eos> make(const Material& m) { return std::make_unique<IdealGasEos>(m); }

// K_s = gamma P with P = (gamma - 1) rho0 cv theta0.
double bulk_modulus(const Material& m) { return m.gamma * (m.gamma - 1.0) * m.rho0 * m.cv * m.theta0; }

// K = gamma P ~ rho^gamma on an isentrope.
double exponent(const Material& m) { return m.gamma; }

}  // namespace

const EosType& ideal_gas_eos() {
  static const EosType type{
      "ideal_gas",
      "ideal gas u = cv theta, P = (gamma - 1) rho u",
      {reference_density_parameter(), specific_heat_parameter(), reference_temperature_parameter(),
       {"gamma", "", 1.0, &Material::gamma, EosParameter::Bound::above_one,
        std::numeric_limits<double>::quiet_NaN(), nullptr}},
      false,
      make,
      bulk_modulus,
      exponent};
  return type;
}

Material make_ideal_gas(const std::string& name, double gamma, double cv_J_per_kgK, double rho0_g_cm3,
                        double theta0_K) {
  if (!(gamma > 1.0) || !(cv_J_per_kgK > 0.0) || !(rho0_g_cm3 > 0.0) || !(theta0_K > 0.0) ||
      !std::isfinite(gamma) || !std::isfinite(cv_J_per_kgK) || !std::isfinite(rho0_g_cm3) ||
      !std::isfinite(theta0_K))
    throw std::invalid_argument("make_ideal_gas(" + name +
                                "): need gamma > 1 and positive cv, rho0, theta0");
  Material m;
  m.name = name;
  m.eos = "ideal_gas";
  m.gamma = gamma;
  m.cv = cv_J_per_kgK * units::specific_heat_from_SI;
  m.rho0 = rho0_g_cm3;
  m.theta0 = theta0_K;
  return m;
}

}  // namespace kessler
