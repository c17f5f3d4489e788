// The files `spotsim submit` writes into DIR/slurm/ (results/SCHEMA.md "DIR/slurm/"):
// array.sbatch (a job array, task I runs shard I/N), merge.sbatch (merge + table), and for GNU
// parallel jobs.parallel + parallel.sh. Every path in them is absolute.
#pragma once

#include <string>
#include <vector>

namespace spot::cluster {

// What the scripts need, resolved and checked.
struct JobLayout {
  std::string spotsim;        // absolute path of the spotsim binary
  std::string scenario_file;  // absolute path of the scenario YAML
  // The campaign overrides as given to `submit` (empty: not given), passed on to `run`.
  std::string methods, obstacles, trials, seed;
  std::string trace;       // "", "all" or "failures"
  std::string watchdog_s;  // "" or seconds
  bool no_isolate = false;
  std::vector<std::string> plugins;  // absolute paths, each passed as --plugin
  std::string out_dir;  // absolute DIR
  std::string name;     // scenario name (job names)
  int shards = 1;
  int cpus_per_task = 1;
  std::string partition;     // empty: the cluster's default
  std::string time;          // empty: the partition's default
  std::string mem;           // empty: the cluster's default
  std::string account, qos;  // empty: the user's default
  std::vector<std::string> sbatch_args;  // further #SBATCH lines, as given
  int concurrent = 1;        // shards at once under GNU parallel
};

// Single-quote a word for bash.
std::string ShellQuote(const std::string& word);

// DIR/parts/I.
std::string PartDir(const JobLayout& l, int shard);

// array.sbatch: `#SBATCH --array=0-(N-1)`; the shard is $SLURM_ARRAY_TASK_ID, or $1 when the script
// is run by bash (local and GNU parallel schedulers); --jobs is $SLURM_CPUS_PER_TASK (else C);
// progress lines (`--progress always`, one every 5 %) go to the task's log.
std::string ArrayScript(const JobLayout& l);

// merge.sbatch: `spotsim merge DIR/parts/0 ... --out DIR`, the parts' traces into DIR/traces/,
// then as scripts/run: `spotsim table DIR` into DIR/table.md, table.tex and table.csv (table.md also
// into the log) and `spotsim report DIR --max-clips 15` (a failed report is a warning in the log,
// not a failed merge).
std::string MergeScript(const JobLayout& l);

// jobs.parallel: one line per shard in `shards` (bash array.sbatch I, logs in DIR/slurm/logs/).
std::string ParallelJobList(const JobLayout& l, const std::vector<int>& shards);

// parallel.sh: runs jobs.parallel with GNU parallel (-j K, a joblog, optional --sshloginfile
// from $SPOT_SSHLOGINFILE), then merge.sbatch with bash.
std::string ParallelRunner(const JobLayout& l);

}  // namespace spot::cluster
