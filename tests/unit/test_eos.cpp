// Equations of state (method.md section 8): thermodynamic consistency by finite differences,
// the Hugoniot against validation.md section 1, the reference state, the valid range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "kessler/eos.hpp"
#include "kessler/eos_ideal_gas.hpp"
#include "kessler/eos_mie_gruneisen.hpp"
#include "kessler/material.hpp"
#include "kessler/units.hpp"

namespace kessler {
namespace {

Material builtin(const std::string& name) { return builtin_material(name); }

// Air-like gas: gamma 1.4, cv 718 J/(kg K), rho0 1.2e-3 g/cm^3.
Material test_gas() { return make_ideal_gas("air", 1.4, 718.0, 1.2e-3); }

std::vector<Material> consistency_materials() {
  return {builtin("al6061t6"), builtin("cu_ofhc"), builtin("tungsten"), test_gas()};
}

// Relative difference, with a pressure scale that keeps it meaningful where P crosses zero.
double rel_diff(double a, double b, double scale) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), scale});
}

// Density ratios of the consistency checks; 4/3 puts eta = 0.25 exactly on a table node.
const double kRatios[] = {0.8, 0.9, 1.0, 1.05, 1.2, 4.0 / 3.0, 1.4, 1.6};
const double kTemperatures[] = {300.0, 1000.0, 5000.0};

TEST(EosConsistency, PressureAndTemperatureAreDerivativesOfEnergy) {
  for (const auto& m : consistency_materials()) {
    const auto eos = make_eos(m);
    const double K0 = m.reference_bulk_modulus();
    for (double r : kRatios) {
      const double rho = r * m.rho0;
      ASSERT_LE(rho * (1 + 1e-5), eos->max_density()) << m.name;
      for (double T : kTemperatures) {
        const double s = eos->entropy(rho, T);
        const ThermoState st = eos->evaluate(rho, s);
        EXPECT_NEAR(st.theta, T, 1e-10 * T) << m.name << " entropy() must invert theta";

        // P = rho^2 de/drho|s by central differences.
        const double drho = 1e-5 * rho;
        const double e_plus = eos->evaluate(rho + drho, s).e;
        const double e_minus = eos->evaluate(rho - drho, s).e;
        const double P_fd = rho * rho * (e_plus - e_minus) / (2 * drho);
        // Near (rho0, 300 K) P -> 0: there the difference is judged on 1e-3 K0 (the central
        // difference itself is off by ~1e-11 K0 from its drho^2 term).
        EXPECT_LE(rel_diff(st.P, P_fd, 1e-3 * K0), 1e-6)
            << m.name << " rho/rho0=" << r << " T=" << T << " P=" << st.P << " P_fd=" << P_fd;

        // theta = de/ds|rho.
        const double ds = 1e-4 * m.cv;
        const double theta_fd =
            (eos->evaluate(rho, s + ds).e - eos->evaluate(rho, s - ds).e) / (2 * ds);
        EXPECT_LE(rel_diff(st.theta, theta_fd, 0.0), 1e-6) << m.name << " rho/rho0=" << r << " T=" << T;

        EXPECT_DOUBLE_EQ(st.cv, m.cv);
      }
    }
  }
}

TEST(EosConsistency, SoundSpeedIsIsentropicPressureDerivative) {
  for (const auto& m : consistency_materials()) {
    const auto eos = make_eos(m);
    for (double r : kRatios) {
      // At rho0 itself dP/drho has a kink (the Hugoniot fit is linear in tension), so a central
      // difference is off by O(drho) there: checked one-sided below.
      if (r == 1.0) continue;
      const double rho = r * m.rho0;
      for (double T : kTemperatures) {
        const double s = eos->entropy(rho, T);
        const ThermoState st = eos->evaluate(rho, s);
        const double drho = 1e-5 * rho;
        const double dPdrho =
            (eos->evaluate(rho + drho, s).P - eos->evaluate(rho - drho, s).P) / (2 * drho);
        EXPECT_GT(st.cs2, 0.0);
        EXPECT_LE(rel_diff(st.cs2, dPdrho, 0.0), 1e-6)
            << m.name << " rho/rho0=" << r << " T=" << T << " cs2=" << st.cs2 << " fd=" << dPdrho;
      }
    }
  }
}

