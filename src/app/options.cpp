#include "kessler/options.hpp"

#include <petscsys.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>

namespace kessler {

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string s;
  for (const auto& x : items) s += (s.empty() ? "" : separator) + x;
  return s;
}

std::string format_real(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(trim(item));
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

bool parse_double(const std::string& text, double* v) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(text.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite(*v);
}
}  // namespace

bool OptionReader::raw(const std::string& name, std::string* value) const {
  char buf[4096] = {0};
  PetscBool set = PETSC_FALSE;
  const std::string key = "-" + name;
  if (PetscOptionsGetString(nullptr, nullptr, key.c_str(), buf, sizeof(buf), &set))
    throw InputError("cannot read option " + key);
  if (set) *value = trim(buf);
  return set;
}

bool OptionReader::has(const std::string& name) const {
  PetscBool set = PETSC_FALSE;
  PetscOptionsHasName(nullptr, nullptr, ("-" + name).c_str(), &set);
  return set;
}

void OptionReader::record(const std::string& name, const std::string& def, const std::string& unit,
                          const std::string& help) {
  for (const auto& e : entries_)
    if (e.name == name) return;
  entries_.push_back({name, def, unit, help});
}

void OptionReader::document(const std::string& name, const std::string& default_text, const std::string& unit,
                            const std::string& help) {
  record(name, default_text, unit, help);
}

template <class T>
T OptionReader::took(const std::string& name, T value, const std::string& text) {
  for (auto& nv : values_)
    if (nv.first == name) {
      nv.second = text;
      return value;
    }
  values_.emplace_back(name, text);
  return value;
}

double OptionReader::real(const std::string& name, double def, const std::string& unit, const std::string& help) {
  record(name, format_real(def), unit, help);
  std::string text;
  if (!raw(name, &text)) return took(name, def, format_real(def));
  double v;
  if (text.empty()) throw InputError("-" + name + " is given without a value (expected a number" + (unit.empty() ? "" : " in " + unit) + ")");
  if (!parse_double(text, &v))
    throw InputError("-" + name + ": '" + text + "' is not a number" + (unit.empty() ? "" : " (unit: " + unit + ")"));
  return took(name, v, format_real(v));
}

double OptionReader::positive(const std::string& name, double def, const std::string& unit, const std::string& help) {
  const double v = real(name, def, unit, help);
  if (!(v > 0)) throw InputError("-" + name + " must be > 0 (got " + format_real(v) + ")");
  return v;
}

double OptionReader::nonnegative(const std::string& name, double def, const std::string& unit,
                                 const std::string& help) {
  const double v = real(name, def, unit, help);
  if (!(v >= 0)) throw InputError("-" + name + " must be >= 0 (got " + format_real(v) + ")");
  return v;
}

long OptionReader::integer(const std::string& name, long def, const std::string& help, long min_value) {
  record(name, std::to_string(def), "", help);
  std::string text;
  if (!raw(name, &text)) return took(name, def, std::to_string(def));
  char* end = nullptr;
  errno = 0;
  if (text.empty()) throw InputError("-" + name + " is given without a value (expected an integer)");
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno || *end != '\0') throw InputError("-" + name + ": '" + text + "' is not an integer");
  if (v < min_value) throw InputError("-" + name + " must be >= " + std::to_string(min_value) + " (got " + text + ")");
  return took(name, v, std::to_string(v));
}

bool OptionReader::boolean(const std::string& name, bool def, const std::string& help) {
  record(name, def ? "true" : "false", "", help);
  std::string text;
  if (!raw(name, &text)) return took(name, def, def ? "true" : "false");
  if (text.empty() || text == "true" || text == "1" || text == "yes" || text == "on") return took(name, true, "true");
  if (text == "false" || text == "0" || text == "no" || text == "off") return took(name, false, "false");
  throw InputError("-" + name + ": '" + text + "' is not a boolean (true or false)");
}

std::string OptionReader::string(const std::string& name, const std::string& def, const std::string& help) {
  record(name, def, "", help);
  std::string text;
  if (!raw(name, &text)) return took(name, def, def);
  return took(name, text, text);
}

