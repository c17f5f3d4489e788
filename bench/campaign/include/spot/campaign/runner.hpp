// The campaign runner: every (method, obstacle count, trial) cell of a scenario's campaign, each
// trial isolated in a forked child process, rows appended crash-safely to DIR/trials.csv.
//
// Contracts (README.md, results/SCHEMA.md, docs/modules.md):
// - The trial list has a stable order: methods in campaign order, then counts, then trials. Shard
//   I/N takes the trials whose index in that full list is I mod N.
// - A trial's seed is scenario::TrialSeed(...): independent of method, jobs and shard.
// - Isolation: a child that crashes (signal), exits without a record, throws or returns a
//   non-finite value becomes an `error` row with the reason; a child running longer than the
//   watchdog is killed (SIGKILL) and becomes an `error` row. The campaign always completes.
// - Crash safety: one write() per row, O_APPEND (fdatasync at most once a second and at the end). After SIGKILL of the runner at any
//   moment, --resume drops a torn last line, skips the keys already present and runs the rest;
//   no row is ever duplicated. At the end the file is rewritten (atomically) in canonical order.
// - PrepareCampaign checks everything (worlds can be generated, output folder state, resume file)
//   before anything is written; ExecuteCampaign then writes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "spot/bench/trial.hpp"
#include "spot/scenario/scenario.hpp"
#include "spot/world/world_def.hpp"