// cs2 is continuous through the reference density, where d2P/drho2 jumps: second-order
// one-sided differences from either side both match it.
TEST(EosConsistency, SoundSpeedContinuousAtReferenceDensity) {
  for (const auto& m : consistency_materials()) {
    const auto eos = make_eos(m);
    for (double T : kTemperatures) {
      const double s = eos->entropy(m.rho0, T);
      const ThermoState st = eos->evaluate(m.rho0, s);
      for (double sign : {+1.0, -1.0}) {
        const double d = sign * 1e-5 * m.rho0;
        const double P0 = st.P, P1 = eos->evaluate(m.rho0 + d, s).P, P2 = eos->evaluate(m.rho0 + 2 * d, s).P;
        const double dPdrho = (-3 * P0 + 4 * P1 - P2) / (2 * d);
        EXPECT_LE(rel_diff(st.cs2, dPdrho, 0.0), 1e-6) << m.name << " T=" << T << " side=" << sign;
      }
    }
  }
}

// The Mie-Gruneisen form P(rho, e) = P_H + gamma0 rho0 (e - e_H) must hold everywhere in the
// table, including strong compression and tension down to the expanded branch; P_H and e_H
// computed here independently.
TEST(MieGruneisenEos, ReproducesMieGruneisenFormAcrossTheTable) {
  for (const char* name : {"al6061t6", "cu_ofhc", "tungsten", "tantalum"}) {
    const Material m = builtin(name);
    const auto eos = make_eos(m);
    const double K0 = m.rho0 * m.c0 * m.c0;
    const double lo = m.rho0 / (1 - MieGruneisenEos::table_eta_min);
    const int n = 97;
    for (int k = 0; k <= n; ++k) {
      const double rho = std::min(eos->max_density(), lo + (eos->max_density() - lo) * k / n);
      const double eta = 1.0 - m.rho0 / rho;
      const double PH = eta > 0 ? K0 * eta / ((1 - m.s1 * eta) * (1 - m.s1 * eta)) : K0 * eta;
      const double eH = PH * eta / (2 * m.rho0);
      for (double T : {300.0, 2000.0}) {
        const ThermoState st = eos->evaluate(rho, eos->entropy(rho, T));
        const double P_mg = PH + m.gamma0 * m.rho0 * (st.e - eH);
        EXPECT_LE(std::abs(st.P - P_mg), 1e-9 * std::max(K0, std::abs(PH)))
            << name << " rho/rho0=" << rho / m.rho0 << " T=" << T;
      }
    }
  }
}

// validation.md section 1: symmetric planar impact, exact for the linear Us-up fits.
TEST(MieGruneisenEos, HugoniotPressuresMatchValidationTable) {
  struct Case { const char* material; double up_km_s; double P_GPa; };
  const Case cases[] = {{"al6061t6", 0.5, 8.028}, {"al6061t6", 1.0, 17.948}, {"cu_ofhc", 0.25, 9.627}};
  for (const auto& c : cases) {
    const Material m = builtin(c.material);
    const auto eos = make_eos(m);
    const double up = c.up_km_s * units::velocity_from_km_per_s;
    const double Us = m.c0 + m.s1 * up;
    const double rho = m.rho0 * Us / (Us - up);
    const double e_target = 0.5 * up * up;

    // Entropy of the shocked state: Newton on e(rho, s) = e_target, de/ds = theta.
    double s = 0.0;
    for (int it = 0; it < 50; ++it) {
      const ThermoState st = eos->evaluate(rho, s);
      const double step = (e_target - st.e) / st.theta;
      s += step;
      if (std::abs(step) < 1e-14 * m.cv) break;
    }
    const ThermoState st = eos->evaluate(rho, s);
    EXPECT_NEAR(st.e, e_target, 1e-12 * e_target);
    EXPECT_GT(s, 0.0) << "a shock must raise the entropy";
    EXPECT_GT(st.theta, m.theta0);
    const double P_GPa = st.P * units::pressure_to_GPa;
    EXPECT_NEAR(P_GPa, c.P_GPa, 1e-3 * c.P_GPa) << c.material << " up=" << c.up_km_s << " km/s";
  }
}