std::string OptionReader::choice(const std::string& name, const std::string& def,
                                 const std::vector<std::string>& choices, const std::string& help) {
  const std::string all = join(choices);
  record(name, def, "", help + " (" + all + ")");
  std::string text;
  if (!raw(name, &text)) return took(name, def, def);
  if (text.empty()) throw InputError("-" + name + " is given without a value (known: " + all + ")");
  for (const auto& c : choices)
    if (c == text) return took(name, text, text);
  throw InputError("-" + name + ": unknown value '" + text + "' (known: " + all + ")");
}

Eigen::Vector3d OptionReader::vector3(const std::string& name, const Eigen::Vector3d& def, const std::string& unit,
                                      const std::string& help) {
  record(name, format_real(def[0]) + "," + format_real(def[1]) + "," + format_real(def[2]), unit, help);
  std::string text;
  auto text_of = [](const Eigen::Vector3d& v) { return format_real(v[0]) + "," + format_real(v[1]) + "," + format_real(v[2]); };
  if (!raw(name, &text)) return took(name, def, text_of(def));
  if (text.empty()) throw InputError("-" + name + " is given without a value (expected three comma-separated numbers x,y,z)");
  const auto parts = split(text, ',');
  Eigen::Vector3d v;
  if (parts.size() != 3) throw InputError("-" + name + ": '" + text + "' is not three comma-separated numbers x,y,z");
  for (int d = 0; d < 3; ++d)
    if (!parse_double(parts[d], &v[d]))
      throw InputError("-" + name + ": '" + parts[d] + "' in '" + text + "' is not a number");
  return took(name, v, text_of(v));
}

std::vector<std::string> OptionReader::list(const std::string& name, const std::string& def, const std::string& help) {
  record(name, def, "", help);
  std::string text = def;
  raw(name, &text);
  std::vector<std::string> out;
  if (text.empty()) return took(name, out, "");
  for (const auto& item : split(text, ',')) {
    if (item.empty()) throw InputError("-" + name + ": empty item in list '" + text + "'");
    out.push_back(item);
  }
  return took(name, out, join(out, ","));
}

std::vector<double> OptionReader::reals(const std::string& name, const std::string& def, const std::string& unit,
                                        const std::string& help) {
  record(name, def, unit, help);
  std::string text = def;
  raw(name, &text);
  std::vector<double> out;
  std::vector<std::string> texts;
  if (text.empty()) return took(name, out, "");
  for (const auto& item : split(text, ',')) {
    double v;
    if (!parse_double(item, &v)) throw InputError("-" + name + ": '" + item + "' in '" + text + "' is not a number");
    out.push_back(v);
    texts.push_back(format_real(v));
  }
  return took(name, out, join(texts, ","));
}

void OptionReader::print_help(std::ostream& os) const {
  os << "kessler options (units in brackets; defaults in <>):\n";
  for (const auto& e : entries_) {
    os << "  -" << e.name << " <" << e.default_text << ">";
    if (!e.unit.empty()) os << " [" << e.unit << "]";
    os << ": " << e.help << "\n";
  }
}

std::vector<std::string> OptionReader::unused_names() const {
  PetscInt n = 0;
  char **names = nullptr, **values = nullptr;
  std::vector<std::string> out;
  if (PetscOptionsLeftGet(nullptr, &n, &names, &values)) return out;
  for (PetscInt k = 0; k < n; ++k)
    if (names[k]) out.emplace_back(names[k]);
  PetscOptionsLeftRestore(nullptr, &n, &names, &values);
  return out;
}

void OptionReader::reject_unused(const std::vector<std::string>& prefixes) const {
  std::string bad;
  for (const auto& nm : unused_names())
    for (const auto& p : prefixes)
      if (nm.rfind(p, 0) == 0) {
        bad += (bad.empty() ? "" : ", ") + ("-" + nm);
        break;
      }
  if (!bad.empty()) throw InputError("unknown option " + bad + " (see kessler -help)");
}

}  // namespace kessler