namespace spot::campaign {

// The trial function: RunTrial in production, a fake in tests. Called in the child process.
using TrialFunction = std::function<bench::TrialRecord(const bench::TrialConfig&)>;

// One trial of the campaign.
struct PlannedTrial {
  // Index in the full campaign's trial list (stable across shards).
  std::size_t index = 0;
  scenario::MethodSpec method;
  int obstacles = 0;
  int trial = 0;
  std::uint64_t seed = 0;
  // Sweep cell name (empty without a sweep) and its scenario (null: the campaign's own).
  std::string cell;
  const scenario::ScenarioSpec* cell_spec = nullptr;
};

// I/N: this process runs the trials with index % count == index.
struct Shard {
  int index = 0;
  int count = 1;
};

// Parse "I/N" with 0 <= I < N. False with *error (e.g. "3/2: shard index must be below 2").
bool ParseShard(const std::string& text, Shard* out, std::string* error);

// The full trial list of a scenario's campaign, in the stable order (cells of a sweep outermost,
// in file order; the trial seed does not depend on the cell: the same worlds in every cell).
std::vector<PlannedTrial> PlanCampaign(const scenario::ScenarioSpec& spec);

// The scenario a trial runs in: the campaign's own, or its cell's with the campaign's methods,
// obstacle counts, trials and seed (command-line overrides included).
scenario::ScenarioSpec TrialScenario(const scenario::ScenarioSpec& spec, const PlannedTrial& planned);

// The trials of one shard, in the full list's order.
std::vector<PlannedTrial> SelectShard(const std::vector<PlannedTrial>& all, Shard shard);

// Check that the world of every (obstacles, trial) among `trials` can be generated; on failure
// appends `FILE:LINE:COL: error: obstacles: ...` (the obstacles section's mark) and returns false.
bool CheckWorlds(const scenario::ScenarioSpec& spec, const std::vector<PlannedTrial>& trials,
                 std::vector<std::string>* errors);

// When to print progress on stderr.
enum class ProgressMode { kAuto, kAlways, kNever };
const char* to_string(ProgressMode m);

// Options of a campaign run (the CLI's flags after parsing).
struct RunOptions {
  // Output folder (created by ExecuteCampaign).
  std::string out_dir;
  // Parallel child processes.
  int jobs = 1;
  // Skip trials already in DIR/trials.csv instead of refusing a non-empty folder.
  bool resume = false;
  Shard shard;
  // Write DIR/traces/<method>-<obstacles>-<trial>.jsonl.
  bool trace = false;
  // With trace: keep only the traces of trials that did not succeed (`--trace failures`). Every
  // trace is written as <name>.jsonl.part and, when the trial's row is recorded, renamed to its
  // final name or deleted (before the row is appended, so a kill at any moment leaves a final
  // trace only for a trial that finished; --resume reruns and rewrites the others).
  bool trace_failures_only = false;
  ProgressMode progress = ProgressMode::kAuto;
  // Per-trial wall-time watchdog [s]; < 0: automatic (60 + 20 x time_limit_s); 0: none.
  double watchdog_s = -1.0;
  // Fork a child per trial (off only for debugging a trial in-process).
  bool isolate = true;
  // The command line, recorded in meta.json.
  std::vector<std::string> argv;
  // Resume even when the folder's meta.json describes another configuration (--force-config).
  bool force_config = false;
};

// What to run, checked: produced by PrepareCampaign.
struct PreparedCampaign {
  const scenario::ScenarioSpec* spec = nullptr;
  RunOptions options;
  // Every trial of the campaign (all shards) and the ones this run executes (shard, minus resumed).
  std::vector<PlannedTrial> all;
  std::vector<PlannedTrial> todo;
  // Rows already present (resume), kept as they are.
  std::vector<bench::TrialRecord> existing;
  // Resume: some rows of the file are run again (kTraceIncompleteMessage), so the file is
  // rewritten with `existing` alone before the first row is appended.
  bool rewrite_existing = false;
  // Bytes of a torn last line to drop on resume (0: none).
  long torn_tail_bytes = 0;
  // The watchdog actually used [s] (0: none).
  double watchdog_s = 0.0;
  // git revision of the binary (baked in at build time; meta.json).
  std::string git_revision;
  // On resume: the folder's meta.json as it was (its history is continued), else empty.
  std::string previous_meta;
};

// Check and plan a run. Writes nothing. On bad input returns false with every problem in
// *errors (already formatted: `FILE:LINE:COL: error: ...` or `spotsim: error: ...`).
bool PrepareCampaign(const scenario::ScenarioSpec& spec, const RunOptions& options,
                     PreparedCampaign* out, std::vector<std::string>* errors);

// Counts of a finished run.
struct RunSummary {
  int planned = 0;    // trials of this shard
  int skipped = 0;    // already present (resume)
  int ran = 0;        // executed now
  int success = 0;    // outcome success among those executed now
  int errors = 0;     // outcome error among those executed now
  double wall_s = 0;  // wall time of the run
  // With trace: the final *.jsonl files in DIR/traces at the end (resumed ones included) and
  // their total size [bytes].
  int trace_files = 0;
  long long trace_bytes = 0;
};

// Run the prepared campaign: create DIR, write meta.json, run trials, append rows, rewrite
// trials.csv canonically at the end, finish meta.json. False with *error on an internal failure
// (cannot create or write files, fork fails).
bool ExecuteCampaign(const PreparedCampaign& prepared, const TrialFunction& trial_fn,
                     RunSummary* summary, std::string* error);

// Run one trial in this process the way a child does: world generation, trial function, every
// exception and non-finite value turned into an error record. Key fields are filled from `planned`.
bench::TrialRecord RunOneTrial(const scenario::ScenarioSpec& spec, const PlannedTrial& planned,
                               const TrialFunction& trial_fn, const std::string& trace_path,
                               double wall_limit_s);

// The message (prefix) of the error row of a trial that ran to its end but whose trace could not
// be written completely (a full disk, a file-size limit): --resume runs such trials again.
inline constexpr const char* kTraceIncompleteMessage = "trace incomplete: the trace file could not be written whole";

// The trace file path of a trial inside DIR (DIR/traces/<method>-<obstacles>-<trial>.jsonl; in a
// sweep DIR/traces/<cell>/..., the cell name with every character but letters, digits and . - _ =
// replaced by _).
std::string TracePath(const std::string& out_dir, const std::string& method, int obstacles, int trial,
                      const std::string& cell = "");
// The folder of a cell's traces inside DIR.
std::string TraceDir(const std::string& out_dir, const std::string& cell);

}  // namespace spot::campaign
