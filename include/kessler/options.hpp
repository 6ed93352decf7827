// Reading kessler's options from the PETSc options database with clear messages.
// Every option read through OptionReader is listed by `kessler -help` with its default and unit.
#pragma once
#include <Eigen/Core>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace kessler {

// items separated by separator ("a, b, c"): option lists in messages and help, names in files.
std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");

// Bad input: the message names the option and what is wrong. main() prints it and exits 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OptionReader {
 public:
  struct Entry {
    std::string name, default_text, unit, help;
  };

  bool has(const std::string& name) const;  // name without the leading '-'
  double real(const std::string& name, double def, const std::string& unit, const std::string& help);
  double positive(const std::string& name, double def, const std::string& unit, const std::string& help);
  double nonnegative(const std::string& name, double def, const std::string& unit, const std::string& help);
  long integer(const std::string& name, long def, const std::string& help, long min_value = 0);
  bool boolean(const std::string& name, bool def, const std::string& help);
  std::string string(const std::string& name, const std::string& def, const std::string& help);
  std::string choice(const std::string& name, const std::string& def, const std::vector<std::string>& choices,
                     const std::string& help);
  Eigen::Vector3d vector3(const std::string& name, const Eigen::Vector3d& def, const std::string& unit,
                          const std::string& help);
  std::vector<std::string> list(const std::string& name, const std::string& def, const std::string& help);
  std::vector<double> reals(const std::string& name, const std::string& def, const std::string& unit,
                            const std::string& help);

  // Documentation-only entry (for per-body and per-material templates in -help).
  void document(const std::string& name, const std::string& default_text, const std::string& unit,
                const std::string& help);
  void print_help(std::ostream& os) const;

  // Options with one of these prefixes that nothing read: misspelt names. Throws InputError.
  void reject_unused(const std::vector<std::string>& prefixes) const;
  // Names (without '-') of every option in the database that nothing has read so far.
  std::vector<std::string> unused_names() const;
  // Every option read so far with the value it took (given or default), in reading order: what
  // a checkpoint records of its run so that a restart can refuse other scene options.
  const std::vector<std::pair<std::string, std::string>>& values() const { return values_; }

 private:
  bool raw(const std::string& name, std::string* value) const;
  void record(const std::string& name, const std::string& def, const std::string& unit, const std::string& help);
  template <class T>
  T took(const std::string& name, T value, const std::string& text);
  std::vector<Entry> entries_;
  std::vector<std::pair<std::string, std::string>> values_;
};

std::string format_real(double v);

}  // namespace kessler