TEST(MieGruneisenEos, ReferenceStateIsStressFreeAtTheta0) {
  for (const auto& m : builtin_materials()) {
    const auto eos = make_eos(m);
    const ThermoState st = eos->evaluate(m.rho0, 0.0);
    EXPECT_NEAR(st.P, 0.0, 1e-14 * m.reference_bulk_modulus()) << m.name;
    EXPECT_NEAR(st.e, 0.0, 1e-16) << m.name;
    EXPECT_NEAR(st.theta, 300.0, 1e-12) << m.name;
    EXPECT_NEAR(eos->entropy(m.rho0, 300.0), 0.0, 1e-16) << m.name;
    // Reference bulk modulus and sound speed: rho0 cs2 = rho0 c0^2.
    EXPECT_NEAR(m.rho0 * st.cs2, m.reference_bulk_modulus(), 1e-9 * m.reference_bulk_modulus()) << m.name;
  }
}

// bulk_modulus_exponent() is the K' = dK/dP of the compression branch at P = 0.
TEST(EosConsistency, BulkModulusExponentIsPressureDerivativeOfK) {
  for (const auto& m : consistency_materials()) {
    const auto eos = make_eos(m);
    const double s = 0.0;
    const double d = 1e-5;
    const ThermoState a = eos->evaluate(m.rho0 * (1 + d), s);
    const ThermoState b = eos->evaluate(m.rho0 * (1 + 2 * d), s);
    const double Kp = ((1 + 2 * d) * m.rho0 * b.cs2 - (1 + d) * m.rho0 * a.cs2) / (b.P - a.P);
    EXPECT_NEAR(Kp, m.bulk_modulus_exponent(), 1e-3 * m.bulk_modulus_exponent()) << m.name;
  }
}

TEST(MieGruneisenEos, OutsideValidRangeThrowsDomainError) {
  const Material m = builtin("al6061t6");
  const auto eos = make_eos(m);
  // Documented range: 0 (exclusive) .. rho0 / (1 - 0.9/s1).
  EXPECT_EQ(eos->min_density(), 0.0);
  EXPECT_NEAR(eos->max_density(), m.rho0 / (1 - 0.9 / m.s1), 1e-12);
  EXPECT_LT(eos->max_density(), m.rho0 * m.s1 / (m.s1 - 1));
  EXPECT_NO_THROW(eos->evaluate(1e-9 * m.rho0, 0.0));
  EXPECT_NO_THROW(eos->evaluate(eos->max_density(), 0.0));
  EXPECT_THROW(eos->evaluate(0.0, 0.0), std::domain_error);
  EXPECT_THROW(eos->evaluate(eos->max_density() * 1.001, 0.0), std::domain_error);
  EXPECT_THROW(eos->evaluate(std::numeric_limits<double>::quiet_NaN(), 0.0), std::domain_error);
  EXPECT_THROW(eos->evaluate(-1.0, 0.0), std::domain_error);
  EXPECT_THROW(eos->entropy(m.rho0, -5.0), std::domain_error);
  try {
    eos->evaluate(10.0, 0.0);
    FAIL() << "expected domain_error";
  } catch (const std::domain_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("al6061t6"), std::string::npos) << what;
    EXPECT_NE(what.find("rho = 10"), std::string::npos) << what;
    EXPECT_NE(what.find("valid range"), std::string::npos) << what;
  }
}

