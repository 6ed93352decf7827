// Material parameters: the built-in library (parsed from the verbatim csv text in
// material_table.inc), unit conversion from interface units, and parameter overrides.
#include "kessler/material.hpp"

#include <cmath>
#include <cstdlib>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "kessler/units.hpp"

namespace kessler {

namespace {

#include "material_table.inc"

// ---------------------------------------------------------------------------------------------
// Parameter descriptors: csv column name -> member, conversion factor, data set it belongs to.
// One table serves the csv parser, set_material_parameter and interface_value, so the unit
// conversions live in exactly one place.

enum class ParamGroup { common, mie_gruneisen, ideal_gas, steinberg_guinan, johnson_cook };

struct ParamInfo {
  const char* name;
  double Material::*member;
  double factor;  // internal = interface * factor
  ParamGroup group;
};

constexpr double per_GPa = units::compliance_from_per_GPa;

const ParamInfo kParams[] = {
    {"rho0", &Material::rho0, 1.0, ParamGroup::common},
    {"c0", &Material::c0, units::velocity_from_km_per_s, ParamGroup::mie_gruneisen},
    {"s1", &Material::s1, 1.0, ParamGroup::mie_gruneisen},
    {"gamma0", &Material::gamma0, 1.0, ParamGroup::mie_gruneisen},
    {"b", &Material::b, 1.0, ParamGroup::mie_gruneisen},
    {"cv", &Material::cv, units::specific_heat_from_SI, ParamGroup::common},
    {"G0", &Material::G0, units::pressure_from_GPa, ParamGroup::mie_gruneisen},  // any solid: the elastic shear modulus
    {"Y0", &Material::Y0, units::pressure_from_GPa, ParamGroup::steinberg_guinan},
    {"Ymax", &Material::Ymax, units::pressure_from_GPa, ParamGroup::steinberg_guinan},
    {"beta", &Material::sg_beta, 1.0, ParamGroup::steinberg_guinan},
    {"n", &Material::sg_n, 1.0, ParamGroup::steinberg_guinan},
    {"eps_i", &Material::sg_eps_i, 1.0, ParamGroup::steinberg_guinan},
    {"A", &Material::sg_A, per_GPa, ParamGroup::steinberg_guinan},
    {"B", &Material::sg_B, 1.0, ParamGroup::steinberg_guinan},  // 1/K: no conversion
    {"Tm0", &Material::Tm0, 1.0, ParamGroup::steinberg_guinan},
    {"melt_a", &Material::melt_a, 1.0, ParamGroup::steinberg_guinan},
    {"theta0", &Material::theta0, 1.0, ParamGroup::common},
    {"gamma", &Material::gamma, 1.0, ParamGroup::ideal_gas},
    {"jc_A", &Material::jc_A, units::pressure_from_GPa, ParamGroup::johnson_cook},
    {"jc_B", &Material::jc_B, units::pressure_from_GPa, ParamGroup::johnson_cook},
    {"jc_n", &Material::jc_n, 1.0, ParamGroup::johnson_cook},
    {"jc_C", &Material::jc_C, 1.0, ParamGroup::johnson_cook},
    {"jc_m", &Material::jc_m, 1.0, ParamGroup::johnson_cook},
    {"jc_Tmelt", &Material::jc_Tmelt, 1.0, ParamGroup::johnson_cook},
    {"jc_epsdot0", &Material::jc_epsdot0, units::rate_from_per_s, ParamGroup::johnson_cook},
};

bool group_applies(const Material& m, ParamGroup g) {
  switch (g) {
    case ParamGroup::common: return true;
    case ParamGroup::mie_gruneisen: return m.eos_kind == EosKind::mie_gruneisen;
    case ParamGroup::ideal_gas: return m.eos_kind == EosKind::ideal_gas;
    case ParamGroup::steinberg_guinan: return m.has_strength_data;
    case ParamGroup::johnson_cook: return m.has_johnson_cook;
  }
  return false;
}

const ParamInfo* find_param(const std::string& name) {
  for (const auto& p : kParams)
    if (name == p.name) return &p;
  return nullptr;
}

const ParamInfo& checked_param(const Material& m, const std::string& param) {
  const ParamInfo* p = find_param(param);
  if (p && group_applies(m, p->group)) return *p;
  std::ostringstream msg;
  msg << "unknown parameter '" << param << "' for material '" << m.name << "'";
  if (p) msg << " (it belongs to a data set this material does not have)";
  msg << "; valid names:";
  for (const auto& n : material_parameter_names(m)) msg << ' ' << n;
  throw std::invalid_argument(msg.str());
}

// ---------------------------------------------------------------------------------------------
// Minimal csv reader for the two data files: '#' lines are comments, the first other line is the
// header, fields are comma separated without quoting; surplus fields are joined into the last
// column (the free-text status column).

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

CsvTable parse_csv(const char* text, const char* what) {
  CsvTable t;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::string l = trim(line);
    if (l.empty() || l[0] == '#') continue;
    auto fields = split_commas(l);
    if (t.header.empty()) {
      t.header = fields;
      continue;
    }
    if (fields.size() < t.header.size())
      fields.resize(t.header.size());  // trailing empty fields
    while (fields.size() > t.header.size()) {
      fields[fields.size() - 2] += "," + fields.back();
      fields.pop_back();
    }
    t.rows.push_back(std::move(fields));
  }
  if (t.header.empty() || t.header[0] != "name")
    throw std::runtime_error(std::string("built-in ") + what + ": missing header");
  return t;
}

// Parse a number; empty means missing (returns false). Anything else unparsable is a table bug.
bool parse_number(const std::string& s, double& value, const std::string& where) {
  if (s.empty()) return false;
  char* end = nullptr;
  value = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(value))
    throw std::runtime_error("built-in material table: bad number '" + s + "' at " + where);
  return true;
}

