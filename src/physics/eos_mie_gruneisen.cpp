// The Mie-Gruneisen EOS and its registration data (see eos_mie_gruneisen.hpp). It returns
// e(rho, s) together with its exact derivatives: e_s is tabulated as piecewise polynomials and
// P, cs2 are the derivatives of those polynomials, so that a particle code integrating
// Hamilton's equations with this e conserves energy.
#include "kessler/eos_mie_gruneisen.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "kessler/units.hpp"

namespace kessler {

// ---------------------------------------------------------------------------------------------
// Mie-Gruneisen

namespace {

// Linear Us-up Hugoniot in eta = 1 - rho0/rho, per unit rho0:
//   f(eta) = P_H/rho0 - gamma0 e_H = c0^2 eta (1 - gamma0 eta / 2) / D^2,
// D = 1 - s1 eta in compression and D = 1 in tension (P_H = rho0 c0^2 eta there), and f'(eta).
// f is C1 at eta = 0 (f'' jumps), which is why eta = 0 is a table node.
struct HugoniotSource {
  double c02, s1, gamma0;
  double f(double eta) const {
    const double g = eta - 0.5 * gamma0 * eta * eta;
    if (eta <= 0.0) return c02 * g;
    const double D = 1.0 - s1 * eta;
    return c02 * g / (D * D);
  }
  double df(double eta) const {
    const double g = eta - 0.5 * gamma0 * eta * eta;
    const double dg = 1.0 - gamma0 * eta;
    if (eta <= 0.0) return c02 * dg;
    const double D = 1.0 - s1 * eta;
    return c02 * (dg / (D * D) + 2.0 * s1 * g / (D * D * D));
  }
};

// 8-point Gauss-Legendre on [-1, 1]: exact for degree 15, so the per-interval quadrature error
// is far below round-off for the grid spacings used (f varies on the scale (1 - s1 eta)/s1 >= 0.1/s1).
constexpr double kGaussX[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                               0.7966664774136267,  0.9602898564975363};
constexpr double kGaussW[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                               0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                               0.2223810344533745, 0.1012285362903763};

// integral_a^b exp(gamma0 (b - xi)) f(xi) dxi (b < a allowed).
double propagated_source(const HugoniotSource& src, double a, double b) {
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  double sum = 0.0;
  for (int q = 0; q < 8; ++q) {
    const double xi = mid + half * kGaussX[q];
    sum += kGaussW[q] * std::exp(src.gamma0 * (b - xi)) * src.f(xi);
  }
  return half * sum;
}

}  // namespace

MieGruneisenEos::MieGruneisenEos(const Material& m, int intervals_per_unit_eta)
    : name_(m.name), rho0_(m.rho0), theta0_(m.theta0), cv_(m.cv), gamma0_(m.gamma0), c0_(m.c0) {
  eos_require(m.rho0 > 0 && std::isfinite(m.rho0), m, "rho0 must be positive");
  eos_require(m.cv > 0 && std::isfinite(m.cv), m, "cv must be positive");
  eos_require(m.theta0 > 0 && std::isfinite(m.theta0), m, "theta0 must be positive");
  eos_require(m.c0 > 0 && std::isfinite(m.c0), m, "c0 must be positive");
  eos_require(m.s1 >= 0 && std::isfinite(m.s1), m, "s1 must be non-negative");
  eos_require(std::isfinite(m.gamma0), m, "gamma0 must be finite");
  eos_require(intervals_per_unit_eta >= 16, m, "table too coarse");
  inv_cv_ = 1.0 / cv_;
  cs2_floor_ = 1e-6 * c0_ * c0_;

  // Valid range: every expanded density (rho > 0; below the table, eta < table_eta_min, the
  // tension isentrope's closed form); compression capped at eta = 0.9/s1 (P_H is singular at
  // eta = 1/s1) and at 0.97 of the singular density rho0 s1/(s1 - 1).
  const double eta_min = table_eta_min;
  const double eta_max = 0.9 / std::max(m.s1, 1.0);
  rho_min_ = 0.0;
  rho_max_ = rho0_ / (1.0 - eta_max);
  if (m.s1 > 1.0) rho_max_ = std::min(rho_max_, 0.97 * rho0_ * m.s1 / (m.s1 - 1.0));

  // Uniform grid in eta with a node at eta = 0 (where e_s = 0 and f'' jumps), covering the range.
  h_ = 1.0 / intervals_per_unit_eta;
  inv_h_ = static_cast<double>(intervals_per_unit_eta);
  const int n_neg = static_cast<int>(std::ceil(-eta_min * inv_h_));
  const int n_pos = static_cast<int>(std::ceil(eta_max * inv_h_));
  eta_lo_ = -n_neg * h_;
  const int n_nodes = n_neg + n_pos + 1;
  eos_require(n_pos * h_ * m.s1 < 1.0, m, "table reaches the Hugoniot singularity");

  // Reference isentrope through (rho0, theta0): de_s/deta = gamma0 e_s + f(eta), e_s(0) = 0
  // (method.md section 8 written in eta). The ODE is linear, so each step is its exact solution
  //   e(b) = exp(gamma0 (b - a)) e(a) + integral_a^b exp(gamma0 (b - xi)) f(xi) dxi,
  // integrated outwards from eta = 0 in both directions.
  const HugoniotSource src{c0_ * c0_, m.s1, gamma0_};
  auto node_eta = [&](int j) { return (j - n_neg) * h_; };
  std::vector<double> e(n_nodes, 0.0), de(n_nodes), d2e(n_nodes);
  for (int j = n_neg; j + 1 < n_nodes; ++j) {
    const double a = node_eta(j), b = node_eta(j + 1);
    e[j + 1] = std::exp(gamma0_ * (b - a)) * e[j] + propagated_source(src, a, b);
  }
  for (int j = n_neg; j > 0; --j) {
    const double a = node_eta(j), b = node_eta(j - 1);
    e[j - 1] = std::exp(gamma0_ * (b - a)) * e[j] + propagated_source(src, a, b);
  }
  for (int j = 0; j < n_nodes; ++j) {
    const double eta = node_eta(j);
    de[j] = gamma0_ * e[j] + src.f(eta);        // the ODE itself
    d2e[j] = gamma0_ * de[j] + src.df(eta);     // its derivative
  }

  // Quintic Hermite per interval (C2: e_s, e_s', e_s'' continuous), stored as power-series
  // coefficients in t = (eta - eta_j)/h for Horner evaluation.
  coef_.resize(n_nodes - 1);
  for (int j = 0; j + 1 < n_nodes; ++j) {
    const double p0 = e[j], d0 = h_ * de[j], s0 = h_ * h_ * d2e[j];
    const double p1 = e[j + 1], d1 = h_ * de[j + 1], s1 = h_ * h_ * d2e[j + 1];
    const double A = p1 - p0 - d0 - 0.5 * s0, B = d1 - d0 - s0, C = s1 - s0;
    double* c = coef_[j].c;
    c[0] = p0;
    c[1] = d0;
    c[2] = 0.5 * s0;
    c[3] = 10.0 * A - 4.0 * B + 0.5 * C;
    c[4] = -15.0 * A + 7.0 * B - C;
    c[5] = 6.0 * A - 3.0 * B + 0.5 * C;
  }
}

void MieGruneisenEos::throw_out_of_range(double rho) const {
  throw std::domain_error(eos_range_message("Mie-Gruneisen", name_, rho, rho0_, rho_min_, rho_max_) +
                          " (lower bound exclusive)");
}

ThermoState MieGruneisenEos::evaluate(double rho, double s) const {
  if (!(rho > rho_min_ && rho <= rho_max_)) throw_out_of_range(rho);  // also catches NaN
  const double x = rho0_ / rho;  // = 1 - eta
  const double eta = 1.0 - x;

  double es, des, d2es;
  if (eta < table_eta_min) {
    // With P_H = rho0 c0^2 eta in tension the isentrope is exactly e_s = c0^2 eta^2 / 2.
    const double c02 = c0_ * c0_;
    es = 0.5 * c02 * eta * eta;
    des = c02 * eta;
    d2es = c02;
  } else {
    const double u = (eta - eta_lo_) * inv_h_;
    const std::size_t last = coef_.size() - 1;
    const std::size_t i = std::min(static_cast<std::size_t>(u), last);
    const double t = u - static_cast<double>(i);
    const double* c = coef_[i].c;
    es = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    des = (c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])))) * inv_h_;
    d2es = (2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]))) * (inv_h_ * inv_h_);
  }

  // Thermal part: e_th = cv theta_ref(eta) (exp(s/cv) - 1), theta_ref = theta0 exp(gamma0 eta);
  // d e_th/d eta = gamma0 e_th. expm1 keeps P(rho0, 0) = 0 exactly and small s accurate.
  const double theta_ref = theta0_ * std::exp(gamma0_ * eta);
  const double g = std::expm1(s * inv_cv_);
  const double e_th = cv_ * theta_ref * g;

  ThermoState st;
  st.e = es + e_th;
  st.P = rho0_ * (des + gamma0_ * e_th);                          // rho0 de/deta = rho^2 de/drho
  st.theta = theta_ref + theta_ref * g;                           // de/ds
  const double cs2 = x * x * (d2es + gamma0_ * gamma0_ * e_th);   // (rho0/rho^2) dP/deta
  st.cs2 = cs2 > cs2_floor_ ? cs2 : cs2_floor_;
  st.cv = cv_;
  return st;
}