// Below the table (rho < 0.3 rho0) the tension isentrope in closed form: thermodynamically
// consistent (P = rho^2 de/drho, theta = de/ds, cs2 = dP/drho by finite differences) down to
// 0.01 rho0; continuous with the table (e, P, cs2); the cold pressure rho0 c0^2 eta; and no
// energy from nothing along an isentrope (e - e(rho0) = -integral P dV by quadrature).
TEST(MieGruneisenEos, BelowTheTableTheTensionIsentropeIsExactAndConsistent) {
  for (const char* name : {"al6061t6", "cu_ofhc", "tungsten"}) {
    SCOPED_TRACE(name);
    const Material m = builtin(name);
    const auto eos = make_eos(m);
    const double K0 = m.rho0 * m.c0 * m.c0, c02 = m.c0 * m.c0;
    for (double r : {0.2, 0.05, 0.01}) {
      const double rho = r * m.rho0;
      for (double T : {300.0, 3000.0, 20000.0}) {
        const double s = eos->entropy(rho, T);
        const ThermoState st = eos->evaluate(rho, s);
        EXPECT_NEAR(st.theta, T, 1e-9 * T);
        const double d = 1e-5 * rho;
        const ThermoState p = eos->evaluate(rho + d, s), q = eos->evaluate(rho - d, s);
        EXPECT_LE(rel_diff(st.P, rho * rho * (p.e - q.e) / (2 * d), 1e-9 * K0), 1e-6) << "r " << r << " T " << T;
        EXPECT_LE(rel_diff(st.cs2, (p.P - q.P) / (2 * d), 0.0), 1e-5) << "r " << r << " T " << T;
        const double ds = 1e-4 * m.cv;
        EXPECT_LE(rel_diff(st.theta, (eos->evaluate(rho, s + ds).e - eos->evaluate(rho, s - ds).e) / (2 * ds), 0.0), 1e-6);
      }
      // On the reference isentrope (s = 0) the pressure is the cold tension rho0 c0^2 eta.
      const double eta = 1 - m.rho0 / rho;
      EXPECT_NEAR(eos->evaluate(rho, 0.0).P, K0 * eta, 1e-12 * K0 * std::abs(eta));
    }
    // Where the closed form meets the table: e, P and cs2 continuous.
    const double rho_x = m.rho0 / (1 - MieGruneisenEos::table_eta_min);
    for (double T : {300.0, 3000.0}) {
      const double s = eos->entropy(rho_x, T);
      const ThermoState below = eos->evaluate(rho_x * (1 - 1e-12), s), above = eos->evaluate(rho_x * (1 + 1e-12), s);
      EXPECT_NEAR(below.e, above.e, 1e-9 * c02);
      EXPECT_NEAR(below.P, above.P, 1e-8 * K0);
      EXPECT_NEAR(below.cs2, above.cs2, 1e-7 * c02);
    }
    // Work along the isentrope from rho0 to 0.01 rho0 (Simpson in ln rho): e(rho) - e(rho0) = int P/rho dln rho.
    const double s0 = eos->entropy(m.rho0, 300.0);
    const int n = 4000;
    const double a = std::log(m.rho0), b = std::log(0.01 * m.rho0), h = (b - a) / n;
    double work = 0;
    for (int k = 0; k <= n; ++k) {
      const double rho = std::exp(a + k * h);
      const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      work += w * eos->evaluate(rho, s0).P / rho;
    }
    work *= h / 3;
    const double de = eos->evaluate(0.01 * m.rho0, s0).e - eos->evaluate(m.rho0, s0).e;
    EXPECT_NEAR(de, work, 1e-6 * std::abs(de));
  }
}

