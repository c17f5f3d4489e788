// submit and status. The scheduler does the scheduling; this file only turns a campaign into
// shard jobs, records what it submitted (DIR/slurm/submit.json, DIR/slurm/jobs.txt), and reads
// progress back from the parts themselves, which are the truth: a job state says what Slurm did,
// a part's trials.csv says which trials exist.
#include "spot/cluster/submit.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "spot/campaign/csv.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/campaign/runner.hpp"
#include "spot/cluster/job_scripts.hpp"
#include "spot/cluster/process.hpp"
#include "spot/cluster/resources.hpp"

namespace spot::cluster {

using nlohmann::json;

namespace {

constexpr int kOk = 0, kInternal = 1, kBadInput = 2;

bool Exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string Absolute(const std::string& p) {
  if (!p.empty() && p[0] == '/') return p;
  char cwd[PATH_MAX];
  if (!::getcwd(cwd, sizeof cwd)) return p;
  std::string out = std::string(cwd) + "/" + p;
  while (out.size() > 1 && out.back() == '/') out.pop_back();
  return out;
}

bool MakeDirs(const std::string& path, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) *error = path + ": " + ec.message();
  return !ec;
}

// An exclusive lock on DIR/slurm/submit.lock for as long as this submit works on DIR, so that two
// submits (say two `--resume --scheduler local`) never run the same shard at once. The folder
// must exist. -1 when another process holds it (or it cannot be opened).
int LockCampaign(const std::string& slurm_dir) {
  const int fd = ::open((slurm_dir + "/submit.lock").c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;  // released when the process ends
}

bool WriteScript(const std::string& path, const std::string& text, std::string* error) {
  if (!campaign::WriteFileAtomic(path, text, error)) return false;
  ::chmod(path.c_str(), 0755);
  return true;
}

bool ReadJson(const std::string& path, json* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot read";
    return false;
  }
  try {
    in >> *out;
  } catch (const std::exception& e) {
    *error = path + ": " + e.what();
    return false;
  }
  return true;
}

std::string SubmitJsonPath(const std::string& dir) { return dir + "/slurm/submit.json"; }

json FlagsJson(const CampaignFlags& c) {
  return json{{"scenario_file", c.scenario_file}, {"method", c.methods}, {"obstacles", c.obstacles},
              {"trials", c.trials}, {"seed", c.seed}};
}

CampaignFlags FlagsFromJson(const json& j) {
  CampaignFlags c;
  c.scenario_file = j.value("scenario_file", "");
  c.methods = j.value("method", "");
  c.obstacles = j.value("obstacles", "");
  c.trials = j.value("trials", "");
  c.seed = j.value("seed", "");
  return c;
}

// "0-3" style list of shard indices for sbatch --array.
std::string ArrayList(const std::vector<int>& shards) {
  std::string s;
  for (std::size_t i = 0; i < shards.size();) {
    std::size_t j = i;
    while (j + 1 < shards.size() && shards[j + 1] == shards[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(shards[i]);
    if (j > i) s += "-" + std::to_string(shards[j]);
    i = j + 1;
  }
  return s;
}

// The job id of `sbatch --parsable` output ("12" or "12;cluster").
std::string ParsableId(const std::string& out) {
  std::string id = out.substr(0, out.find_first_of(";\n"));
  if (id.empty() || !std::all_of(id.begin(), id.end(), ::isdigit)) return "";
  return id;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// A client's message on one line ("a\nb" -> "a; b").
std::string OneLine(const std::string& s) {
  std::string out = Trim(s);
  for (std::size_t i = 0; (i = out.find('\n', i)) != std::string::npos;) out.replace(i, 1, "; ");
  return out;
}

// Per shard, the Slurm job id of its latest submission ("" when never submitted to Slurm); and
// the latest merge job.
struct LatestJobs {
  std::vector<std::string> shard_job;
  std::string merge_job;
};

LatestJobs Latest(const json& submit, int shards) {
  LatestJobs l;
  l.shard_job.assign(static_cast<std::size_t>(shards), "");
  for (const json& s : submit.value("submissions", json::array())) {
    // A later local or GNU parallel submission of a shard replaces its Slurm job.
    const std::string array = s.value("array_job", "");
    for (int i : s.value("shards", std::vector<int>{})) {
      if (i >= 0 && i < shards) l.shard_job[static_cast<std::size_t>(i)] = array.empty() ? "" : array + "_" + std::to_string(i);
    }
    const std::string merge = s.value("merge_job", "");
    if (!merge.empty()) l.merge_job = merge;
  }
  return l;
}

std::vector<std::string> NonEmpty(const LatestJobs& l) {
  std::vector<std::string> ids;
  for (const std::string& s : l.shard_job) {
    if (!s.empty()) ids.push_back(s);
  }
  if (!l.merge_job.empty()) ids.push_back(l.merge_job);
  return ids;
}

void AppendJobsTxt(const std::string& dir, const std::string& line) {
  std::ofstream f(dir + "/slurm/jobs.txt", std::ios::app);
  f << line << "\n";
}

// Run the merge script with bash (local scheduler); logs in DIR/slurm/logs/merge-local.*.
int RunLocalMerge(const JobLayout& l) {
  const std::string log = l.out_dir + "/slurm/logs/merge-local";
  const pid_t pid = SpawnLogged({"bash", l.out_dir + "/slurm/merge.sbatch"}, log + ".out", log + ".err");
  if (pid < 0) return kInternal;
  int status = 0;
  while (true) {
    const pid_t done = WaitAny(&status);
    if (done == pid || done < 0) break;
  }
  return status;
}

// Run `shards` as local processes, at most `concurrent` at once. Exit status per shard.
std::map<int, int> RunLocalShards(const JobLayout& l, const std::vector<int>& shards, int concurrent) {
  std::map<int, int> status;
  std::map<pid_t, int> running;
  std::size_t next = 0;
  while (next < shards.size() || !running.empty()) {
    while (next < shards.size() && static_cast<int>(running.size()) < concurrent) {
      const int i = shards[next++];
      const std::string log = l.out_dir + "/slurm/logs/local-" + std::to_string(i);
      const pid_t pid =
          SpawnLogged({"bash", l.out_dir + "/slurm/array.sbatch", std::to_string(i)}, log + ".out", log + ".err");
      if (pid < 0) {
        status[i] = 127;
        continue;
      }
      std::cerr << "spotsim: shard " << i << "/" << l.shards << " started (pid " << pid << ", log " << log
                << ".err)\n";
      running[pid] = i;
    }
    if (running.empty()) continue;
    int st = 0;
    const pid_t pid = WaitAny(&st);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    status[it->second] = st;
    std::cerr << "spotsim: shard " << it->second << "/" << l.shards << " "
              << (st == 0 ? "done" : "failed (exit " + std::to_string(st) + ")") << "\n";
    running.erase(it);
  }
  return status;
}

}  // namespace

bool IsActiveState(const std::string& state) {
  static const std::set<std::string> active = {"PENDING",     "RUNNING",   "CONFIGURING", "COMPLETING",
                                               "REQUEUED",    "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING",
                                               "SUSPENDED",   "SIGNALING", "STAGE_OUT",   "STOPPED",
                                               "RESV_DEL_HOLD"};
  return active.count(state) > 0;
}

std::map<std::string, std::string> QuerySlurmStates(const std::vector<std::string>& job_ids) {
  std::map<std::string, std::string> states;
  if (job_ids.empty() || !InPath("squeue")) return states;
  std::set<std::string> jobs;  // the job ids to ask about (array job ids for tasks)
  for (const std::string& id : job_ids) jobs.insert(id.substr(0, id.find('_')));
  auto parse = [&](const std::string& out) {
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t bar = line.find('|');
      if (bar == std::string::npos) continue;
      states[line.substr(0, bar)] = Trim(line.substr(bar + 1));
    }
  };
  std::string list;
  for (const std::string& j : jobs) list += (list.empty() ? "" : ",") + j;
  CommandResult r = RunCommand({"squeue", "-h", "-r", "-t", "all", "-j", list, "-o", "%i|%T"});
  if (r.status == 0) {
    parse(r.out);
  } else {
    // One purged id fails the whole query; ask one by one.
    for (const std::string& j : jobs) {
      r = RunCommand({"squeue", "-h", "-r", "-t", "all", "-j", j, "-o", "%i|%T"});
      if (r.status == 0) parse(r.out);
    }
  }
  std::string missing;
  for (const std::string& id : job_ids) {
    if (!states.count(id)) missing += (missing.empty() ? "" : ",") + id.substr(0, id.find('_'));
  }
  // Without accounting (accounting_storage/none) sacct fails: squeue is all there is.
  if (!missing.empty() && InPath("sacct")) {
    r = RunCommand({"sacct", "-n", "-X", "-P", "-j", missing, "-o", "JobID,State"});
    if (r.status == 0) {
      std::istringstream in(r.out);
      std::string line;
      while (std::getline(in, line)) {
        const std::size_t bar = line.find('|');
        if (bar == std::string::npos) continue;
        const std::string id = line.substr(0, bar);
        std::string state = Trim(line.substr(bar + 1));
        state = state.substr(0, state.find(' '));  // "CANCELLED by 0" -> CANCELLED
        if (!states.count(id)) states[id] = state;
      }
    }
  }
  return states;
}

std::vector<ShardProgress> CountParts(const scenario::ScenarioSpec& spec, const std::string& out_dir, int shards) {
  const std::vector<campaign::PlannedTrial> all = campaign::PlanCampaign(spec);
  std::vector<ShardProgress> out;
  for (int i = 0; i < shards; ++i) {
    ShardProgress p;
    p.shard = i;
    std::set<std::string> expected;
    for (const campaign::PlannedTrial& t : campaign::SelectShard(all, campaign::Shard{i, shards})) {
      expected.insert(campaign::TrialKeyString(t.method.name, t.obstacles, t.trial));
    }
    p.expected = static_cast<int>(expected.size());
    const std::string csv = out_dir + "/parts/" + std::to_string(i) + "/trials.csv";
    p.part_exists = Exists(csv);
    if (p.part_exists) {
      std::vector<bench::TrialRecord> rows;
      std::string e;
      long torn = 0;  // a torn last line is a trial still in flight: not done
      if (!campaign::ReadTrialsCsv(csv, &rows, &e, &torn)) {
        p.error = e;
      } else {
        std::set<std::string> seen;
        for (const bench::TrialRecord& r : rows) {
          const std::string key = campaign::TrialKeyString(r.method, r.obstacles, r.trial);
          if (r.scenario != spec.name || !expected.count(key)) ++p.unexpected;
          else if (seen.insert(key).second) ++p.done;
        }
      }
    }
    out.push_back(p);
  }
  return out;
}

int Submit(const SubmitFlags& f, const ResolveCampaignFn& resolve) {
  std::vector<std::string> errors;
  JobLayout l;
  const std::string& sched = f.scheduler;
  if (sched != "slurm" && sched != "local" && sched != "parallel") {
    errors.push_back("spotsim: error: --scheduler '" + sched + "': expected slurm, local or parallel");
  }
  std::string e;
  if (!(e = ParseShardCount(f.shards, &l.shards)).empty()) errors.push_back(e);
  if (!(e = ParseCpusPerTask(f.cpus_per_task, &l.cpus_per_task)).empty()) errors.push_back(e);
  const long cores = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  l.concurrent = std::max(1, static_cast<int>(cores) / std::max(1, l.cpus_per_task));
  if (!f.concurrent.empty()) {
    if (sched == "slurm") errors.push_back("spotsim: error: --concurrent applies to --scheduler local and parallel; Slurm decides how many tasks run");
    else if (!(e = ParseConcurrent(f.concurrent, &l.concurrent)).empty()) errors.push_back(e);
  }
  long long seconds = 0, megabytes = 0;
  auto slurm_only = [&](const std::string& flag, const std::string& value) {
    if (!value.empty() && sched != "slurm") {
      errors.push_back("spotsim: error: " + flag + " applies to --scheduler slurm only (here: " + sched + ")");
      return false;
    }
    return !value.empty();
  };
  if (slurm_only("--partition", f.partition) && !(e = CheckPartition(f.partition)).empty()) errors.push_back(e);
  if (slurm_only("--time", f.time) && !(e = ParseWallTime(f.time, &seconds)).empty()) errors.push_back(e);
  if (slurm_only("--mem", f.mem) && !(e = ParseMemory(f.mem, &megabytes)).empty()) errors.push_back(e);
  if (f.out.empty()) errors.push_back("spotsim: error: --out: an output folder is required");
  if (sched == "slurm" && !f.dry_run && !InPath("sbatch")) {
    errors.push_back("spotsim: error: sbatch not found in PATH (no Slurm client here): use --dry-run to only write "
                     "the scripts, or --scheduler local");
  }
  scenario::ScenarioSpec spec;
  const bool campaign_ok = resolve(f.campaign, &spec);
  for (const std::string& m : errors) std::cerr << m << "\n";
  if (!campaign_ok || !errors.empty()) return kBadInput;

  const std::vector<campaign::PlannedTrial> all = campaign::PlanCampaign(spec);
  if (all.empty()) {
    std::cerr << "spotsim: error: the campaign has no trial\n";
    return kBadInput;
  }
  if (static_cast<std::size_t>(l.shards) > all.size()) {
    std::cerr << "spotsim: error: --shards " << l.shards << ": the campaign has only " << all.size()
              << " trials; a shard would be empty\n";
    return kBadInput;
  }
  if (!campaign::CheckWorlds(spec, all, &errors)) {
    for (const std::string& m : errors) std::cerr << m << "\n";
    return kBadInput;
  }
  l.spotsim = SelfExecutable();
  char resolved[PATH_MAX];
  l.scenario_file = ::realpath(f.campaign.scenario_file.c_str(), resolved) ? resolved : Absolute(f.campaign.scenario_file);
  l.methods = f.campaign.methods;
  l.obstacles = f.campaign.obstacles;
  l.trials = f.campaign.trials;
  l.seed = f.campaign.seed;
  l.out_dir = Absolute(f.out);
  l.name = spec.name;
  l.partition = f.partition;
  l.time = f.time;
  l.mem = f.mem;
  CampaignFlags recorded = f.campaign;
  recorded.scenario_file = l.scenario_file;

  // The state of DIR: a fresh folder, an earlier dry run, or a campaign to resume.
  const std::string submit_json = SubmitJsonPath(l.out_dir);
  json previous;
  const bool have_previous = Exists(submit_json);
  if (have_previous && !ReadJson(submit_json, &previous, &e)) {
    std::cerr << "spotsim: error: " << e << "\n";
    return kBadInput;
  }
  const bool submitted_before = have_previous && !previous.value("submissions", json::array()).empty();
  auto busy = [&] {
    std::cerr << "spotsim: error: another `spotsim submit` is working on " << l.out_dir << " (" << l.out_dir
              << "/slurm/submit.lock); wait for it to end\n";
    return kBadInput;
  };
  if (have_previous && LockCampaign(l.out_dir + "/slurm") < 0) return busy();
  if (f.resume) {
    if (!have_previous) {
      std::cerr << "spotsim: error: --resume: " << submit_json << " does not exist (nothing was submitted into "
                << l.out_dir << ")\n";
      return kBadInput;
    }
    const json was = previous.value("campaign_flags", json::object());
    const json now = FlagsJson(recorded);
    std::string diff;
    for (const auto& [k, v] : now.items()) {
      if (was.value(k, "") != v.get<std::string>()) {
        diff += " " + (k == "scenario_file" ? std::string("--scenario") : "--" + k) + " '" + v.get<std::string>() +
                "' (submitted: '" + was.value(k, "") + "')";
      }
    }
    if (previous.value("shards", 0) != l.shards) {
      diff += " --shards " + std::to_string(l.shards) + " (submitted: " + std::to_string(previous.value("shards", 0)) + ")";
    }
    if (!diff.empty()) {
      std::cerr << "spotsim: error: --resume must continue the same campaign; these differ from " << submit_json
                << ":" << diff << "\n";
      return kBadInput;
    }
  } else if (submitted_before) {
    std::cerr << "spotsim: error: " << l.out_dir << " already holds a submitted campaign (" << submit_json
              << "); pass --resume to complete it or choose another --out\n";
    return kBadInput;
  } else if (!have_previous && (Exists(l.out_dir + "/trials.csv") || Exists(l.out_dir + "/parts"))) {
    std::cerr << "spotsim: error: " << l.out_dir << " already holds results (trials.csv or parts/); choose another --out\n";
    return kBadInput;
  }

  // Which shards to (re)run.
  std::vector<int> todo;
  std::string previous_merge_active;
  if (f.resume) {
    if (sched == "slurm" && !f.dry_run) {
      const LatestJobs latest = Latest(previous, l.shards);
      const std::map<std::string, std::string> states = QuerySlurmStates(NonEmpty(latest));
      std::string active;
      for (const std::string& id : latest.shard_job) {
        auto it = states.find(id);
        if (!id.empty() && it != states.end() && IsActiveState(it->second)) active += " " + id + " (" + it->second + ")";
      }
      if (!active.empty()) {
        std::cerr << "spotsim: error: --resume: tasks of the earlier submission are still queued or running:" << active
                  << "; wait for them (spotsim status " << l.out_dir << " --wait) or scancel them first\n";
        return kBadInput;
      }
      auto m = states.find(latest.merge_job);
      if (!latest.merge_job.empty() && m != states.end() && IsActiveState(m->second)) previous_merge_active = latest.merge_job;
    }
    for (const ShardProgress& p : CountParts(spec, l.out_dir, l.shards)) {
      if (!p.error.empty() || p.unexpected > 0) {
        std::cerr << "spotsim: error: part " << p.shard << ": "
                  << (p.error.empty() ? std::to_string(p.unexpected) + " rows do not belong to this shard" : p.error)
                  << "\n";
        return kBadInput;
      }
      if (!p.complete()) todo.push_back(p.shard);
    }
    const bool merged = Exists(l.out_dir + "/trials.csv");
    if (!todo.empty() && merged) {
      std::cerr << "spotsim: error: " << l.out_dir << "/trials.csv exists but " << todo.size()
                << " shards are incomplete: remove the stale merge first\n";
      return kBadInput;
    }
    if (todo.empty() && (merged || !previous_merge_active.empty())) {
      std::cout << "nothing to resubmit: all " << l.shards << " shards are complete and "
                << (merged ? l.out_dir + "/trials.csv is merged" : "merge job " + previous_merge_active + " is queued")
                << "\n";
      return kOk;
    }
  } else {
    for (int i = 0; i < l.shards; ++i) todo.push_back(i);
  }

  const std::string array_text = ArrayScript(l);
  const std::string merge_text = MergeScript(l);
  // Ask the controller before writing: a partition that does not exist, a limit above the
  // partition's, memory no node has. --test-only submits nothing.
  if (sched == "slurm" && !f.dry_run) {
    for (const auto& [what, text] : {std::pair<const char*, const std::string*>{"array", &array_text}, {"merge", &merge_text}}) {
      const CommandResult r = RunCommand({"sbatch", "--test-only"}, *text);
      if (r.status != 0) {
        std::cerr << "spotsim: error: Slurm rejects the " << what << " job (sbatch --test-only): " << OneLine(r.err + r.out)
                  << "\n";
        return kBadInput;
      }
    }
  }

  // Everything is checked: write.
  const std::string sdir = l.out_dir + "/slurm";
  if (!MakeDirs(sdir + "/logs", &e) || (!f.dry_run && !MakeDirs(l.out_dir + "/parts", &e)) ||
      !WriteScript(sdir + "/array.sbatch", array_text, &e) || !WriteScript(sdir + "/merge.sbatch", merge_text, &e)) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kInternal;
  }
  if (!have_previous && LockCampaign(sdir) < 0) return busy();
  if (sched == "parallel" &&
      (!campaign::WriteFileAtomic(sdir + "/jobs.parallel", ParallelJobList(l, todo), &e) ||
       !WriteScript(sdir + "/parallel.sh", ParallelRunner(l), &e))) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kInternal;
  }
  json doc = have_previous ? previous : json::object();
  if (!submitted_before) doc["submissions"] = json::array();
  doc["tool"] = "spotsim submit";
  doc["out"] = l.out_dir;
  doc["spotsim"] = l.spotsim;
  doc["campaign_flags"] = FlagsJson(recorded);
  json methods = json::array();
  for (const scenario::MethodSpec& m : spec.campaign.methods) methods.push_back(m.name);
  doc["campaign"] = {{"scenario", spec.name}, {"methods", methods}, {"obstacles", spec.obstacles.counts},
                     {"trials", spec.campaign.trials}, {"seed", spec.campaign.seed}, {"trials_total", all.size()}};
  doc["shards"] = l.shards;
  std::vector<int> expected;
  for (int i = 0; i < l.shards; ++i) {
    expected.push_back(static_cast<int>(campaign::SelectShard(all, campaign::Shard{i, l.shards}).size()));
  }
  doc["expected_per_shard"] = expected;
  json sub = {{"utc", campaign::UtcNow()},
              {"argv", f.argv},
              {"scheduler", sched},
              {"resume", f.resume},
              {"dry_run", f.dry_run},
              {"shards", todo},
              {"cpus_per_task", l.cpus_per_task},
              {"partition", f.partition.empty() ? json(nullptr) : json(f.partition)},
              {"time", f.time.empty() ? json(nullptr) : json(f.time)},
              {"time_s", f.time.empty() ? json(nullptr) : json(seconds)},
              {"mem", f.mem.empty() ? json(nullptr) : json(f.mem)},
              {"mem_mb", f.mem.empty() ? json(nullptr) : json(megabytes)},
              {"concurrent", sched == "slurm" ? json(nullptr) : json(l.concurrent)},
              {"git_revision", campaign::GitRevision()},
              {"host", campaign::HostName()}};
  doc["scheduler"] = sched;
  auto save = [&](const json& s) {
    json d = doc;
    if (!f.dry_run) d["submissions"].push_back(s);
    else d["dry_run"] = s;
    return campaign::WriteFileAtomic(submit_json, d.dump(2) + "\n", &e);
  };
  if (!save(sub)) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kInternal;
  }
  if (f.dry_run) {
    std::cerr << "spotsim: dry run: wrote " << sdir << "/array.sbatch and " << sdir << "/merge.sbatch (" << todo.size()
              << " shards); nothing submitted\n";
    return kOk;
  }

  if (sched == "parallel") {
    std::cerr << "spotsim: wrote " << sdir << "/jobs.parallel (" << todo.size() << " shards); run them with\n"
              << "  bash " << sdir << "/parallel.sh    # SPOT_SSHLOGINFILE=FILE for remote machines\n";
    std::cout << sdir << "/jobs.parallel\n";
    return kOk;
  }

  if (sched == "local") {
    const std::map<int, int> status = RunLocalShards(l, todo, l.concurrent);
    json exits = json::object();
    int failed = 0;
    for (const auto& [i, st] : status) {
      exits[std::to_string(i)] = st;
      if (st != 0) ++failed;
    }
    sub["local_exit"] = exits;
    if (failed == 0) {
      const int rc = RunLocalMerge(l);
      sub["local_merge_exit"] = rc;
      if (rc != 0) failed = -1;
    }
    save(sub);
    if (failed > 0) {
      std::cerr << "spotsim: error: " << failed << " shards failed (logs in " << sdir
                << "/logs/); `spotsim submit ... --resume --scheduler local` runs them again\n";
      return kInternal;
    }
    if (failed < 0) {
      std::cerr << "spotsim: error: the merge failed (" << sdir << "/logs/merge-local.err)\n";
      return kInternal;
    }
    std::cerr << "spotsim: " << todo.size() << " shards run and merged into " << l.out_dir << "/trials.csv\n";
    return kOk;
  }

  // Slurm: the array (only the shards to run), then the merge once every task succeeded.
  std::string array_id;
  if (!todo.empty()) {
    std::vector<std::string> cmd = {"sbatch", "--parsable"};
    if (f.resume) cmd.push_back("--array=" + ArrayList(todo));
    cmd.push_back(sdir + "/array.sbatch");
    const CommandResult r = RunCommand(cmd);
    array_id = ParsableId(r.out);
    if (r.status != 0 || array_id.empty()) {
      std::cerr << "spotsim: error: sbatch of the array failed: " << OneLine(r.err + r.out) << "\n";
      return kInternal;
    }
    sub["array_job"] = array_id;
    AppendJobsTxt(l.out_dir, "array " + array_id + " " + ArrayList(todo));
    std::cout << "array " << array_id << " " << ArrayList(todo) << "\n";
  }
  if (!previous_merge_active.empty()) {
    RunCommand({"scancel", previous_merge_active});  // it waits on the old array; replaced below
  }
  std::vector<std::string> cmd = {"sbatch", "--parsable"};
  if (!array_id.empty()) {
    cmd.push_back("--dependency=afterok:" + array_id);
    cmd.push_back("--kill-on-invalid-dep=yes");  // a failed task cancels the merge instead of parking it
  }
  cmd.push_back(sdir + "/merge.sbatch");
  const CommandResult r = RunCommand(cmd);
  const std::string merge_id = ParsableId(r.out);
  if (r.status != 0 || merge_id.empty()) {
    std::cerr << "spotsim: error: sbatch of the merge failed: " << OneLine(r.err + r.out) << "\n";
    if (!array_id.empty()) {
      RunCommand({"scancel", array_id});
      std::cerr << "spotsim: cancelled array job " << array_id << "\n";
    }
    return kInternal;
  }
  sub["merge_job"] = merge_id;
  AppendJobsTxt(l.out_dir, "merge " + merge_id + (array_id.empty() ? "" : " afterok:" + array_id));
  std::cout << "merge " << merge_id << (array_id.empty() ? "" : " afterok:" + array_id) << "\n";
  if (!save(sub)) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kInternal;
  }
  return kOk;
}

