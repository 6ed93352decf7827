// Plasticity, failure and heat (method.md §4-§6): the three yield models against values worked
// out by hand from the tables, the report's flow rule (its invariants, the return to the yield
// surface, no flow below yield), the failure criteria one at a time, damage growth, and the
// energy-to-entropy solve against the Mie-Gruneisen and ideal-gas EOS.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "kessler/element.hpp"
#include "kessler/eos.hpp"
#include "kessler/material.hpp"
#include "kessler/plasticity.hpp"
#include "kessler/units.hpp"

namespace kessler {
namespace {

using Eigen::Matrix3d;
const Matrix3d I3 = Matrix3d::Identity();
constexpr double GPa = units::pressure_from_GPa;  // GPa -> Mbar

YieldState state(double J, double rho, double P, double theta, double eps = 0, double rate = 0) {
  YieldState s;
  s.J = J;
  s.rho = rho;
  s.P = P;
  s.theta = theta;
  s.effective_plastic_strain = eps;
  s.effective_plastic_strain_rate = rate;
  return s;
}

// Relative closeness for hand-computed values (the literals carry 12+ digits).
void expect_rel(double got, double want, double tol, const std::string& what) {
  EXPECT_NEAR(got, want, tol * std::abs(want)) << what;
}

// ---------------------------------------------------------------------------------------------
// Yield models

TEST(YieldModels, FactoryKnowsTheThreeNamesAndRefusesOthers) {
  const Material al = builtin_material("al6061t6");
  for (const auto& n : yield_model_names()) EXPECT_EQ(make_yield_model(n, al)->name(), n);
  EXPECT_EQ(yield_model_names().size(), 3u);
  EXPECT_THROW(make_yield_model("von_mises", al), std::invalid_argument);
  // steel4340 has Johnson-Cook data only: the other two must refuse it, not run with zeros.
  const Material steel = builtin_material("steel4340");
  EXPECT_THROW(make_yield_model("report", steel), std::invalid_argument);
  EXPECT_THROW(make_yield_model("steinberg_guinan", steel), std::invalid_argument);
  EXPECT_NO_THROW(make_yield_model("johnson_cook", steel));
  EXPECT_THROW(make_yield_model("johnson_cook", builtin_material("tantalum")), std::invalid_argument);
}

// The registry: every registered name builds its own model, an unknown name lists the known ones.
TEST(YieldModels, RegistryBuildsEveryNameAndListsThemForAnUnknownOne) {
  EXPECT_EQ(yield_model_names(), (std::vector<std::string>{"report", "steinberg_guinan", "johnson_cook"}));
  const Material cu = builtin_material("cu_ofhc");  // Steinberg-Guinan and Johnson-Cook data
  for (const auto& n : yield_model_names()) {
    EXPECT_STREQ(yield_model_type(n).name, n.c_str());
    const auto Y = yield_model_type(n).make(cu, YieldOptions{});
    ASSERT_TRUE(Y) << n;
    EXPECT_EQ(Y->name(), n);
    YieldState st;
    st.rho = cu.rho0;
    EXPECT_GT(Y->yield_stress(st), 0.0) << n;
  }
  try {
    make_yield_model("von_mises", cu);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("von_mises"), std::string::npos) << m;
    for (const auto& n : yield_model_names()) EXPECT_NE(m.find(n), std::string::npos) << m;
  }
  EXPECT_THROW(yield_model_type(""), std::invalid_argument);
}

TEST(YieldModels, ReportJacobianAndTemperatureFactors) {
  const Material al = builtin_material("al6061t6");  // Y0 0.29 GPa, theta0 300 K, Tm0 1220 K
  const auto Y = make_yield_model("report", al);
  const double rho0 = al.rho0, Y0 = 0.29 * GPa;
  expect_rel(Y->yield_stress(state(1.0, rho0, 0, 300)), Y0, 1e-14, "reference state");
  // J = 0.8: alpha/J = 1.25; theta = 760 K is halfway to melt: 1 - 460/920 = 0.5.
  expect_rel(Y->yield_stress(state(0.8, rho0, 0, 760)), 0.625 * Y0, 1e-14, "J and theta factors");
  // Below theta0 the bracket does not cap: 1 + 200/920.
  expect_rel(Y->yield_stress(state(1.0, rho0, 0, 100)), (1.0 + 200.0 / 920.0) * Y0, 1e-14, "cold");
  EXPECT_EQ(Y->yield_stress(state(1.0, rho0, 0, 1220)), 0.0) << "at melt";
  EXPECT_EQ(Y->yield_stress(state(1.0, rho0, 0, 2000)), 0.0) << "above melt: bracket, not negative";
  EXPECT_EQ(Y->yield_stress(state(-0.5, rho0, 0, 300)), 0.0) << "inverted element";
  EXPECT_EQ(Y->yield_stress(state(0.0, rho0, 0, 300)), 0.0) << "degenerate element";
  // Pressure, density, strain and rate do not enter the report's model.
  expect_rel(Y->yield_stress(state(1.0, 2 * rho0, 0.3, 300, 2.0, 5.0)), Y0, 1e-14, "no other inputs");

  YieldOptions o;
  o.report_alpha = 2.0;
  o.report_beta = 0.5;
  const auto Y2 = make_yield_model("report", al, o);
  // 2 * (1 - 0.5 * 0.5) = 1.5.
  expect_rel(Y2->yield_stress(state(1.0, rho0, 0, 760)), 1.5 * Y0, 1e-14, "alpha, beta options");
}

TEST(YieldModels, SteinbergGuinanHardeningCapPressureTemperatureAndMelt) {
  const Material al = builtin_material("al6061t6");
  const auto Y = make_yield_model("steinberg_guinan", al);
  const double rho0 = al.rho0;
  expect_rel(Y->yield_stress(state(1, rho0, 0, 300)), 0.29 * GPa, 1e-14, "reference state");
  // 0.29 GPa (1 + 125 * 0.01)^0.1 = 0.31449681364733256 GPa.
  expect_rel(Y->yield_stress(state(1, rho0, 0, 300, 0.01)), 0.31449681364733256 * GPa, 1e-13,
             "hardening");
  // eps_i shifts the strain.
  Material worked = al;
  set_material_parameter(worked, "eps_i", 0.01);
  expect_rel(make_yield_model("steinberg_guinan", worked)->yield_stress(state(1, rho0, 0, 300)),
             0.31449681364733256 * GPa, 1e-13, "eps_i");
  // eta = 1.2, P = 0.2 Mbar, T = 1000 K, eps = 0.05: hardening 0.29 (7.25)^0.1 GPa,
  // G/G0 = 1 + 6.52 * 0.2 / 1.2^(1/3) - 6.16e-4 * 700 = 1.7959109816608612.
  expect_rel(Y->yield_stress(state(1, 1.2 * rho0, 0.2, 1000, 0.05)), 0.00634916487021465, 1e-12,
             "pressure and temperature scaling");

  // Copper reaches the cap: 0.12 (1 + 36 * 2)^0.45 = 0.83 GPa > Ymax = 0.64 GPa. Then
  // eta = 1.1, P = 0.1 Mbar, T = 500 K: G/G0 = 1 + 2.83 * 0.1 / 1.1^(1/3) - 3.77e-4 * 200.
  const Material cu = builtin_material("cu_ofhc");
  const auto Ycu = make_yield_model("steinberg_guinan", cu);
  expect_rel(Ycu->yield_stress(state(1, cu.rho0, 0, 300, 2.0)), 0.64 * GPa, 1e-14, "cap at Ymax");
  expect_rel(Ycu->yield_stress(state(1, cu.rho0, 0, 300, 20.0)), 0.64 * GPa, 1e-14, "cap at Ymax");
  expect_rel(Ycu->yield_stress(state(1, 1.1 * cu.rho0, 0.1, 500, 2.0)), 0.007672002519301534, 1e-12,
             "cap times G/G0");
  // Below the cap the hardening law holds: 0.12 (1 + 36 * 0.5)^0.45 GPa.
  expect_rel(Ycu->yield_stress(state(1, cu.rho0, 0, 300, 0.5)), 0.12 * GPa * std::pow(19.0, 0.45),
             1e-14, "below cap");

  // Melt: Tm(rho0) = Tm0 = 1220 K; Tm(1.2 rho0) = 1220 e^0.5 1.2^0.27333 = 2114.218874075676 K.
  const auto& sg = dynamic_cast<const SteinbergGuinanYield&>(*Y);
  expect_rel(sg.melt_temperature(rho0), 1220.0, 1e-14, "Tm0");
  expect_rel(sg.melt_temperature(1.2 * rho0), 2114.218874075676, 1e-12, "Tm compressed");
  expect_rel(sg.melt_temperature(0.9 * rho0), 849.3524736354034, 1e-12, "Tm expanded");
  EXPECT_GT(Y->yield_stress(state(1, rho0, 0, 1219)), 0.0);
  EXPECT_EQ(Y->yield_stress(state(1, rho0, 0, 1220)), 0.0) << "at melt";
  // (P = 0.2 Mbar keeps G/G0 = 1 + 1.2249 - 1.109 > 0 at 2100 K, so the zero at 2115 K is melt.)
  EXPECT_GT(Y->yield_stress(state(1, 1.2 * rho0, 0.2, 2100)), 0.0) << "compression raises Tm";
  EXPECT_EQ(Y->yield_stress(state(1, 1.2 * rho0, 0.2, 2115)), 0.0);
  EXPECT_EQ(Y->yield_stress(state(1, 0.9 * rho0, 0, 850)), 0.0) << "expansion lowers Tm";
  // Deep tension drives G/G0 negative: the bracket gives 0, not a negative yield stress.
  EXPECT_LT(sg.shear_modulus_ratio(0.9 * rho0, -0.2, 300), 0.0);
  EXPECT_EQ(Y->yield_stress(state(1, 0.9 * rho0, -0.2, 300)), 0.0);
  EXPECT_THROW(Y->yield_stress(state(1, 0.0, 0, 300)), std::domain_error);
}

TEST(YieldModels, JohnsonCookStrainRateAndTemperatureFactors) {
  const Material al = builtin_material("al6061t6");  // A 0.324, B 0.114 GPa, n 0.42, C 0.002, m 1.34
  ASSERT_DOUBLE_EQ(al.jc_epsdot0, 1e-6);              // 1/s in 1/us
  const auto Y = make_yield_model("johnson_cook", al);
  const double rho0 = al.rho0;
  expect_rel(Y->yield_stress(state(1, rho0, 0, 298)), 0.324 * GPa, 1e-14, "A");
  expect_rel(Y->yield_stress(state(1, rho0, 0, 200)), 0.324 * GPa, 1e-14, "T* clipped at 0");
  // Rates at or below epsdot0 are quasi-static (no negative log).
  expect_rel(Y->yield_stress(state(1, rho0, 0, 298, 0, 1e-9)), 0.324 * GPa, 1e-14, "slow rate");
  // eps 0.5, 1e4/s = 1e-2/us, T = 611.5 K (T* = 0.5):
  // (0.324 + 0.114 0.5^0.42)(1 + 0.002 ln 1e4)(1 - 0.5^1.34) GPa.
  expect_rel(Y->yield_stress(state(1, rho0, 0, 611.5, 0.5, 1e-2)), 0.002521216737519132, 1e-12, "all");
  // Each factor separately.
  expect_rel(Y->yield_stress(state(1, rho0, 0, 298, 0.5)), 0.4092064071721915 * GPa, 1e-13, "strain");
  expect_rel(Y->yield_stress(state(1, rho0, 0, 298, 0, 1e-2)), 0.324 * GPa * 1.0184206807439524,
             1e-13, "rate");
  expect_rel(Y->yield_stress(state(1, rho0, 0, 611.5)), 0.324 * GPa * 0.6049793440683114, 1e-13,
             "temperature");
  EXPECT_EQ(Y->yield_stress(state(1, rho0, 0, 925)), 0.0) << "at Tmelt";
  EXPECT_EQ(Y->yield_stress(state(1, rho0, 0, 3000, 1.0, 1.0)), 0.0) << "T* clipped at 1";
}

// ---------------------------------------------------------------------------------------------
// Flow rule

Matrix3d random_symmetric(std::mt19937& gen, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix3d a;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a(i, j) = u(gen);
  return scale * 0.5 * (a + a.transpose());
}

Matrix3d deviator(const Matrix3d& a) { return a - a.trace() / 3.0 * I3; }

// Ebar = 1/2 (J^(-2/3) F^T F - I), as element_response computes it.
Matrix3d isochoric_strain(const Matrix3d& F) {
  return 0.5 * (std::pow(F.determinant(), -2.0 / 3.0) * F.transpose() * F - I3);
}

constexpr double mu_al = 0.276;  // Mbar
constexpr double Y_al = 0.0029;  // Mbar

TEST(FlowRule, NoFlowAtOrBelowYield) {
  std::mt19937 gen(11);
  for (int k = 0; k < 20; ++k) {
    const Matrix3d S = random_symmetric(gen, 0.01);
    const Matrix3d Ep = random_symmetric(gen, 0.05);
    const double tau = effective_shear_stress(S);
    for (double Y : {tau, 1.5 * tau}) {
      const PlasticFlowIncrement inc = plastic_flow_increment(S, Ep, mu_al, 0.2, Y);
      EXPECT_FALSE(inc.yielded);
      EXPECT_EQ(inc.plastic_strain_increment, Matrix3d::Zero());
      EXPECT_EQ(inc.effective_plastic_strain_increment, 0.0);
      EXPECT_DOUBLE_EQ(inc.tau, tau);
    }
  }
  // A fully damaged element carries no stress and does not flow even with Y = 0.
  EXPECT_FALSE(plastic_flow_increment(Matrix3d::Zero(), Matrix3d::Zero(), mu_al, 1.0, 0.0).yielded);
  // A spherical S has no deviatoric direction (W = 0): guarded, no NaN.
  const PlasticFlowIncrement sph = plastic_flow_increment(0.01 * I3, Matrix3d::Zero(), mu_al, 0.0, 0.0);
  EXPECT_FALSE(sph.yielded);
  EXPECT_TRUE(sph.plastic_strain_increment.allFinite());
}

TEST(FlowRule, EffectivePlasticStrainIncrementMatchesDefinitionAndOvershoot) {
  std::mt19937 gen(5);
  for (int k = 0; k < 50; ++k) {
    const Matrix3d S = random_symmetric(gen, 0.01);
    const Matrix3d Ep = random_symmetric(gen, 0.1);
    const double d = 0.3, tau = effective_shear_stress(S), Y = 0.6 * tau;
    const PlasticFlowIncrement inc = plastic_flow_increment(S, Ep, mu_al, d, Y);
    ASSERT_TRUE(inc.yielded);
    EXPECT_DOUBLE_EQ(inc.tau, std::sqrt(0.5 * (S.array() * S.array()).sum()));
    const Matrix3d& dEp = inc.plastic_strain_increment;
    EXPECT_NEAR(inc.effective_plastic_strain_increment, std::sqrt(0.5 * (dEp.array() * dEp.array()).sum()),
                1e-15 * inc.effective_plastic_strain_increment);
    // dlambda normalises W: d eps_p = <tau - Y> / (2 mu (1 - d)) whatever Ep.
    EXPECT_NEAR(inc.effective_plastic_strain_increment, (tau - Y) / (2 * mu_al * (1 - d)),
                1e-13 * inc.effective_plastic_strain_increment);
    EXPECT_LT((dEp - dEp.transpose()).norm(), 1e-15 * dEp.norm()) << "symmetric";
  }
}

TEST(FlowRule, IncrementKeepsDetCpToFirstOrderAndDoesNonNegativeWork) {
  std::mt19937 gen(7);
  for (int k = 0; k < 50; ++k) {
    const Matrix3d S = random_symmetric(gen, 0.01);
    const Matrix3d Ep = random_symmetric(gen, 0.1);
    const double tau = effective_shear_stress(S);
    const Matrix3d Cp = I3 + 2 * Ep;
    const PlasticFlowIncrement inc = plastic_flow_increment(S, Ep, mu_al, 0.0, 0.5 * tau);
    const Matrix3d& dEp = inc.plastic_strain_increment;
    // W = Cp A' + A' Cp with tr A' = 0 gives tr(Cp^-1 W) = 2 tr A' = 0: det Cp is stationary.
    EXPECT_LT(std::abs((Cp.inverse() * dEp).trace()), 1e-13 * dEp.norm());
    // With Ep != 0 the increment is not deviatoric in general: the invariant is Cp^-1 : dEp.
    // S:W = A':A' >= 0.
    EXPECT_GT((S.array() * dEp.array()).sum(), 0.0);
    // det(Cp + 2 dEp) / det Cp - 1 shrinks quadratically with the increment.
    auto det_change = [&](double Y) {
      const Matrix3d dE = plastic_flow_increment(S, Ep, mu_al, 0.0, Y).plastic_strain_increment;
      return std::abs((Cp + 2 * dE).determinant() / Cp.determinant() - 1.0);
    };
    const double c1 = det_change(tau * (1 - 1e-2)), c2 = det_change(tau * (1 - 5e-3));
    EXPECT_NEAR(c1 / c2, 4.0, 0.05) << "second order in dEp";
  }
}

TEST(FlowRule, ZeroPlasticStrainGivesDeviatoricRadialReturn) {
  std::mt19937 gen(13);
  for (int k = 0; k < 20; ++k) {
    const Matrix3d S = random_symmetric(gen, 0.01);  // not deviatoric: W = 4 S' removes the trace
    const double d = 0.25, tau = effective_shear_stress(S), Y = 0.7 * tau;
    const PlasticFlowIncrement inc = plastic_flow_increment(S, Matrix3d::Zero(), mu_al, d, Y);
    const Matrix3d Sd = deviator(S);
    const double tau_d = effective_shear_stress(Sd);
    const Matrix3d expect = (tau - Y) / (2 * mu_al * (1 - d)) * Sd / tau_d;
    EXPECT_LT((inc.plastic_strain_increment - expect).norm(), 1e-14 * expect.norm());
    EXPECT_LT(std::abs(inc.plastic_strain_increment.trace()), 4e-15 * expect.norm());
    // For a deviatoric S the return is exact: S - 2 mu (1 - d) dEp has tau = Y.
    const PlasticFlowIncrement incd = plastic_flow_increment(Sd, Matrix3d::Zero(), mu_al, d, 0.7 * tau_d);
    const Matrix3d S_new = Sd - 2 * mu_al * (1 - d) * incd.plastic_strain_increment;
    EXPECT_NEAR(effective_shear_stress(S_new), 0.7 * tau_d, 1e-14 * tau_d);
  }
}

// Isochoric uniaxial stretch F = diag(l, l^-1/2, l^-1/2), which keeps Ebar, S and Ep coaxial.
Matrix3d uniaxial(double l) { return Eigen::Vector3d(l, 1 / std::sqrt(l), 1 / std::sqrt(l)).asDiagonal(); }

TEST(FlowRule, UniaxialReturnLandsOnTheYieldSurfaceToFirstOrder) {
  const double d = 0.1, G = 2 * mu_al * (1 - d);
  // First yield (Ep = 0): S has a small trace (tr Ebar > 0 at finite strain), so tau_new = Y
  // up to a term ~ tau_vol^2 / tau: far below the overshoot.
  for (double overshoot : {0.5, 0.1, 0.01}) {
    // tau = sqrt(3) mu (1 - d) e for a small uniaxial Ebar = e diag(1, -1/2, -1/2): pick e.
    const double tau_target = Y_al * (1 + overshoot);
    const double l = 1 + tau_target / (std::sqrt(3.0) * mu_al * (1 - d));
    const Matrix3d Ebar = isochoric_strain(uniaxial(l));
    const Matrix3d S = G * Ebar;
    const PlasticFlowIncrement inc = plastic_flow_increment(S, Matrix3d::Zero(), mu_al, d, Y_al);
    ASSERT_TRUE(inc.yielded);
    const double tau_new = effective_shear_stress(G * (Ebar - inc.plastic_strain_increment));
    EXPECT_LT(std::abs(tau_new - Y_al), 1e-4 * (inc.tau - Y_al)) << "overshoot " << overshoot;
  }
  // With accumulated plastic strain Ep (coaxial, ~3 %) the return is first-order accurate:
  // |tau_new - Y| = O(|Ep| (tau - Y)) + O((tau - Y)^2 / mu).
  const double e_p = 0.03;
  const Matrix3d Ep = e_p * Eigen::Vector3d(1, -0.5, -0.5).asDiagonal();
  for (double overshoot : {0.2, 0.05, 0.01}) {
    const double e_el = Y_al * (1 + overshoot) / (std::sqrt(3.0) * mu_al * (1 - d));
    const Matrix3d Ebar = isochoric_strain(uniaxial(1 + e_p + e_el));
    const Matrix3d S = G * (Ebar - Ep);
    const PlasticFlowIncrement inc = plastic_flow_increment(S, Ep, mu_al, d, Y_al);
    ASSERT_TRUE(inc.yielded);
    const double tau_new = effective_shear_stress(G * (Ebar - Ep - inc.plastic_strain_increment));
    const double err = std::abs(tau_new - Y_al) / (inc.tau - Y_al);
    EXPECT_LT(err, 3 * e_p) << "overshoot " << overshoot << " relative error " << err;
    // ... and it is a real correction: without it the stress would stay at tau.
    EXPECT_LT(std::abs(tau_new - Y_al), 0.2 * (inc.tau - Y_al));
  }
}

TEST(FlowRule, MonotonicUniaxialLoadingStaysOnTheYieldSurface) {
  // 400 stretch increments to 6 % strain, one flow increment per step: after each return tau
  // is at Y (within the first-order error), eps_p grows, and det Cp stays 1.
  const double d = 0.0, G = 2 * mu_al;
  Matrix3d Ep = Matrix3d::Zero();
  double eps_p = 0, max_err = 0;
  const int steps = 400;
  for (int k = 1; k <= steps; ++k) {
    const Matrix3d Ebar = isochoric_strain(uniaxial(1 + 0.06 * k / steps));
    const PlasticFlowIncrement inc = plastic_flow_increment(G * (Ebar - Ep), Ep, mu_al, d, Y_al);
    Ep += inc.plastic_strain_increment;
    eps_p += inc.effective_plastic_strain_increment;
    const double tau = effective_shear_stress(G * (Ebar - Ep));
    if (inc.yielded) max_err = std::max(max_err, std::abs(tau - Y_al) / Y_al);
    EXPECT_LE(tau, Y_al * (1 + 1e-3)) << "step " << k;
  }
  EXPECT_LT(max_err, 1e-3);
  EXPECT_NEAR((I3 + 2 * Ep).determinant(), 1.0, 1e-4);
  // Elastic strain at yield ~ Y/(sqrt(3) mu) = 0.6 %: most of the 6 % is plastic. In the
  // report's measure d eps_p = sqrt(1/2 dEp:dEp), a uniaxial e gives sqrt(3)/2 e.
  EXPECT_GT(eps_p, 0.8 * std::sqrt(3.0) / 2 * 0.05);
  EXPECT_LT(eps_p, std::sqrt(3.0) / 2 * 0.06);
}

// ---------------------------------------------------------------------------------------------
// Failure and damage

FailureState intact() { return FailureState{}; }

TEST(Failure, DefaultParametersForAluminiumAndOthers) {
  const FailureParameters al = default_failure_parameters(builtin_material("al6061t6"));
  EXPECT_NEAR(al.spall_pressure, 1.2 * GPa, 1e-14);
  EXPECT_DOUBLE_EQ(al.failure_shear_stress, 0.68 * GPa);
  EXPECT_DOUBLE_EQ(al.max_deviatoric_eigenvalue, al.failure_shear_stress);
  EXPECT_EQ(al.failure_plastic_strain, 3.0);
  EXPECT_EQ(al.omega, 0.1);
  const FailureParameters rep = report_aluminium_failure_parameters();
  EXPECT_EQ(rep.spall_pressure, 0.012);
  EXPECT_DOUBLE_EQ(rep.failure_shear_stress, 0.0068);
  EXPECT_EQ(rep.failure_plastic_strain, 3.0);
  EXPECT_EQ(rep.omega, 0.1);
  EXPECT_NO_THROW(check_failure_parameters(rep));

  // Spall scales with K0: copper rho0 c0^2 = 138.6 GPa -> 2.24 GPa.
  EXPECT_NEAR(default_failure_parameters(builtin_material("cu_ofhc")).spall_pressure / GPa,
              1.2 * 8.93 * 3.94 * 3.94 / (2.703 * 5.24 * 5.24), 1e-12);
  // Johnson-Cook-only steel: A + B = 1.302 GPa.
  EXPECT_DOUBLE_EQ(default_failure_parameters(builtin_material("steel4340")).failure_shear_stress,
                   1.302 * GPa);
  // No strength data at all: the stress criteria are off.
  const FailureParameters gas = default_failure_parameters(make_ideal_gas("air", 1.4, 718, 1.2e-3));
  EXPECT_EQ(gas.failure_shear_stress, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(fails(gas, [] { FailureState s; s.deviatoric_stress = 1e3 * I3; return s; }()));

  // A default-constructed struct never fails by stress.
  FailureState big;
  big.P = -1e3;
  big.deviatoric_stress = Eigen::Vector3d(2e3, -1e3, -1e3).asDiagonal();
  EXPECT_EQ(failure_modes(FailureParameters{}, big), failure_none);
}

// The table of criteria: the order and names that history.csv and checkpoints keep, the bit of
// each, and options that name distinct thresholds.
TEST(Failure, CriteriaTableKeepsOrderNamesAndBits) {
  static_assert(failure_mode_count == 5, "history.csv and checkpoints have five criteria");
  const char* names[] = {"spall", "shear", "eigenvalue", "strain", "inversion"};
  const unsigned bits[] = {failure_spall, failure_shear, failure_deviatoric_eigenvalue, failure_plastic_strain,
                           failure_inversion};
  for (int k = 0; k < failure_mode_count; ++k) {
    EXPECT_STREQ(failure_mode_name(k), names[k]);
    EXPECT_STREQ(failure_criteria[k].name, names[k]);
    EXPECT_EQ(bits[k], 1u << k);
    for (int j = 0; j < k; ++j) {
      EXPECT_NE(failure_criteria[j].threshold, failure_criteria[k].threshold) << names[j] << " " << names[k];
      if (failure_criteria[j].option && failure_criteria[k].option)
        EXPECT_STRNE(failure_criteria[j].option, failure_criteria[k].option);
    }
  }
  EXPECT_STREQ(failure_mode_name(failure_mode_count), "unknown");
  EXPECT_STREQ(failure_mode_name(-1), "unknown");
  // Each criterion's own threshold switches it: off (its threshold at the no-failure end) the
  // state that fails it fails nothing else.
  FailureParameters off;
  off.failure_plastic_strain = FailureParameters::off;
  off.failure_jacobian = -FailureParameters::off;
  FailureState st;
  st.P = -1.0;
  st.deviatoric_stress = Eigen::Vector3d(2.0, -1.0, -1.0).asDiagonal();
  st.effective_plastic_strain = 10.0;
  st.J = -1.0;
  EXPECT_EQ(failure_modes(off, st), failure_none);
  for (int k = 0; k < failure_mode_count; ++k) {
    FailureParameters p = off;
    p.*(failure_criteria[k].threshold) = 0.0;
    EXPECT_EQ(failure_modes(p, st), 1u << k) << names[k];
  }
}

TEST(Failure, EachCriterionTriggersOnItsOwn) {
  const FailureParameters p = report_aluminium_failure_parameters();
  const double tf = p.failure_shear_stress;
  EXPECT_EQ(failure_modes(p, intact()), failure_none);

  FailureState spall = intact();
  spall.P = -1.01 * p.spall_pressure;
  EXPECT_EQ(failure_modes(p, spall), failure_spall);
  spall.P = -p.spall_pressure;  // strict
  EXPECT_EQ(failure_modes(p, spall), failure_none);
  spall.P = +1.0;  // compression never spalls
  EXPECT_EQ(failure_modes(p, spall), failure_none);

  // Rotate the deviators so the eigenvalue solver sees a full matrix.
  const Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  auto rotated = [&](const Eigen::Vector3d& eig) { return Matrix3d(R * eig.asDiagonal() * R.transpose()); };
  // Uniaxial-compression deviator diag(-2, 1, 1) s: tau = sqrt(3) s, s1 = s = tau/sqrt(3).
  FailureState shear = intact();
  const double s_c = 1.01 * tf / std::sqrt(3.0);
  shear.deviatoric_stress = rotated(Eigen::Vector3d(-2 * s_c, s_c, s_c));
  EXPECT_EQ(failure_modes(p, shear), failure_shear);
  // Uniaxial-tension deviator diag(2, -1, -1) s: s1 = 2 s = (2/sqrt(3)) tau. tau = 0.95 tau_f
  // gives s1 = 1.097 tau_f: the eigenvalue criterion alone.
  FailureState eig = intact();
  const double s_t = 0.95 * tf / std::sqrt(3.0);
  eig.deviatoric_stress = rotated(Eigen::Vector3d(2 * s_t, -s_t, -s_t));
  EXPECT_EQ(failure_modes(p, eig), failure_deviatoric_eigenvalue);
  // ... and at tau = 0.85 tau_f (< sqrt(3)/2 tau_f) neither.
  const double s_t2 = 0.85 * tf / std::sqrt(3.0);
  eig.deviatoric_stress = rotated(Eigen::Vector3d(2 * s_t2, -s_t2, -s_t2));
  EXPECT_EQ(failure_modes(p, eig), failure_none);
  // Pure shear: s1 = tau, the two criteria coincide.
  FailureState both = intact();
  both.deviatoric_stress = rotated(Eigen::Vector3d(1.01 * tf, 0, -1.01 * tf));
  EXPECT_EQ(failure_modes(p, both), failure_shear | failure_deviatoric_eigenvalue);

  FailureState strain = intact();
  strain.effective_plastic_strain = 3.01;
  EXPECT_EQ(failure_modes(p, strain), failure_plastic_strain);
  strain.effective_plastic_strain = 3.0;
  EXPECT_EQ(failure_modes(p, strain), failure_none);

  FailureState inverted = intact();
  inverted.J = -0.1;
  EXPECT_EQ(failure_modes(p, inverted), failure_inversion);
  EXPECT_TRUE(fails(p, inverted));
  inverted.J = 0.05;
  EXPECT_FALSE(fails(p, inverted));
}

TEST(Failure, ParameterChecks) {
  FailureParameters p = report_aluminium_failure_parameters();
  p.omega = 0;
  EXPECT_THROW(check_failure_parameters(p), std::invalid_argument);
  p.omega = 1.5;
  EXPECT_THROW(check_failure_parameters(p), std::invalid_argument);
  p = report_aluminium_failure_parameters();
  p.spall_pressure = -1;
  EXPECT_THROW(check_failure_parameters(p), std::invalid_argument);
  p = report_aluminium_failure_parameters();
  p.failure_shear_stress = std::nan("");
  EXPECT_THROW(check_failure_parameters(p), std::invalid_argument);
  p = report_aluminium_failure_parameters();
  p.failure_jacobian = 1.0;
  EXPECT_THROW(check_failure_parameters(p), std::invalid_argument);
  p.failure_jacobian = -std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(check_failure_parameters(p));
}

TEST(Damage, ReachesOneAfterCeilOneOverOmegaSteps) {
  for (double omega : {0.1, 0.25, 0.3, 1.0 / 3.0, 0.07, 0.5, 1.0}) {
    const int expected = static_cast<int>(std::ceil(1.0 / omega - 1e-9));
    double d = 0, D = 0;
    int steps = 0;
    while (!eroded(d, D) && steps < 1000) {
      advance_damage(d, D, omega);
      ++steps;
      if (!eroded(d, D)) {
        EXPECT_NEAR(d, steps * omega, 1e-14) << "omega " << omega;
        EXPECT_EQ(d, D);
        EXPECT_LT(d, 1.0);
      }
    }
    EXPECT_EQ(steps, expected) << "omega " << omega;
    EXPECT_EQ(d, 1.0);
    EXPECT_EQ(D, 1.0);
    advance_damage(d, D, omega);  // stays at 1
    EXPECT_EQ(d, 1.0);
    EXPECT_EQ(D, 1.0);
  }
  // omega = 0.1: exactly ten steps although ten additions of 0.1 make 0.9999999999999999.
  double d = 0, D = 0;
  for (int k = 0; k < 9; ++k) advance_damage(d, D, 0.1);
  EXPECT_FALSE(eroded(d, D));
  advance_damage(d, D, 0.1);
  EXPECT_TRUE(eroded(d, D));
}

// ---------------------------------------------------------------------------------------------
// Energy into entropy

constexpr double MJ_per_kg = 1e6 * units::specific_energy_from_SI;

TEST(EntropyForEnergy, MieGruneisenReproducesTheEnergy) {
  const Material al = builtin_material("al6061t6");
  const auto eos = make_eos(al);
  for (double r : {0.9, 1.0, 1.2, 1.5}) {
    const double rho = r * al.rho0;
    for (double T : {300.0, 1000.0, 5000.0}) {
      const double s0 = eos->entropy(rho, T);
      const ThermoState st0 = eos->evaluate(rho, s0);
      for (double add : {1e-6, 1e-3, 1.0, 100.0}) {
        const double added = add * MJ_per_kg;
        const double s = entropy_for_energy(*eos, rho, s0, added);
        const ThermoState st = eos->evaluate(rho, s);
        const double target = st0.e + added;
        EXPECT_LE(std::abs(st.e - target), 1e-12 * std::abs(target))
            << "rho/rho0 " << r << " T " << T << " added " << add << " MJ/kg";
        // The increment itself, to the round-off of u (~eps |u|, which dominates for 1 J/kg).
        EXPECT_LE(std::abs((st.e - st0.e) - added), 1e-12 * added + 16 * 2.2e-16 * std::abs(st0.e) +
                                                        16 * 2.2e-16 * st.cv * st.theta)
            << "rho/rho0 " << r << " T " << T << " added " << add << " MJ/kg";
        EXPECT_GT(s, s0);
        // With constant cv, theta is affine in u at fixed rho: ds = cv ln(1 + added/(cv theta0)),
        // to the round-off of u carried into s (~eps |u| / theta).
        const double ds = al.cv * std::log1p(added / (al.cv * st0.theta));
        EXPECT_NEAR(s - s0, ds, 1e-12 * ds + 16 * 2.2e-16 * (std::abs(st0.e) + st.cv * st.theta) / st0.theta)
            << "rho/rho0 " << r << " T " << T << " added " << add << " MJ/kg";
      }
    }
  }
}

TEST(EntropyForEnergy, ExactInverseOfTheEnergyForIdealGasAndMieGruneisen) {
  const Material gas = make_ideal_gas("air", 1.4, 718.0, 1.2e-3);
  const Material al = builtin_material("al6061t6");
  for (const Material* m : {&gas, &al}) {
    const auto eos = make_eos(*m);
    const double rho = 1.1 * m->rho0;
    const double s1 = eos->entropy(rho, 400.0);
    for (double ds_over_cv : {1e-9, 1e-3, 0.5, 3.0, 20.0}) {
      const double s2 = s1 + ds_over_cv * m->cv;
      const double added = eos->evaluate(rho, s2).e - eos->evaluate(rho, s1).e;
      const double s = entropy_for_energy(*eos, rho, s1, added);
      // The energy difference carries round-off ~eps u(s2); in s that is ~eps cv u/(cv theta).
      EXPECT_NEAR(s, s2, 1e-13 * m->cv + 1e-15 * std::abs(s2)) << m->name << " ds/cv " << ds_over_cv;
    }
    // Ideal gas: s = s_old + cv ln(1 + added/u_old) in closed form.
    if (m == &gas) {
      const double u1 = eos->evaluate(rho, s1).e;
      const double added = 3.7 * u1;
      EXPECT_NEAR(entropy_for_energy(*eos, rho, s1, added), s1 + m->cv * std::log1p(added / u1),
                  1e-14 * m->cv);
    }
  }
}

TEST(EntropyForEnergy, ZeroNegativeAndOutOfRange) {
  const Material al = builtin_material("al6061t6");
  const auto eos = make_eos(al);
  const double s0 = eos->entropy(al.rho0, 500);
  EXPECT_EQ(entropy_for_energy(*eos, al.rho0, s0, 0.0), s0);
  EXPECT_THROW(entropy_for_energy(*eos, al.rho0, s0, -1e-12), std::invalid_argument);
  EXPECT_THROW(entropy_for_energy(*eos, al.rho0, s0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(entropy_for_energy(*eos, 100 * al.rho0, s0, 1e-3), std::domain_error);
}

// An EOS whose energy is not affine in exp(s/cv): u = s + s^3 (theta = 1 + 3 s^2), so the first
// step is not exact and the bracket and the Newton iteration have to do the work.
class CubicEos final : public Eos {
 public:
  ThermoState evaluate(double, double s) const override {
    ThermoState st;
    st.e = s + s * s * s;
    st.theta = 1 + 3 * s * s;
    st.cv = 0.05;
    st.P = 0;
    st.cs2 = 1;
    return st;
  }
  double entropy(double, double theta) const override { return std::sqrt((theta - 1) / 3); }
  double min_density() const override { return 0; }
  double max_density() const override { return 1e300; }
};

TEST(EntropyForEnergy, ConvergesForAnEnergyNotExponentialInEntropy) {
  const CubicEos eos;
  for (double s0 : {-2.0, -0.3, 0.0, 0.7}) {
    for (double added : {1e-10, 1e-3, 0.5, 10.0, 1e4, 1e8}) {
      const double s = entropy_for_energy(eos, 1.0, s0, added);
      const double target = s0 + s0 * s0 * s0 + added;
      EXPECT_LE(std::abs(s + s * s * s - target), 1e-13 * std::max(std::abs(target), added) + 1e-15)
          << "s0 " << s0 << " added " << added;
    }
  }
}

// spatial_shear_stress is the effective shear stress of the Cauchy stress of the element's
// deviatoric energy, sigma = (1/J) dW/dF F^T / V0, from finite differences of the energy of a
// homogeneously deformed element with plastic strain; a rigid rotation leaves it tau(dev S).
TEST(Plasticity, SpatialShearStressIsTheCauchyStress) {
  const auto X = kessler::cube_element_positions(Eigen::Vector3d::Zero(), 1.0);
  const kessler::ElementReference ref = kessler::make_element_reference(X);
  std::array<double, 9> stretch, mass;
  stretch.fill(1.0);
  mass.fill(1.0);
  kessler::ElementInternal internal;
  internal.plastic_strain << 0.05, 0.02, -0.01, 0.02, -0.08, 0.03, -0.01, 0.03, 0.03;
  const double mu = 10.0;
  auto respond = [&](const Matrix3d& F) {
    std::array<Eigen::Vector3d, 9> x;
    for (int a = 0; a < 9; ++a) x[a] = F * X[a];
    return kessler::element_response(ref, x, stretch, mass, internal, mu, 0.0);
  };
  const Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (const Matrix3d& F : {Matrix3d(Eigen::Vector3d(1.6, 1.5, 0.4).asDiagonal()),
                            Matrix3d(R * (Matrix3d() << 1.3, 0.4, 0.1, -0.2, 0.9, 0.3, 0.05, 0.2, 0.7).finished())}) {
    Matrix3d P;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        Matrix3d Fp = F, Fm = F;
        Fp(i, j) += h;
        Fm(i, j) -= h;
        P(i, j) = (respond(Fp).deviatoric_energy - respond(Fm).deviatoric_energy) / (2 * h);
      }
    Matrix3d sigma = P * F.transpose() / F.determinant();  // V0 = 1
    EXPECT_NEAR(sigma.trace(), 0.0, 1e-6 * sigma.norm());   // the isochoric energy has no pressure
    const double expected = std::sqrt(0.5 * sigma.squaredNorm());
    const Matrix3d S = respond(F).deviatoric_stress;
    EXPECT_NEAR(kessler::spatial_shear_stress(S, F), expected, 1e-6 * expected);
    // A large strain: the material measure differs from the Cauchy one by far more than that.
    EXPECT_GT(std::abs(kessler::effective_shear_stress(S) / expected - 1), 0.05);
    // Under a rigid rotation: tau of the deviatoric part of S (S = 2 mu Ee has a trace at finite strain).
    const Matrix3d Sd = S - S.trace() / 3.0 * I3;
    EXPECT_NEAR(kessler::spatial_shear_stress(S, R), kessler::effective_shear_stress(Sd), 1e-12 * S.norm());
  }
}

}  // namespace
}  // namespace kessler