std::vector<Material> parse_builtin_tables() {
  const CsvTable eos = parse_csv(kMaterialsCsv, "materials.csv");
  const CsvTable jc = parse_csv(kJohnsonCookCsv, "johnson_cook.csv");

  const char* eos_columns[] = {"rho0", "c0", "s1", "gamma0", "b", "cv"};
  const char* sg_columns[] = {"G0", "Y0", "Ymax", "beta", "n", "A", "B", "Tm0", "melt_a"};
  // johnson_cook.csv uses the bare names; the Material parameters carry a jc_ prefix.
  const char* jc_columns[] = {"A", "B", "n", "C", "m", "Tmelt", "epsdot0"};

  std::vector<Material> out;
  for (const auto& row : eos.rows) {
    Material m;
    m.name = row[0];
    m.eos_kind = EosKind::mie_gruneisen;
    m.theta0 = 300.0;  // reference temperature of every tabulated solid
    auto get = [&](const CsvTable& t, const std::vector<std::string>& r, const std::string& col,
                   double& v) {
      const int c = t.column(col);
      if (c < 0) throw std::runtime_error("built-in material table: no column " + col);
      return parse_number(r[static_cast<std::size_t>(c)], v, m.name + "." + col);
    };
    for (const char* col : eos_columns) {
      double v = 0;
      if (!get(eos, row, col, v))
        throw std::runtime_error("built-in material table: " + m.name + " lacks EOS value " + col);
      const ParamInfo* p = find_param(col);
      m.*(p->member) = v * p->factor;
    }
    int n_sg = 0;
    for (const char* col : sg_columns) {
      double v = 0;
      if (!get(eos, row, col, v)) continue;
      const ParamInfo* p = find_param(col);
      m.*(p->member) = v * p->factor;
      ++n_sg;
    }
    if (n_sg != 0 && n_sg != static_cast<int>(std::size(sg_columns)))
      throw std::runtime_error("built-in material table: incomplete strength data for " + m.name);
    m.has_strength_data = n_sg != 0;

    for (const auto& jrow : jc.rows) {
      if (jrow[0] != m.name) continue;
      for (const char* col : jc_columns) {
        double v = 0;
        if (!get(jc, jrow, col, v))
          throw std::runtime_error("built-in Johnson-Cook table: " + m.name + " lacks " + col);
        const ParamInfo* p = find_param(std::string("jc_") + col);
        m.*(p->member) = v * p->factor;
      }
      m.has_johnson_cook = true;
    }
    out.push_back(std::move(m));
  }
  // A Johnson-Cook row without an EOS row would be silently dropped: treat it as a table bug.
  for (const auto& jrow : jc.rows) {
    bool found = false;
    for (const auto& m : out) found = found || m.name == jrow[0];
    if (!found) throw std::runtime_error("built-in Johnson-Cook table: unknown material " + jrow[0]);
  }
  return out;
}