TEST(IdealGasEos, MatchesClosedForm) {
  const Material m = test_gas();
  const auto eos = make_eos(m);
  EXPECT_EQ(eos->min_density(), 0.0);
  EXPECT_TRUE(std::isinf(eos->max_density()));
  const ThermoState ref = eos->evaluate(m.rho0, 0.0);
  EXPECT_NEAR(ref.theta, 300.0, 1e-12);
  const double cv = 718.0 * 1e-8;
  for (double r : {1e-3, 0.5, 1.0, 3.0, 1e3}) {
    for (double s : {-2 * cv, 0.0, 1.5 * cv}) {
      const double rho = r * m.rho0;
      const ThermoState st = eos->evaluate(rho, s);
      const double theta = 300.0 * std::pow(r, 0.4) * std::exp(s / cv);
      EXPECT_NEAR(st.theta, theta, 1e-12 * theta);
      EXPECT_NEAR(st.e, cv * theta, 1e-12 * cv * theta);
      EXPECT_NEAR(st.P, 0.4 * rho * cv * theta, 1e-12 * 0.4 * rho * cv * theta);
      EXPECT_NEAR(st.cs2, 1.4 * st.P / rho, 1e-12 * st.cs2);
      EXPECT_NEAR(eos->entropy(rho, st.theta), s, 1e-12 * cv);
    }
  }
  EXPECT_NEAR(m.reference_bulk_modulus(), 1.4 * ref.P, 1e-12 * ref.P);
  EXPECT_THROW(eos->evaluate(0.0, 0.0), std::domain_error);
  EXPECT_THROW(eos->evaluate(-1e-3, 0.0), std::domain_error);
  EXPECT_THROW(eos->evaluate(std::numeric_limits<double>::quiet_NaN(), 0.0), std::domain_error);
}

