// `spotsim submit` and `spotsim status` (issue 11; README "Running on a cluster"): a campaign
// split into N shards (`spotsim run --shard I/N`, each into DIR/parts/I), run as a Slurm job
// array, as local processes, or as a GNU parallel job list, then merged into DIR by
// `spotsim merge` and tabulated by `spotsim table`. Layout: results/SCHEMA.md "DIR/slurm/".
//
// Contracts:
// - Every flag and the scenario are checked before anything is written; bad input exits 2.
// - Shard I's expected trials are campaign::SelectShard(campaign::PlanCampaign(spec), {I, N}):
//   the very list `run --shard I/N` runs. A part is complete when its trials.csv holds every one
//   of those (method, obstacles, trial) keys; --resume resubmits exactly the incomplete shards,
//   and because each task runs `run --resume`, a half-done part is continued, never redone:
//   no trial is lost or duplicated.
// - --resume refuses while a task of an earlier submission is still queued or running, and when
//   the campaign flags (scenario file, --method, --obstacles, --trials, --seed, --shards) differ
//   from DIR/slurm/submit.json; the resources (--time, --mem, ...) may change.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "spot/scenario/scenario.hpp"

namespace spot::cluster {

// The campaign flags shared with `spotsim run`, as typed ("" when not given). trace: "", "all" or
// "failures" (run's --trace); no_isolate: "" or "1". Every array task runs `run` with them.
struct CampaignFlags {
  std::string scenario_file, methods, obstacles, trials, seed;
  std::string trace, watchdog_s, no_isolate;
  // --plugin paths (repeatable) joined by ',' (absolute in submit.json and the task scripts).
  std::string plugins;
};

// Loads the scenario and applies the flags exactly as `spotsim run` does; prints every error
// (`FILE:LINE:COL: error: ...` / `spotsim: error: ...`) on stderr and returns false on bad input.
using ResolveCampaignFn = std::function<bool(const CampaignFlags&, scenario::ScenarioSpec*)>;

// `spotsim submit` flags, as typed. With --resume, every flag left empty (the campaign flags,
// --shards, the scheduler and its resources) is taken from DIR/slurm/submit.json: the campaign's
// record and its latest submission; then scheduler "" is slurm and cpus_per_task "" is 1.
struct SubmitFlags {
  CampaignFlags campaign;
  std::string shards, out, partition, time, cpus_per_task = "1", mem, scheduler = "slurm", concurrent;
  std::string account, qos;               // Slurm --account, --qos
  std::vector<std::string> sbatch_args;   // further sbatch options, one #SBATCH line each
  bool dry_run = false, resume = false;
  std::vector<std::string> argv;
};

// Run `spotsim submit`. 0 done (submitted / ran / nothing to do), 2 bad input (nothing written),
// 1 internal failure or (local scheduler) a shard or the merge failed.
int Submit(const SubmitFlags& flags, const ResolveCampaignFn& resolve);

// `spotsim status` flags.
struct StatusFlags {
  std::string dir;
  bool wait = false;       // block until no job of the campaign is queued or running
  std::string timeout_s;   // with --wait: give up after this many seconds (exit 1); "" = never
};

// Print per shard: trials done / expected and the scheduler's state; then the merge. 0 printed,
// 2 when DIR holds no submitted campaign, 1 when --wait timed out or, with --wait, when the jobs
// ended and the campaign is incomplete (a shard short of trials, or no merged trials.csv).
int Status(const StatusFlags& flags, const ResolveCampaignFn& resolve);

// Progress of one shard's part.
struct ShardProgress {
  int shard = 0;
  int expected = 0;     // trials of the shard
  int done = 0;         // expected trials present in DIR/parts/I/trials.csv
  int unexpected = 0;   // rows that do not belong to the shard (a different campaign)
  bool part_exists = false;
  std::string error;    // the part's trials.csv cannot be read
  bool complete() const { return error.empty() && unexpected == 0 && done == expected; }
};

// Count every shard's part of the campaign `spec` split into `shards`, in DIR/parts/.
std::vector<ShardProgress> CountParts(const scenario::ScenarioSpec& spec, const std::string& out_dir, int shards);

// Slurm job states by job id ("12_3" for an array task, "13" for a job), from squeue (-r, all
// states), then sacct for ids squeue no longer knows when accounting is available. Ids found in
// neither are absent from the map.
std::map<std::string, std::string> QuerySlurmStates(const std::vector<std::string>& job_ids);

// True for a state in which a job may still run (PENDING, RUNNING, COMPLETING, REQUEUED, ...).
bool IsActiveState(const std::string& state);

}  // namespace spot::cluster
