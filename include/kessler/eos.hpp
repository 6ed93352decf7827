// Equations of state in (rho, s) form (method.md section 8): the interface every EOS implements,
// and the registry that chooses one by name (-material_NAME_eos). Pointwise, PETSc-free.
// Internal units (units.hpp).
//
// An EOS is one file, src/physics/eos_NAME.cpp, that defines its Eos class and its EosType (its
// parameters with units and bounds, its reference bulk modulus and modulus exponent, and its
// construction), plus one entry in the list of src/physics/eos.cpp. Material holds the values;
// everything that depends on which EOS a material has goes through its EosType.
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

// One parameter of an EOS: option -material_NAME_<name>, column of the built-in table.
struct EosParameter {
  enum class Bound { finite, nonnegative, positive, above_one };
  const char* name;
  const char* unit;          // interface unit ("" for a plain number)
  double factor;             // internal value = interface value * factor
  double Material::*member;  // where Material keeps it; nullptr: Material::eos_values[name]
  Bound bound;               // what an override must satisfy
  double default_value;      // interface units, for a material defined from scratch; NaN: required
  const char* inert;         // non-null: the parameter is data only, and this says why (a warning)
};

// An equation of state as the registry knows it.
struct EosType {
  std::string name;         // -material_NAME_eos value, Material::eos
  std::string description;  // for -help and messages
  // Its parameters, in the order they are listed (rho0, cv and theta0 of most EOS included).
  std::vector<EosParameter> parameters;
  // A solid: the material may have a shear modulus G0 and strength elements.
  bool solid;
  // Builds the EOS of the material (validating the parameters: std::invalid_argument).
  std::unique_ptr<Eos> (*make)(const Material&);
  // Reference bulk modulus K0 (Mbar), the isentropic modulus at (rho0, theta0).
  double (*reference_bulk_modulus)(const Material&);
  // Exponent n of the contact-stiffness scaling K(rho) = K0 (rho/rho0)^n.
  double (*bulk_modulus_exponent)(const Material&);
};

// The registered EOS names, in registration order: mie_gruneisen, ideal_gas.
std::vector<std::string> eos_names();
// The EOS of that name; throws std::invalid_argument listing the known names.
const EosType& eos_type(const std::string& name);
// Where m keeps the value of p (internal units): its member, or m.eos_values[p.name].
double& eos_parameter_value(Material& m, const EosParameter& p);
double eos_parameter_value(const Material& m, const EosParameter& p);
// Checks every parameter of m's EOS against its bound; throws std::invalid_argument
// "<option_prefix><name> must be > 0 (got -1)" for the first that fails (values shown in
// interface units). option_prefix is e.g. "-material_al6061t6_".
void check_eos_parameters(const Material& m, const std::string& option_prefix);

// Build the EOS of a material (the EosType of m.eos). Throws std::invalid_argument for an
// unknown EOS name or unphysical parameters (rho0, cv, theta0, c0 <= 0, gamma <= 1).
std::unique_ptr<Eos> make_eos(const Material& material);

// The parameters most EOS share, with one unit and bound each: rho0 (g/cm^3, > 0, required),
// cv (J/(kg K), > 0, required), theta0 (K, > 0, default 300: the reference temperature, at which
// a solid is stress-free).
EosParameter reference_density_parameter();
EosParameter specific_heat_parameter();
EosParameter reference_temperature_parameter();

// Shared by the implementations: throws std::invalid_argument "EOS of material 'NAME': what"
// unless ok, and the message of a density outside [lo, hi].
void eos_require(bool ok, const Material& m, const char* what);
std::string eos_range_message(const char* kind, const std::string& name, double rho, double rho0, double lo,
                              double hi);

}  // namespace kessler
