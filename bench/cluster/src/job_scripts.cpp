// Job script text. One array script serves the three schedulers: Slurm reads its #SBATCH lines,
// bash (local, GNU parallel) treats them as comments and takes the shard from $1, so every
// scheduler runs exactly the same command for shard I.
#include "spot/cluster/job_scripts.hpp"

#include <sstream>

namespace spot::cluster {

std::string ShellQuote(const std::string& word) {
  std::string q = "'";
  for (char c : word) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

std::string PartDir(const JobLayout& l, int shard) { return l.out_dir + "/parts/" + std::to_string(shard); }

namespace {

void ResourceLines(const JobLayout& l, int cpus, std::ostringstream& s) {
  s << "#SBATCH --cpus-per-task=" << cpus << "\n";
  if (!l.partition.empty()) s << "#SBATCH --partition=" << l.partition << "\n";
  if (!l.time.empty()) s << "#SBATCH --time=" << l.time << "\n";
  if (!l.mem.empty()) s << "#SBATCH --mem=" << l.mem << "\n";
  if (!l.account.empty()) s << "#SBATCH --account=" << l.account << "\n";
  if (!l.qos.empty()) s << "#SBATCH --qos=" << l.qos << "\n";
  for (const std::string& a : l.sbatch_args) s << "#SBATCH " << a << "\n";
}

std::string Logs(const JobLayout& l) { return l.out_dir + "/slurm/logs"; }

}  // namespace

std::string ArrayScript(const JobLayout& l) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `spotsim submit`: shard I of " << l.shards << " of campaign '" << l.name << "'.\n"
    << "# sbatch: one array task per shard; bash: `bash array.sbatch I` runs shard I here.\n"
    << "#SBATCH --job-name=spot-" << l.name << "\n"
    << "#SBATCH --array=0-" << (l.shards - 1) << "\n"
    << "#SBATCH --output=" << Logs(l) << "/array-%A_%a.out\n"
    << "#SBATCH --error=" << Logs(l) << "/array-%A_%a.err\n"
    << "#SBATCH --chdir=" << l.out_dir << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --requeue\n";
  ResourceLines(l, l.cpus_per_task, s);
  s << "set -euo pipefail\n"
    << "I=${SLURM_ARRAY_TASK_ID:-${1:?usage: sbatch array.sbatch, or bash array.sbatch SHARD}}\n"
    << "JOBS=${SLURM_CPUS_PER_TASK:-" << l.cpus_per_task << "}\n"
    << "echo \"spotsim shard $I/" << l.shards << " on $(hostname) at $(date -u +%FT%TZ)\" >&2\n"
    << "# --resume: a requeued, preempted or resubmitted task continues its part; no trial twice.\n"
    << "exec " << ShellQuote(l.spotsim) << " run --scenario " << ShellQuote(l.scenario_file);
  if (!l.methods.empty()) s << " --method " << ShellQuote(l.methods);
  if (!l.obstacles.empty()) s << " --obstacles " << ShellQuote(l.obstacles);
  if (!l.trials.empty()) s << " --trials " << ShellQuote(l.trials);
  if (!l.seed.empty()) s << " --seed " << ShellQuote(l.seed);
  if (!l.trace.empty()) s << " --trace " << ShellQuote(l.trace);
  if (!l.watchdog_s.empty()) s << " --watchdog-s " << ShellQuote(l.watchdog_s);
  if (l.no_isolate) s << " --no-isolate";
  for (const std::string& p : l.plugins) s << " --plugin " << ShellQuote(p);
  s << " \\\n  --shard \"$I/" << l.shards << "\" --out " << ShellQuote(l.out_dir + "/parts") << "/\"$I\""
    << " --resume --jobs \"$JOBS\" --progress always\n";
  return s.str();
}

std::string MergeScript(const JobLayout& l) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `spotsim submit`: merge the " << l.shards << " parts of campaign '" << l.name
    << "' and print its tables.\n"
    << "#SBATCH --job-name=spot-" << l.name << "-merge\n"
    << "#SBATCH --output=" << Logs(l) << "/merge-%j.out\n"
    << "#SBATCH --error=" << Logs(l) << "/merge-%j.err\n"
    << "#SBATCH --chdir=" << l.out_dir << "\n";
  ResourceLines(l, 1, s);
  s << "set -euo pipefail\n" << ShellQuote(l.spotsim) << " merge";
  for (int i = 0; i < l.shards; ++i) s << " " << ShellQuote(PartDir(l, i));
  s << " --out " << ShellQuote(l.out_dir) << "\n";
  // The parts' traces (distinct trials, so distinct names; a sweep's cell folders kept).
  s << "for i in $(seq 0 " << (l.shards - 1) << "); do\n"
    << "  t=" << ShellQuote(l.out_dir + "/parts") << "/$i/traces\n"
    << "  if [ -d \"$t\" ]; then mkdir -p " << ShellQuote(l.out_dir + "/traces") << " && cp -R \"$t\"/. "
    << ShellQuote(l.out_dir + "/traces") << "/; fi\n"
    << "done\n";
  for (const char* f : {"md", "latex", "csv"}) {
    const std::string ext = std::string(f) == "latex" ? "tex" : f;
    const std::string out = l.out_dir + "/table." + ext;
    s << ShellQuote(l.spotsim) << " table " << ShellQuote(l.out_dir) << " --format " << f << " > "
      << ShellQuote(out + ".tmp") << " && mv " << ShellQuote(out + ".tmp") << " " << ShellQuote(out) << "\n";
  }
  s << "cat " << ShellQuote(l.out_dir + "/table.md") << "\n"
    << ShellQuote(l.spotsim) << " report " << ShellQuote(l.out_dir) << " --max-clips 15 ||"
    << " echo \"spotsim submit: warning: the report failed (exit $?); the merge and tables stand\" >&2\n";
  return s.str();
}

std::string ParallelJobList(const JobLayout& l, const std::vector<int>& shards) {
  std::ostringstream s;
  for (int i : shards) {
    const std::string log = Logs(l) + "/parallel-" + std::to_string(i);
    s << "bash " << ShellQuote(l.out_dir + "/slurm/array.sbatch") << " " << i << " >> " << ShellQuote(log + ".out")
      << " 2>> " << ShellQuote(log + ".err") << "\n";
  }
  return s.str();
}

std::string ParallelRunner(const JobLayout& l) {
  std::ostringstream s;
  const std::string dir = l.out_dir + "/slurm";
  s << "#!/bin/bash\n"
    << "# Written by `spotsim submit --scheduler parallel`: run the shards of campaign '" << l.name << "'\n"
    << "# with GNU parallel, then merge. Remote machines: SPOT_SSHLOGINFILE=FILE (GNU parallel\n"
    << "# --sshloginfile; DIR and the spotsim binary must be at the same paths on every machine).\n"
    << "set -euo pipefail\n"
    << "ssh=()\n"
    << "if [[ -n ${SPOT_SSHLOGINFILE:-} ]]; then ssh=(--sshloginfile \"$SPOT_SSHLOGINFILE\"); fi\n"
    << "parallel --will-cite --jobs " << l.concurrent << " --joblog " << ShellQuote(dir + "/parallel.joblog")
    << " \"${ssh[@]}\" < " << ShellQuote(dir + "/jobs.parallel") << "\n"
    << "bash " << ShellQuote(dir + "/merge.sbatch") << "\n";
  return s.str();
}

}  // namespace spot::cluster
