// The Johnson-Cook yield model (declared in plasticity.hpp) and its registration.
#include <algorithm>
#include <cmath>
#include <memory>

#include "kessler/plasticity.hpp"

namespace kessler {

namespace {
bool finite_nonnegative(double x) { return std::isfinite(x) && x >= 0.0; }
}  // namespace

JohnsonCookYield::JohnsonCookYield(const Material& m, const YieldOptions&)
    : A_(m.jc_A), B_(m.jc_B), n_(m.jc_n), C_(m.jc_C), m_(m.jc_m), Tmelt_(m.jc_Tmelt) {
  if (!m.has_johnson_cook) yield_model_error(m, name(), "no Johnson-Cook data");
  if (!finite_nonnegative(A_) || !finite_nonnegative(B_) || !finite_nonnegative(n_) || !finite_nonnegative(C_))
    yield_model_error(m, name(), "A, B, n and C must be >= 0");
  if (!(m_ > 0.0 && std::isfinite(m_))) yield_model_error(m, name(), "m must be positive");
  if (!(Tmelt_ > room_temperature && std::isfinite(Tmelt_)))
    yield_model_error(m, name(), "Tmelt must exceed 298 K");
  if (!(m.jc_epsdot0 > 0.0 && std::isfinite(m.jc_epsdot0)))
    yield_model_error(m, name(), "epsdot0 must be positive");
  inv_epsdot0_ = 1.0 / m.jc_epsdot0;
}

double JohnsonCookYield::yield_stress(const YieldState& st) const {
  const double eps = std::max(st.effective_plastic_strain, 0.0);
  const double strain = A_ + B_ * std::pow(eps, n_);
  // Rates below epsdot0 (and a NaN rate) take the quasi-static value: the log would go negative.
  const double ratio = st.effective_plastic_strain_rate * inv_epsdot0_;
  const double rate = 1.0 + C_ * (ratio > 1.0 ? std::log(ratio) : 0.0);
  const double Tstar =
      std::clamp((st.theta - room_temperature) / (Tmelt_ - room_temperature), 0.0, 1.0);
  const double thermal = 1.0 - std::pow(Tstar, m_);
  return strain * rate * thermal;
}


const YieldModelType& johnson_cook_yield_model() {
  static const YieldModelType type{"johnson_cook", [](const Material& m, const YieldOptions& o) -> std::unique_ptr<YieldModel> {
                                     return std::make_unique<JohnsonCookYield>(m, o);
                                   }};
  return type;
}

}  // namespace kessler
