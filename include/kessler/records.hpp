// Records: a table per group of numbers the run keeps or writes (the energy balance, the run's
// bookkeeping, a step's element update, a line of history.csv, summary.json). Each field of a
// table has a name, the unit of the value as written, how it combines over the ranks, and how
// it is read from (and, where it is kept across a restart, written back into) its source.
// The columns, the MPI reductions, the checkpoint's entries and the summary's keys are the
// tables' fields in table order, so a new field is one line in one table.
#pragma once
#include <mpi.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace kessler {

// How a field combines over the ranks: none for a value that is the same on every rank (a
// time, or a number already reduced).
enum class Reduction { none, sum, min, max };

template <class Source>
struct RecordField {
  std::string name;  // column, key or checkpoint entry
  std::string unit;  // of the value as written ("" for a count, a flag or a ratio)
  Reduction reduce = Reduction::none;
  std::function<double(const Source&)> get;
  std::function<void(Source&, double)> set;  // empty: derived from other fields, not restored
};

template <class Source>
using Record = std::vector<RecordField<Source>>;

// The fields' names, in table order (with a prefix, e.g. "initial_").
template <class Source>
std::vector<std::string> record_names(const Record<Source>& record, const std::string& prefix = "") {
  std::vector<std::string> out;
  out.reserve(record.size());
  for (const auto& f : record) out.push_back(prefix + f.name);
  return out;
}

template <class Source>
std::vector<double> record_values(const Record<Source>& record, const Source& s) {
  std::vector<double> out;
  out.reserve(record.size());
  for (const auto& f : record) out.push_back(f.get(s));
  return out;
}

// (name, value) of every field, as a checkpoint or summary.json stores them.
template <class Source>
std::vector<std::pair<std::string, double>> record_entries(const Record<Source>& record, const Source& s,
                                                           const std::string& prefix = "") {
  std::vector<std::pair<std::string, double>> out;
  out.reserve(record.size());
  for (const auto& f : record) out.emplace_back(prefix + f.name, f.get(s));
  return out;
}

// Writes back every field that has a setter, each from lookup(prefix + name).
template <class Source>
void restore_record(const Record<Source>& record, Source& s, const std::function<double(const std::string&)>& lookup,
                    const std::string& prefix = "") {
  for (const auto& f : record)
    if (f.set) f.set(s, lookup(prefix + f.name));
}

// Collective: combines the fields over comm by their Reduction (one MPI_Allreduce of doubles
// per kind, in table order) and writes the results back. Every field reduced must have a setter.
// Returns the MPI error code.
template <class Source>
int reduce_record(MPI_Comm comm, const Record<Source>& record, Source& s) {
  const std::pair<Reduction, MPI_Op> kinds[] = {{Reduction::sum, MPI_SUM}, {Reduction::min, MPI_MIN}, {Reduction::max, MPI_MAX}};
  for (const auto& [kind, op] : kinds) {
    std::vector<const RecordField<Source>*> fields;
    for (const auto& f : record)
      if (f.reduce == kind) fields.push_back(&f);
    if (fields.empty()) continue;
    std::vector<double> v;
    v.reserve(fields.size());
    for (const auto* f : fields) v.push_back(f->get(s));
    const int err = MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, op, comm);
    if (err != MPI_SUCCESS) return err;
    for (std::size_t k = 0; k < fields.size(); ++k) fields[k]->set(s, v[k]);
  }
  return MPI_SUCCESS;
}

}  // namespace kessler