const std::vector<Material>& builtin_table() {
  static const std::vector<Material> table = parse_builtin_tables();  // parsed once, thread-safe
  return table;
}

}  // namespace

// -----------------------------------------------------------------------------------------------

double Material::reference_bulk_modulus() const {
  if (eos_kind == EosKind::ideal_gas) {
    // K_s = gamma P with P = (gamma - 1) rho0 cv theta0.
    return gamma * (gamma - 1.0) * rho0 * cv * theta0;
  }
  return rho0 * c0 * c0;
}

double Material::bulk_modulus_exponent() const {
  if (eos_kind == EosKind::ideal_gas) return gamma;  // K = gamma P ~ rho^gamma on an isentrope
  return 4.0 * s1 - 1.0;
}

std::vector<Material> builtin_materials() { return builtin_table(); }

std::vector<std::string> builtin_material_names() {
  std::vector<std::string> names;
  for (const auto& m : builtin_table()) names.push_back(m.name);
  return names;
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
  m.eos_kind = EosKind::ideal_gas;
  m.gamma = gamma;
  m.cv = cv_J_per_kgK * units::specific_heat_from_SI;
  m.rho0 = rho0_g_cm3;
  m.theta0 = theta0_K;
  return m;
}

std::vector<std::string> material_parameter_names(const Material& m) {
  std::vector<std::string> names;
  for (const auto& p : kParams)
    if (group_applies(m, p.group)) names.emplace_back(p.name);
  return names;
}

void set_material_parameter(Material& m, const std::string& param, double value_in_interface_units) {
  const ParamInfo& p = checked_param(m, param);
  const double v = value_in_interface_units;
  if (!std::isfinite(v))
    throw std::invalid_argument("parameter " + param + " of " + m.name + " must be finite");
  // Values the EOS divides by or takes logarithms of must stay physical.
  const bool must_be_positive = param == "rho0" || param == "c0" || param == "cv" || param == "theta0";
  if ((must_be_positive && !(v > 0.0)) || (param == "gamma" && !(v > 1.0)))
    throw std::invalid_argument("parameter " + param + " of " + m.name + " out of range: " +
                                std::to_string(v) + (param == "gamma" ? " (need > 1)" : " (need > 0)"));
  // Strength data: a negative modulus or yield stress has no meaning (and would make the
  // deviatoric energy negative).
  if ((param == "G0" || param == "Y0" || param == "Ymax") && !(v >= 0.0))
    throw std::invalid_argument("parameter " + param + " of " + m.name + " out of range: " + std::to_string(v) +
                                " (need >= 0)");
  m.*(p.member) = v * p.factor;
}

double interface_value(const Material& m, const std::string& param) {
  const ParamInfo& p = checked_param(m, param);
  return m.*(p.member) / p.factor;
}

}  // namespace kessler

namespace kessler {

Material builtin_material(const std::string& name) {
  for (const auto& m : builtin_materials())
    if (m.name == name) return m;
  std::string known;
  for (const auto& n : builtin_material_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown material '" + name + "' (known: " + known + ")");
}

}  // namespace kessler
