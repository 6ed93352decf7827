// The report's yield model (method.md §4; declared in plasticity.hpp) and its registration.
#include <algorithm>
#include <cmath>
#include <memory>

#include "kessler/plasticity.hpp"

namespace kessler {

namespace {
bool finite_nonnegative(double x) { return std::isfinite(x) && x >= 0.0; }
}  // namespace

ReportYield::ReportYield(const Material& m, const YieldOptions& o)
    : Y0_(m.Y0), alpha_(o.report_alpha), beta_(o.report_beta), theta0_(m.theta0) {
  if (!m.has_strength_data) yield_model_error(m, name(), "needs Y0 and Tm0 (no strength data; try johnson_cook)");
  if (!finite_nonnegative(m.Y0)) yield_model_error(m, name(), "Y0 must be >= 0");
  if (!(std::isfinite(m.Tm0) && m.Tm0 > m.theta0))
    yield_model_error(m, name(), "the melt temperature Tm0 must exceed theta0");
  if (!std::isfinite(alpha_) || !std::isfinite(beta_)) yield_model_error(m, name(), "alpha and beta must be finite");
  inv_range_ = 1.0 / (m.Tm0 - m.theta0);
}

double ReportYield::yield_stress(const YieldState& st) const {
  // <alpha/J>: J <= 0 (inverted or degenerate) has no strength; J = 0 would give inf * 0.
  if (!(st.J > 0.0)) return 0.0;
  const double fJ = std::max(alpha_ / st.J, 0.0);
  const double fT = std::max(1.0 - beta_ * (st.theta - theta0_) * inv_range_, 0.0);
  return fJ * fT * Y0_;
}


const YieldModelType& report_yield_model() {
  static const YieldModelType type{"report", [](const Material& m, const YieldOptions& o) -> std::unique_ptr<YieldModel> {
                                     return std::make_unique<ReportYield>(m, o);
                                   }};
  return type;
}

}  // namespace kessler
