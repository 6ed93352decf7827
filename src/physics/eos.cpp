// The EOS registry: the list of equations of state, lookup by name, and what every EOS shares
// (parameter storage and bounds, messages). The implementations are src/physics/eos_*.cpp.
#include "kessler/eos.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "kessler/units.hpp"

namespace kessler {

// The registered equations of state: one line each in eos_list.inc.
#define REGISTER(name) const EosType& name##_eos();
#include "eos_list.inc"
#undef REGISTER

namespace {

const std::vector<const EosType*>& registered() {
  static const std::vector<const EosType*> types = {
#define REGISTER(name) &name##_eos(),
#include "eos_list.inc"
#undef REGISTER
  };
  return types;
}

std::string format(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

}  // namespace

std::vector<std::string> eos_names() {
  std::vector<std::string> names;
  for (const EosType* t : registered()) names.push_back(t->name);
  return names;
}

const EosType& eos_type(const std::string& name) {
  for (const EosType* t : registered())
    if (t->name == name) return *t;
  std::string known;
  for (const EosType* t : registered()) known += (known.empty() ? "" : ", ") + t->name;
  throw std::invalid_argument("unknown EOS '" + name + "' (known: " + known + ")");
}

double& eos_parameter_value(Material& m, const EosParameter& p) {
  return p.member ? m.*(p.member) : m.eos_values[p.name];
}

double eos_parameter_value(const Material& m, const EosParameter& p) {
  if (p.member) return m.*(p.member);
  const auto it = m.eos_values.find(p.name);
  return it == m.eos_values.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

void check_eos_parameters(const Material& m, const std::string& option_prefix) {
  using Bound = EosParameter::Bound;
  for (const EosParameter& p : eos_type(m.eos).parameters) {
    const double v = eos_parameter_value(m, p) / p.factor;
    const char* need = nullptr;
    switch (p.bound) {
      case Bound::finite: need = std::isfinite(v) ? nullptr : "must be finite"; break;
      case Bound::nonnegative: need = std::isfinite(v) && v >= 0.0 ? nullptr : "must be >= 0"; break;
      case Bound::positive: need = std::isfinite(v) && v > 0.0 ? nullptr : "must be > 0"; break;
      case Bound::above_one: need = std::isfinite(v) && v > 1.0 ? nullptr : "must be > 1"; break;
    }
    if (need) throw std::invalid_argument(option_prefix + p.name + " " + need + " (got " + format(v) + ")");
  }
}

std::unique_ptr<Eos> make_eos(const Material& material) {
  const EosType* type = nullptr;
  try {
    type = &eos_type(material.eos);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("make_eos: material '" + material.name + "': " + e.what());
  }
  return type->make(material);
}

EosParameter reference_density_parameter() {
  return {"rho0", "g/cm^3", 1.0, &Material::rho0, EosParameter::Bound::positive,
          std::numeric_limits<double>::quiet_NaN(), nullptr};
}

EosParameter specific_heat_parameter() {
  return {"cv", "J/(kg K)", units::specific_heat_from_SI, &Material::cv, EosParameter::Bound::positive,
          std::numeric_limits<double>::quiet_NaN(), nullptr};
}

EosParameter reference_temperature_parameter() {
  return {"theta0", "K", 1.0, &Material::theta0, EosParameter::Bound::positive, 300.0, nullptr};
}

void eos_require(bool ok, const Material& m, const char* what) {
  if (!ok) throw std::invalid_argument("EOS of material '" + m.name + "': " + what);
}

std::string eos_range_message(const char* kind, const std::string& name, double rho, double rho0, double lo,
                              double hi) {
  std::ostringstream msg;
  msg.precision(6);
  msg << kind << " EOS of '" << name << "': density rho = " << rho << " g/cm^3 (rho/rho0 = " << rho / rho0
      << ") outside the valid range [" << lo << ", " << hi << "] g/cm^3 (rho/rho0 in [" << lo / rho0
      << ", " << hi / rho0 << "])";
  return msg.str();
}

}  // namespace kessler
