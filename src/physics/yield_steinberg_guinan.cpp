// The Steinberg-Guinan yield model (declared in plasticity.hpp) and its registration.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "kessler/plasticity.hpp"

namespace kessler {

namespace {
bool finite_nonnegative(double x) { return std::isfinite(x) && x >= 0.0; }
}  // namespace

SteinbergGuinanYield::SteinbergGuinanYield(const Material& m, const YieldOptions&)
    : rho0_(m.rho0), Y0_(m.Y0), Ymax_(m.Ymax), beta_(m.sg_beta), n_(m.sg_n),
      eps_i_(m.sg_eps_i), A_(m.sg_A), B_(m.sg_B), Tm0_(m.Tm0), a_(m.melt_a),
      gamma0_(m.gamma0) {
  if (!m.has_strength_data) yield_model_error(m, name(), "no Steinberg-Guinan data (try johnson_cook)");
  if (!(m.rho0 > 0.0 && std::isfinite(m.rho0))) yield_model_error(m, name(), "rho0 must be positive");
  if (!finite_nonnegative(Y0_) || !finite_nonnegative(Ymax_)) yield_model_error(m, name(), "Y0 and Ymax must be >= 0");
  if (!finite_nonnegative(beta_) || !finite_nonnegative(n_)) yield_model_error(m, name(), "beta and n must be >= 0");
  if (!finite_nonnegative(eps_i_)) yield_model_error(m, name(), "the initial strain eps_i must be >= 0");
  if (!(Tm0_ > 0.0 && std::isfinite(Tm0_))) yield_model_error(m, name(), "Tm0 must be positive");
  if (!std::isfinite(A_) || !std::isfinite(B_) || !std::isfinite(a_) || !std::isfinite(gamma0_))
    yield_model_error(m, name(), "A, B, melt_a and gamma0 must be finite");
}

double SteinbergGuinanYield::melt_temperature(double rho) const {
  const double eta = rho / rho0_;
  return Tm0_ * std::exp(2.0 * a_ * (1.0 - 1.0 / eta)) * std::pow(eta, 2.0 * (gamma0_ - a_ - 1.0 / 3.0));
}

double SteinbergGuinanYield::shear_modulus_ratio(double rho, double P, double theta) const {
  const double eta = rho / rho0_;
  return 1.0 + A_ * P / std::cbrt(eta) - B_ * (theta - 300.0);  // 300 K: the fit's reference
}

double SteinbergGuinanYield::yield_stress(const YieldState& st) const {
  if (!(st.rho > 0.0 && std::isfinite(st.rho)))
    throw std::domain_error("Steinberg-Guinan yield: density must be positive and finite");
  if (st.theta >= melt_temperature(st.rho)) return 0.0;
  const double strain = std::max(st.effective_plastic_strain + eps_i_, 0.0);
  const double hardening = std::min(Y0_ * std::pow(1.0 + beta_ * strain, n_), Ymax_);
  return hardening * std::max(shear_modulus_ratio(st.rho, st.P, st.theta), 0.0);
}


const YieldModelType& steinberg_guinan_yield_model() {
  static const YieldModelType type{"steinberg_guinan", [](const Material& m, const YieldOptions& o) -> std::unique_ptr<YieldModel> {
                                     return std::make_unique<SteinbergGuinanYield>(m, o);
                                   }};
  return type;
}

}  // namespace kessler