double MieGruneisenEos::entropy(double rho, double theta) const {
  if (!(rho > rho_min_ && rho <= rho_max_)) throw_out_of_range(rho);
  if (!(theta > 0.0 && std::isfinite(theta)))
    throw std::domain_error("Mie-Gruneisen EOS of '" + name_ + "': temperature must be positive and finite");
  const double eta = 1.0 - rho0_ / rho;
  return cv_ * (std::log(theta / theta0_) - gamma0_ * eta);
}

// ---------------------------------------------------------------------------------------------
// Registration data

namespace {

std::unique_ptr<Eos> make(const Material& m) { return std::make_unique<MieGruneisenEos>(m); }

double bulk_modulus(const Material& m) { return m.rho0 * m.c0 * m.c0; }

// K' = 4 s1 - 1: the pressure derivative of the modulus of a linear Us-up Hugoniot.
double exponent(const Material& m) { return 4.0 * m.s1 - 1.0; }

constexpr double required = std::numeric_limits<double>::quiet_NaN();

}  // namespace

const EosType& mie_gruneisen_eos() {
  using Bound = EosParameter::Bound;
  static const EosType type{
      "mie_gruneisen",
      "Mie-Gruneisen, linear Us-up Hugoniot, Gamma rho constant",
      {reference_density_parameter(),
       {"c0", "km/s", units::velocity_from_km_per_s, &Material::c0, Bound::positive, required, nullptr},
       {"s1", "", 1.0, &Material::s1, Bound::nonnegative, required, nullptr},
       {"gamma0", "", 1.0, &Material::gamma0, Bound::finite, required, nullptr},
       {"b", "", 1.0, &Material::b, Bound::finite, 0.0,
        "the Mie-Gruneisen EOS holds Gamma rho constant (docs/method.md §8)"},
       specific_heat_parameter(), reference_temperature_parameter()},
      true,
      make,
      bulk_modulus,
      exponent};
  return type;
}

}  // namespace kessler