TEST(EosConsistency, MakeEosRejectsUnphysicalMaterials) {
  Material m = builtin("al6061t6");
  m.c0 = 0.0;
  EXPECT_THROW(make_eos(m), std::invalid_argument);
  Material g = test_gas();
  g.gamma = 1.0;
  EXPECT_THROW(make_eos(g), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The registry

// A sample material of each registered EOS: a registered EOS without one fails the tests below.
std::vector<Material> registry_samples() { return {builtin("al6061t6"), test_gas()}; }

const Material* sample_of(const std::vector<Material>& samples, const std::string& eos) {
  for (const auto& m : samples)
    if (m.eos == eos) return &m;
  return nullptr;
}

TEST(EosRegistry, EveryRegisteredNameConstructs) {
  EXPECT_EQ(eos_names(), (std::vector<std::string>{"mie_gruneisen", "ideal_gas"}));
  const auto samples = registry_samples();
  for (const auto& n : eos_names()) {
    const EosType& t = eos_type(n);
    EXPECT_EQ(t.name, n);
    ASSERT_TRUE(t.make && t.reference_bulk_modulus && t.bulk_modulus_exponent) << n;
    // Parameter names are distinct, and a material's parameter names begin with its EOS's.
    for (std::size_t i = 0; i < t.parameters.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) EXPECT_STRNE(t.parameters[i].name, t.parameters[j].name) << n;
    const Material* m = sample_of(samples, n);
    ASSERT_NE(m, nullptr) << "no sample material for EOS " << n;
    const auto names = material_parameter_names(*m);
    ASSERT_GE(names.size(), t.parameters.size());
    for (std::size_t i = 0; i < t.parameters.size(); ++i) EXPECT_EQ(names[i], t.parameters[i].name) << n;
    EXPECT_NO_THROW(check_eos_parameters(*m, "-material_x_")) << n;
    const auto eos = make_eos(*m);
    ASSERT_TRUE(eos) << n;
    const ThermoState st = eos->evaluate(m->rho0, 0.0);
    EXPECT_TRUE(std::isfinite(st.e) && std::isfinite(st.P) && st.cs2 > 0) << n;
    EXPECT_NEAR(st.theta, m->theta0, 1e-12 * m->theta0) << n;  // s = 0 at (rho0, theta0)
  }
}

TEST(EosRegistry, UnknownNameThrowsListingTheKnownNames) {
  auto expect_lists_names = [](const std::string& what) {
    EXPECT_NE(what.find("nonsense"), std::string::npos) << what;
    for (const auto& n : eos_names()) EXPECT_NE(what.find(n), std::string::npos) << what;
  };
  try {
    eos_type("nonsense");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_lists_names(e.what());
  }
  Material m = builtin("al6061t6");
  m.eos = "nonsense";
  try {
    make_eos(m);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_lists_names(e.what());
  }
  EXPECT_THROW(m.reference_bulk_modulus(), std::invalid_argument);
  EXPECT_THROW(material_with_eos("x", "nonsense"), std::invalid_argument);
  Material al = builtin("al6061t6");
  EXPECT_THROW(set_eos(al, "nonsense"), std::invalid_argument);
}

// Each EOS's K0 and modulus exponent are its own formulas, and K0 is rho0 cs2 at the reference
// state for every EOS (the isentropic modulus the contact stiffness is scaled by).
TEST(EosRegistry, ReferenceBulkModulusIsEachEosOwn) {
  const Material al = builtin("al6061t6");
  EXPECT_EQ(al.reference_bulk_modulus(), al.rho0 * al.c0 * al.c0);  // Mie-Gruneisen: rho0 c0^2
  EXPECT_EQ(al.bulk_modulus_exponent(), 4.0 * al.s1 - 1.0);
  const Material gas = test_gas();
  const double P0 = (gas.gamma - 1.0) * gas.rho0 * gas.cv * gas.theta0;
  EXPECT_NEAR(gas.reference_bulk_modulus(), gas.gamma * P0, 1e-14 * gas.gamma * P0);  // ideal gas: gamma P0
  EXPECT_EQ(gas.bulk_modulus_exponent(), gas.gamma);
  for (const Material& m : registry_samples()) {
    const auto eos = make_eos(m);
    const double K0 = m.reference_bulk_modulus();
    EXPECT_EQ(K0, eos_type(m.eos).reference_bulk_modulus(m)) << m.eos;
    EXPECT_NEAR(m.rho0 * eos->evaluate(m.rho0, 0.0).cs2, K0, 1e-9 * K0) << m.eos;
  }
}

// Parameters: bounds with messages naming the option, defaults of a material defined from
// scratch, a change of EOS keeping the shared parameters, and storage without a member.
TEST(EosRegistry, ParametersBoundsDefaultsAndChangeOfEos) {
  Material al = builtin("al6061t6");
  al.c0 = 0.0;
  try {
    check_eos_parameters(al, "-material_al6061t6_");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "-material_al6061t6_c0 must be > 0 (got 0)");
  }
  Material gas = test_gas();
  gas.gamma = 1.0;
  EXPECT_THROW(check_eos_parameters(gas, "-"), std::invalid_argument);

  const Material fresh = material_with_eos("gas", "ideal_gas");
  EXPECT_EQ(fresh.eos, "ideal_gas");
  EXPECT_EQ(fresh.theta0, 300.0);
  EXPECT_EQ(missing_eos_parameters(fresh), (std::vector<std::string>{"rho0", "cv", "gamma"}));

  Material changed = builtin("al6061t6");
  const Material table = changed;
  set_eos(changed, "ideal_gas");
  EXPECT_EQ(changed.eos, "ideal_gas");
  EXPECT_EQ(changed.rho0, table.rho0);
  EXPECT_EQ(changed.cv, table.cv);
  EXPECT_EQ(changed.theta0, table.theta0);
  EXPECT_EQ(missing_eos_parameters(changed), std::vector<std::string>{"gamma"});
  EXPECT_EQ(changed.G0, 0.0);  // a gas has no shear modulus
  set_material_parameter(changed, "gamma", 1.4);
  EXPECT_TRUE(missing_eos_parameters(changed).empty());
  EXPECT_NO_THROW(make_eos(changed));

  Material m;
  const EosParameter extra{"a_tillotson", "", 2.0, nullptr, EosParameter::Bound::finite, 0.0, nullptr};
  eos_parameter_value(m, extra) = 3.0;
  EXPECT_EQ(m.eos_values.at("a_tillotson"), 3.0);
  EXPECT_EQ(eos_parameter_value(static_cast<const Material&>(m), extra), 3.0);
}

}  // namespace
}  // namespace kessler
