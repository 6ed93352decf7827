// The application's records (records.hpp): the tables behind history.csv, summary.json, the
// global energy balance, the element update's reduction and the checkpoint (run_records.cpp).
#pragma once
#include <string>
#include <vector>

#include "kessler/app.hpp"
#include "kessler/records.hpp"

namespace kessler {

// The energy balance (internal units), summed over the ranks by GlobalBalance; the checkpoint
// keeps the initial one as "initial_<name>".
const Record<EnergyBalance>& balance_record();

// What a step's element update adds to the run, summed over the ranks: per body and criterion
// "failed_<body>_<criterion>" for `bodies` bodies.
const Record<ElementUpdate>& element_update_record(std::size_t bodies);

// The run's bookkeeping that a checkpoint saves and a restart restores (internal units).
const Record<AppCtx>& run_record();

// Where a checkpoint was written: the schedule and the decomposition. Saved; a restart reads
// them back by name (ResumeFromRestart, RestoreDecomposition), as they depend on its options.
struct SavePoint {
  const AppCtx* ctx = nullptr;
  double time = 0;  // us
  long step = 0;
};
const Record<SavePoint>& save_point_record();

// One line of history.csv: the global balance at (time, step) after a step dt.
struct HistoryLine {
  const AppCtx* ctx = nullptr;
  double time = 0, dt = 0;  // us
  long step = 0;
  EnergyBalance balance;
  double energy_error = 0;  // internal units
};
const Record<HistoryLine>& history_record();

// summary.json's numbers (its strings are ts_type and output_dir).
struct SummaryInput {
  const AppCtx* ctx = nullptr;
  double time = 0;  // us
  long step = 0;
  double wall = 0;  // s
  double particles = 0;
  double energy_scale = 0, energy_error = 0;  // EnergyScale, EnergyError (internal units)
};
Record<SummaryInput> summary_record(const std::vector<std::string>& body_names);

// The checkpoint's layout: an entry per number ("name"), string ("name:text"), particle field
// ("particles/name[components]:int|real") and array ("name[components]:int|real").
std::vector<std::string> checkpoint_layout();                 // what this kessler writes
std::vector<std::string> checkpoint_layout(const Checkpoint& c);  // what c holds
// "" if layout is expected (in any order), else what it lacks and what it has beyond it.
std::string layout_difference(const std::vector<std::string>& layout, const std::vector<std::string>& expected);
// The layout's entries, comma separated, as stored in a checkpoint (string entry "layout").
inline constexpr const char* kLayoutEntry = "layout";
// Throws InputError if c's layout is not this kessler's, naming the entries it lacks and those
// it has that this kessler does not know; also if c declares a layout its contents do not hold.
void check_checkpoint_layout(const Checkpoint& c, const std::string& path);

// The records of a checkpoint: the run's bookkeeping, the initial balance and the failure counts
// (save_records), and back (restore_records; after check_checkpoint_layout).
void save_records(const AppCtx& ctx, Checkpoint* c);
void restore_records(const Checkpoint& c, AppCtx* ctx);

}  // namespace kessler