int Status(const StatusFlags& f, const ResolveCampaignFn& resolve) {
  const std::string dir = Absolute(f.dir);
  json doc;
  std::string e;
  if (!Exists(SubmitJsonPath(dir))) {
    std::cerr << "spotsim: error: " << SubmitJsonPath(dir) << " does not exist: " << dir
              << " is not a campaign made by `spotsim submit`\n";
    return kBadInput;
  }
  if (!ReadJson(SubmitJsonPath(dir), &doc, &e)) {
    std::cerr << "spotsim: error: " << e << "\n";
    return kBadInput;
  }
  double timeout_s = -1;
  if (!f.timeout_s.empty()) {
    char* end = nullptr;
    timeout_s = std::strtod(f.timeout_s.c_str(), &end);
    if (*end != '\0' || !(timeout_s >= 0)) {
      std::cerr << "spotsim: error: --timeout-s '" << f.timeout_s << "': expected seconds >= 0\n";
      return kBadInput;
    }
  }
  scenario::ScenarioSpec spec;
  if (!resolve(FlagsFromJson(doc.value("campaign_flags", json::object())), &spec)) return kBadInput;
  const int shards = doc.value("shards", 0);
  if (shards < 1) {
    std::cerr << "spotsim: error: " << SubmitJsonPath(dir) << ": no shard count\n";
    return kBadInput;
  }
  const LatestJobs latest = Latest(doc, shards);
  std::map<std::string, std::string> states = QuerySlurmStates(NonEmpty(latest));
  const auto t0 = std::chrono::steady_clock::now();
  auto any_active = [&] {
    for (const std::string& id : NonEmpty(latest)) {
      auto it = states.find(id);
      if (it != states.end() && IsActiveState(it->second)) return true;
    }
    return false;
  };
  bool timed_out = false;
  while (f.wait && any_active()) {
    if (timeout_s >= 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
    states = QuerySlurmStates(NonEmpty(latest));
  }

  // Local runs: the exit status recorded per shard.
  std::map<int, int> local_exit;
  int local_merge = INT_MIN;
  for (const json& s : doc.value("submissions", json::array())) {
    for (int i : s.value("shards", std::vector<int>{})) local_exit.erase(i);
    if (s.contains("local_exit")) {
      for (const auto& [k, v] : s["local_exit"].items()) local_exit[std::stoi(k)] = v.get<int>();
    }
    if (s.contains("local_merge_exit")) local_merge = s["local_merge_exit"].get<int>();
  }

  const std::vector<ShardProgress> parts = CountParts(spec, dir, shards);
  const std::vector<int> recorded = doc.value("expected_per_shard", std::vector<int>{});
  for (const ShardProgress& p : parts) {
    if (recorded.size() == parts.size() && recorded[static_cast<std::size_t>(p.shard)] != p.expected) {
      std::cerr << "spotsim: warning: shard " << p.shard << " now expects " << p.expected << " trials but "
                << recorded[static_cast<std::size_t>(p.shard)] << " when submitted: the scenario file "
                << doc["campaign_flags"].value("scenario_file", "") << " changed since\n";
    }
  }
  int done = 0, expected = 0, incomplete = 0;
  std::printf("campaign %s: scenario '%s', %d shards, scheduler %s\n", dir.c_str(), spec.name.c_str(), shards,
              doc.value("scheduler", "?").c_str());
  std::printf("%-6s %-15s %-9s %s\n", "shard", "trials", "part", "state");
  for (const ShardProgress& p : parts) {
    done += p.done;
    expected += p.expected;
    if (!p.complete()) ++incomplete;
    std::string state = "-";
    const std::string& id = latest.shard_job[static_cast<std::size_t>(p.shard)];
    if (!id.empty()) {
      auto it = states.find(id);
      state = (it != states.end() ? it->second : std::string("unknown (not in squeue)")) + " (job " + id + ")";
    } else if (local_exit.count(p.shard)) {
      state = "local, exit " + std::to_string(local_exit[p.shard]);
    }
    std::string part = p.complete() ? "complete" : (p.part_exists ? "incomplete" : "missing");
    if (!p.error.empty()) part = "unreadable";
    if (p.unexpected > 0) part = "foreign rows";
    std::printf("%-6d %-15s %-9s %s\n", p.shard, (std::to_string(p.done) + "/" + std::to_string(p.expected)).c_str(),
                part.c_str(), state.c_str());
    if (!p.error.empty()) std::printf("       %s\n", p.error.c_str());
  }
  std::string merge_state = "-";
  if (!latest.merge_job.empty()) {
    auto it = states.find(latest.merge_job);
    merge_state = (it != states.end() ? it->second : std::string("unknown (not in squeue)")) + " (job " + latest.merge_job + ")";
  } else if (local_merge != INT_MIN) {
    merge_state = "local, exit " + std::to_string(local_merge);
  }
  const bool merged = Exists(dir + "/trials.csv");
  std::printf("merge: %s; %s/trials.csv %s\n", merge_state.c_str(), dir.c_str(), merged ? "written" : "not written");
  std::printf("total: %d/%d trials, %d of %d shards incomplete%s\n", done, expected, incomplete, shards,
              incomplete > 0 && !any_active() ? " (spotsim submit ... --resume completes them)" : "");
  std::fflush(stdout);
  if (timed_out) {
    std::cerr << "spotsim: error: --wait: jobs still active after " << f.timeout_s << " s\n";
    return kInternal;
  }
  return kOk;
}

}  // namespace spot::cluster
