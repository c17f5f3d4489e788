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
#include <cmath>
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

#include "spot/campaign/output_lock.hpp"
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
  static campaign::OutputLock lock;  // the shared one-writer lock (bench/campaign), held until exit
  std::string e;
  return lock.Acquire(slurm_dir, &e, "submit.lock") == campaign::OutputLock::Status::kHeld ? 0 : -1;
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
              {"trials", c.trials}, {"seed", c.seed}, {"trace", c.trace}, {"watchdog_s", c.watchdog_s},
              {"no_isolate", c.no_isolate}, {"plugins", c.plugins}};
}

CampaignFlags FlagsFromJson(const json& j) {
  CampaignFlags c;
  c.scenario_file = j.value("scenario_file", "");
  c.methods = j.value("method", "");
  c.obstacles = j.value("obstacles", "");
  c.trials = j.value("trials", "");
  c.seed = j.value("seed", "");
  c.trace = j.value("trace", "");
  c.watchdog_s = j.value("watchdog_s", "");
  c.no_isolate = j.value("no_isolate", "");
  c.plugins = j.value("plugins", "");
  return c;
}

// A recorded string value ("" for null or absent).
std::string RecordedText(const json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

// --resume: every flag left empty taken from DIR/slurm/submit.json (the campaign flags and shard
// count from the campaign's record, the scheduler and resources from its latest submission), then
// the defaults (slurm, 1 CPU). A missing or unreadable submit.json leaves the flags as they are
// (CheckCampaignFolder says what is wrong).
void FillFromSubmitJson(SubmitFlags* f) {
  json doc;
  std::string e;
  const std::string path = f->out + "/slurm/submit.json";
  if (f->resume && !f->out.empty() && Exists(path) && ReadJson(path, &doc, &e)) {
    const CampaignFlags was = FlagsFromJson(doc.value("campaign_flags", json::object()));
    CampaignFlags& c = f->campaign;
    const std::vector<std::pair<std::string*, const std::string*>> campaign_flags = {
        {&c.scenario_file, &was.scenario_file}, {&c.methods, &was.methods}, {&c.obstacles, &was.obstacles},
        {&c.trials, &was.trials},               {&c.seed, &was.seed},       {&c.trace, &was.trace},
        {&c.watchdog_s, &was.watchdog_s},       {&c.no_isolate, &was.no_isolate},
        {&c.plugins, &was.plugins}};
    for (const auto& [now, then] : campaign_flags)
      if (now->empty()) *now = *then;
    if (f->shards.empty() && doc.contains("shards") && doc["shards"].is_number_integer())
      f->shards = std::to_string(doc["shards"].get<int>());
    const json subs = doc.value("submissions", json::array());
    const json last = !subs.empty() ? subs.back() : doc.value("dry_run", json::object());
    if (f->scheduler.empty()) f->scheduler = RecordedText(last, "scheduler");
    if (f->cpus_per_task.empty() && last.contains("cpus_per_task") && last["cpus_per_task"].is_number_integer())
      f->cpus_per_task = std::to_string(last["cpus_per_task"].get<int>());
    const std::vector<std::pair<std::string*, const char*>> resources = {
        {&f->partition, "partition"}, {&f->time, "time"}, {&f->mem, "mem"}, {&f->account, "account"}, {&f->qos, "qos"}};
    for (const auto& [now, key] : resources)
      if (now->empty()) *now = RecordedText(last, key);
    if (f->sbatch_args.empty() && last.contains("sbatch_args") && last["sbatch_args"].is_array())
      for (const json& a : last["sbatch_args"])
        if (a.is_string()) f->sbatch_args.push_back(a.get<std::string>());
  }
  if (f->scheduler.empty()) f->scheduler = "slurm";
  if (f->cpus_per_task.empty()) f->cpus_per_task = "1";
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

namespace {

// A stage's verdict: go on with the next stage, or end Submit/Status with this exit code.
constexpr int kGoOn = -1;

// Print each message on its own line on stderr.
void PrintErrors(const std::vector<std::string>& errors) {
  for (const std::string& m : errors) std::cerr << m << "\n";
}

// What Submit works out before it writes anything.
struct SubmitPlan {
  JobLayout l;
  long long seconds = 0, megabytes = 0;  // --time and --mem, parsed
  scenario::ScenarioSpec spec;
  std::vector<campaign::PlannedTrial> all;  // every trial of the campaign
  CampaignFlags recorded;                   // the campaign flags, scenario file resolved
  std::string submit_json;                  // DIR/slurm/submit.json
  json previous;                            // its content when it exists
  bool have_previous = false, submitted_before = false;
  std::vector<int> todo;               // the shards to (re)run
  std::string previous_merge_active;   // a queued merge job of the earlier submission
};

// The scheduler and resource flags into p->l, p->seconds, p->megabytes; one message per bad flag.
void ParseSchedulerFlags(const SubmitFlags& f, SubmitPlan* p, std::vector<std::string>* errors) {
  JobLayout& l = p->l;
  const std::string& sched = f.scheduler;
  if (sched != "slurm" && sched != "local" && sched != "parallel") {
    errors->push_back("spotsim: error: --scheduler '" + sched + "': expected slurm, local or parallel");
  }
  std::string e;
  if (!(e = ParseShardCount(f.shards, &l.shards)).empty()) errors->push_back(e);
  if (!(e = ParseCpusPerTask(f.cpus_per_task, &l.cpus_per_task)).empty()) errors->push_back(e);
  const long cores = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  l.concurrent = std::max(1, static_cast<int>(cores) / std::max(1, l.cpus_per_task));
  if (!f.concurrent.empty()) {
    if (sched == "slurm") errors->push_back("spotsim: error: --concurrent applies to --scheduler local and parallel; Slurm decides how many tasks run");
    else if (!(e = ParseConcurrent(f.concurrent, &l.concurrent)).empty()) errors->push_back(e);
  }
  auto slurm_only = [&](const std::string& flag, const std::string& value) {
    if (!value.empty() && sched != "slurm") {
      errors->push_back("spotsim: error: " + flag + " applies to --scheduler slurm only (here: " + sched + ")");
      return false;
    }
    return !value.empty();
  };
  if (slurm_only("--partition", f.partition) && !(e = CheckPartition(f.partition)).empty()) errors->push_back(e);
  if (slurm_only("--time", f.time) && !(e = ParseWallTime(f.time, &p->seconds)).empty()) errors->push_back(e);
  if (slurm_only("--mem", f.mem) && !(e = ParseMemory(f.mem, &p->megabytes)).empty()) errors->push_back(e);
  if (f.out.empty()) errors->push_back("spotsim: error: --out: an output folder is required");
  if (f.campaign.scenario_file.empty())
    errors->push_back("spotsim: error: --scenario is required (or --resume --out DIR, which reads it from DIR/slurm/submit.json)");
  if (slurm_only("--account", f.account) && f.account.find_first_of(" \n") != std::string::npos)
    errors->push_back("spotsim: error: --account '" + f.account + "': no spaces");
  if (slurm_only("--qos", f.qos) && f.qos.find_first_of(" \n") != std::string::npos)
    errors->push_back("spotsim: error: --qos '" + f.qos + "': no spaces");
  for (const std::string& a : f.sbatch_args)
    if (slurm_only("--sbatch-arg", a) && (a.size() < 2 || a[0] != '-' || a.find('\n') != std::string::npos))
      errors->push_back("spotsim: error: --sbatch-arg '" + a + "': expected one sbatch option, e.g. --sbatch-arg=--constraint=avx2");
  const std::string& tr = f.campaign.trace;
  if (!tr.empty() && tr != "all" && tr != "failures")
    errors->push_back("spotsim: error: --trace '" + tr + "': expected all or failures");
  if (!f.campaign.watchdog_s.empty()) {
    char* end = nullptr;
    const double w = std::strtod(f.campaign.watchdog_s.c_str(), &end);
    if (*end != '\0' || !(w >= 0) || !std::isfinite(w))
      errors->push_back("spotsim: error: --watchdog-s '" + f.campaign.watchdog_s + "': expected seconds >= 0");
  }
  if (sched == "slurm" && !f.dry_run && !InPath("sbatch")) {
    errors->push_back("spotsim: error: sbatch not found in PATH (no Slurm client here): use --dry-run to only write "
                      "the scripts, or --scheduler local");
  }
}

// Every flag, the scenario and the campaign's worlds checked (every message printed); the
// campaign planned and the layout filled. kGoOn or kBadInput.
int ResolveSubmit(const SubmitFlags& f, const ResolveCampaignFn& resolve, SubmitPlan* p) {
  std::vector<std::string> errors;
  ParseSchedulerFlags(f, p, &errors);
  const bool campaign_ok = resolve(f.campaign, &p->spec);
  PrintErrors(errors);
  if (!campaign_ok || !errors.empty()) return kBadInput;
  p->all = campaign::PlanCampaign(p->spec);
  if (p->all.empty()) {
    std::cerr << "spotsim: error: the campaign has no trial\n";
    return kBadInput;
  }
  if (static_cast<std::size_t>(p->l.shards) > p->all.size()) {
    std::cerr << "spotsim: error: --shards " << p->l.shards << ": the campaign has only " << p->all.size()
              << " trials; a shard would be empty\n";
    return kBadInput;
  }
  if (!campaign::CheckWorlds(p->spec, p->all, &errors)) {
    PrintErrors(errors);
    return kBadInput;
  }
  JobLayout& l = p->l;
  l.spotsim = SelfExecutable();
  char resolved[PATH_MAX];
  l.scenario_file = ::realpath(f.campaign.scenario_file.c_str(), resolved) ? resolved : Absolute(f.campaign.scenario_file);
  l.methods = f.campaign.methods;
  l.obstacles = f.campaign.obstacles;
  l.trials = f.campaign.trials;
  l.seed = f.campaign.seed;
  l.trace = f.campaign.trace;
  l.watchdog_s = f.campaign.watchdog_s;
  l.no_isolate = !f.campaign.no_isolate.empty();
  l.account = f.account;
  l.qos = f.qos;
  l.sbatch_args = f.sbatch_args;
  l.out_dir = Absolute(f.out);
  l.name = p->spec.name;
  l.partition = f.partition;
  l.time = f.time;
  l.mem = f.mem;
  p->recorded = f.campaign;
  p->recorded.scenario_file = l.scenario_file;
  // Plugins by absolute path: the tasks run in DIR (#SBATCH --chdir), not where submit ran.
  p->recorded.plugins.clear();
  for (std::size_t b = 0; b < f.campaign.plugins.size();) {
    std::size_t e = f.campaign.plugins.find(',', b);
    if (e == std::string::npos) e = f.campaign.plugins.size();
    const std::string path = f.campaign.plugins.substr(b, e - b);
    l.plugins.push_back(::realpath(path.c_str(), resolved) ? resolved : Absolute(path));
    p->recorded.plugins += (p->recorded.plugins.empty() ? "" : ",") + l.plugins.back();
    b = e + 1;
  }
  return kGoOn;
}

// Another submit holds DIR's lock: say so; kBadInput.
int Busy(const std::string& out_dir) {
  std::cerr << "spotsim: error: another `spotsim submit` is working on " << out_dir << " (" << out_dir
            << "/slurm/submit.lock); wait for it to end\n";
  return kBadInput;
}

// With --resume: the campaign flags and shard count that differ from the earlier submission's
// (" --trials '3' (submitted: '2')"...), "" when none does.
std::string ResumeDifferences(const SubmitPlan& p) {
  const json was = p.previous.value("campaign_flags", json::object());
  const json now = FlagsJson(p.recorded);
  std::string diff;
  for (const auto& [k, v] : now.items()) {
    if (was.value(k, "") != v.get<std::string>()) {
      diff += " " + (k == "scenario_file" ? std::string("--scenario") : "--" + k) + " '" + v.get<std::string>() +
              "' (submitted: '" + was.value(k, "") + "')";
    }
  }
  if (p.previous.value("shards", 0) != p.l.shards) {
    diff += " --shards " + std::to_string(p.l.shards) + " (submitted: " + std::to_string(p.previous.value("shards", 0)) + ")";
  }
  return diff;
}

// The state of DIR: a fresh folder, an earlier dry run, or a campaign to resume (then the same
// campaign). Locks DIR when it holds a submit.json. kGoOn or kBadInput.
int CheckCampaignFolder(const SubmitFlags& f, SubmitPlan* p) {
  const std::string& out_dir = p->l.out_dir;
  p->submit_json = SubmitJsonPath(out_dir);
  std::string e;
  p->have_previous = Exists(p->submit_json);
  if (p->have_previous && !ReadJson(p->submit_json, &p->previous, &e)) {
    std::cerr << "spotsim: error: " << e << "\n";
    return kBadInput;
  }
  p->submitted_before = p->have_previous && !p->previous.value("submissions", json::array()).empty();
  if (p->have_previous && LockCampaign(out_dir + "/slurm") < 0) return Busy(out_dir);
  if (f.resume) {
    if (!p->have_previous) {
      std::cerr << "spotsim: error: --resume: " << p->submit_json << " does not exist (nothing was submitted into "
                << out_dir << ")\n";
      return kBadInput;
    }
    const std::string diff = ResumeDifferences(*p);
    if (!diff.empty()) {
      std::cerr << "spotsim: error: --resume must continue the same campaign; these differ from " << p->submit_json
                << ":" << diff << "\n";
      return kBadInput;
    }
  } else if (p->submitted_before) {
    std::cerr << "spotsim: error: " << out_dir << " already holds a submitted campaign (" << p->submit_json
              << "); pass --resume to complete it or choose another --out\n";
    return kBadInput;
  } else if (!p->have_previous && (Exists(out_dir + "/trials.csv") || Exists(out_dir + "/parts"))) {
    std::cerr << "spotsim: error: " << out_dir << " already holds results (trials.csv or parts/); choose another --out\n";
    return kBadInput;
  }
  return kGoOn;
}

// With --resume on Slurm: refuse while a task of the earlier submission is queued or running;
// note its merge job when that one still is. kGoOn or kBadInput.
int CheckEarlierJobsEnded(SubmitPlan* p) {
  const LatestJobs latest = Latest(p->previous, p->l.shards);
  const std::map<std::string, std::string> states = QuerySlurmStates(NonEmpty(latest));
  std::string active;
  for (const std::string& id : latest.shard_job) {
    auto it = states.find(id);
    if (!id.empty() && it != states.end() && IsActiveState(it->second)) active += " " + id + " (" + it->second + ")";
  }
  if (!active.empty()) {
    std::cerr << "spotsim: error: --resume: tasks of the earlier submission are still queued or running:" << active
              << "; wait for them (spotsim status " << p->l.out_dir << " --wait) or scancel them first\n";
    return kBadInput;
  }
  auto m = states.find(latest.merge_job);
  if (!latest.merge_job.empty() && m != states.end() && IsActiveState(m->second)) p->previous_merge_active = latest.merge_job;
  return kGoOn;
}

// Which shards to (re)run into p->todo: all of them, or with --resume those whose part is
// incomplete. kGoOn, kBadInput, or kOk when there is nothing to resubmit.
int ChooseShards(const SubmitFlags& f, SubmitPlan* p) {
  const JobLayout& l = p->l;
  if (!f.resume) {
    for (int i = 0; i < l.shards; ++i) p->todo.push_back(i);
    return kGoOn;
  }
  if (f.scheduler == "slurm" && !f.dry_run) {
    if (const int rc = CheckEarlierJobsEnded(p); rc != kGoOn) return rc;
  }
  for (const ShardProgress& sp : CountParts(p->spec, l.out_dir, l.shards)) {
    if (!sp.error.empty() || sp.unexpected > 0) {
      std::cerr << "spotsim: error: part " << sp.shard << ": "
                << (sp.error.empty() ? std::to_string(sp.unexpected) + " rows do not belong to this shard" : sp.error)
                << "\n";
      return kBadInput;
    }
    if (!sp.complete()) p->todo.push_back(sp.shard);
  }
  const bool merged = Exists(l.out_dir + "/trials.csv");
  if (!p->todo.empty() && merged) {
    std::cerr << "spotsim: error: " << l.out_dir << "/trials.csv exists but " << p->todo.size()
              << " shards are incomplete: remove the stale merge first\n";
    return kBadInput;
  }
  if (p->todo.empty() && (merged || !p->previous_merge_active.empty())) {
    std::cout << "nothing to resubmit: all " << l.shards << " shards are complete and "
              << (merged ? l.out_dir + "/trials.csv is merged" : "merge job " + p->previous_merge_active + " is queued")
              << "\n";
    return kOk;
  }
  return kGoOn;
}

// Ask the controller before writing: a partition that does not exist, a limit above the
// partition's, memory no node has. --test-only submits nothing. kGoOn or kBadInput.
int TestWithSlurm(const std::string& array_text, const std::string& merge_text) {
  for (const auto& [what, text] : {std::pair<const char*, const std::string*>{"array", &array_text}, {"merge", &merge_text}}) {
    const CommandResult r = RunCommand({"sbatch", "--test-only"}, *text);
    if (r.status != 0) {
      std::cerr << "spotsim: error: Slurm rejects the " << what << " job (sbatch --test-only): " << OneLine(r.err + r.out)
                << "\n";
      return kBadInput;
    }
  }
  return kGoOn;
}

// DIR/slurm/ with the scripts (and DIR/parts/ unless a dry run); locks a fresh DIR. kGoOn,
// kBadInput (busy) or kInternal.
int WriteJobScripts(const SubmitFlags& f, const SubmitPlan& p, const std::string& array_text,
                    const std::string& merge_text) {
  const JobLayout& l = p.l;
  const std::string sdir = l.out_dir + "/slurm";
  std::string e;
  if (!MakeDirs(sdir + "/logs", &e) || (!f.dry_run && !MakeDirs(l.out_dir + "/parts", &e)) ||
      !WriteScript(sdir + "/array.sbatch", array_text, &e) || !WriteScript(sdir + "/merge.sbatch", merge_text, &e)) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kInternal;
  }
  if (!p.have_previous && LockCampaign(sdir) < 0) return Busy(l.out_dir);
  if (f.scheduler == "parallel" &&
      (!campaign::WriteFileAtomic(sdir + "/jobs.parallel", ParallelJobList(l, p.todo), &e) ||
       !WriteScript(sdir + "/parallel.sh", ParallelRunner(l), &e))) {
    std::cerr << "spotsim: internal error: " << e << "\n";
    return kInternal;
  }
  return kGoOn;
}

// submit.json without this submission: the campaign and its shards (the earlier content kept).
json CampaignDoc(const SubmitPlan& p) {
  const JobLayout& l = p.l;
  json doc = p.have_previous ? p.previous : json::object();
  if (!p.submitted_before) doc["submissions"] = json::array();
  doc["tool"] = "spotsim submit";
  doc["out"] = l.out_dir;
  doc["spotsim"] = l.spotsim;
  doc["campaign_flags"] = FlagsJson(p.recorded);
  json methods = json::array();
  for (const scenario::MethodSpec& m : p.spec.campaign.methods) methods.push_back(m.name);
  doc["campaign"] = {{"scenario", p.spec.name}, {"methods", methods}, {"obstacles", p.spec.obstacles.counts},
                     {"trials", p.spec.campaign.trials}, {"seed", p.spec.campaign.seed}, {"trials_total", p.all.size()}};
  doc["shards"] = l.shards;
  std::vector<int> expected;
  for (int i = 0; i < l.shards; ++i) {
    expected.push_back(static_cast<int>(campaign::SelectShard(p.all, campaign::Shard{i, l.shards}).size()));
  }
  doc["expected_per_shard"] = expected;
  return doc;
}

// This submission's record (jobs and exit statuses are added as they become known).
json SubmissionRecord(const SubmitFlags& f, const SubmitPlan& p) {
  const std::string& sched = f.scheduler;
  return {{"utc", campaign::UtcNow()},
          {"argv", f.argv},
          {"scheduler", sched},
          {"resume", f.resume},
          {"dry_run", f.dry_run},
          {"shards", p.todo},
          {"cpus_per_task", p.l.cpus_per_task},
          {"partition", f.partition.empty() ? json(nullptr) : json(f.partition)},
          {"time", f.time.empty() ? json(nullptr) : json(f.time)},
          {"time_s", f.time.empty() ? json(nullptr) : json(p.seconds)},
          {"mem", f.mem.empty() ? json(nullptr) : json(f.mem)},
          {"mem_mb", f.mem.empty() ? json(nullptr) : json(p.megabytes)},
          {"account", f.account.empty() ? json(nullptr) : json(f.account)},
          {"qos", f.qos.empty() ? json(nullptr) : json(f.qos)},
          {"sbatch_args", f.sbatch_args},
          {"concurrent", sched == "slurm" ? json(nullptr) : json(p.l.concurrent)},
          {"git_revision", campaign::GitRevision()},
          {"host", campaign::HostName()}};
}

// Writes submit.json: doc with this submission appended (a dry run: as "dry_run").
struct SubmitJsonWriter {
  const json& doc;
  const std::string& path;
  bool dry_run;
  bool save(const json& sub, std::string* error) const {
    json d = doc;
    if (!dry_run) d["submissions"].push_back(sub);
    else d["dry_run"] = sub;
    return campaign::WriteFileAtomic(path, d.dump(2) + "\n", error);
  }
  // save, printing an internal error when it fails.
  bool save_or_say(const json& sub) const {
    std::string e;
    if (save(sub, &e)) return true;
    std::cerr << "spotsim: internal error: " << e << "\n";
    return false;
  }
};

// Local scheduler: run the shards here, then the merge when all succeeded; their exit statuses
// go into the submission record.
int RunLocally(const SubmitPlan& p, json* sub, const SubmitJsonWriter& out) {
  const JobLayout& l = p.l;
  const std::string sdir = l.out_dir + "/slurm";
  const std::map<int, int> status = RunLocalShards(l, p.todo, l.concurrent);
  json exits = json::object();
  int failed = 0;
  for (const auto& [i, st] : status) {
    exits[std::to_string(i)] = st;
    if (st != 0) ++failed;
  }
  (*sub)["local_exit"] = exits;
  if (failed == 0) {
    const int rc = RunLocalMerge(l);
    (*sub)["local_merge_exit"] = rc;
    if (rc != 0) failed = -1;
  }
  std::string e;
  out.save(*sub, &e);  // the exit statuses are a record only: the run's outcome stands either way
  if (failed > 0) {
    std::cerr << "spotsim: error: " << failed << " shards failed (logs in " << sdir
              << "/logs/); `spotsim submit ... --resume --scheduler local` runs them again\n";
    return kInternal;
  }
  if (failed < 0) {
    std::cerr << "spotsim: error: the merge failed (" << sdir << "/logs/merge-local.err)\n";
    return kInternal;
  }
  std::cerr << "spotsim: " << p.todo.size() << " shards run and merged into " << l.out_dir << "/trials.csv\n";
  return kOk;
}

// `sbatch --parsable` of cmd: the job id, or "" with the client's message printed.
std::string Sbatch(const std::vector<std::string>& cmd, const char* what) {
  const CommandResult r = RunCommand(cmd);
  const std::string id = ParsableId(r.out);
  if (r.status != 0 || id.empty()) {
    std::cerr << "spotsim: error: sbatch of the " << what << " failed: " << OneLine(r.err + r.out) << "\n";
    return "";
  }
  return id;
}

// Slurm: the array (only the shards to run), then the merge once every task succeeded.
int SubmitToSlurm(const SubmitFlags& f, const SubmitPlan& p, json* sub, const SubmitJsonWriter& out) {
  const std::string sdir = p.l.out_dir + "/slurm";
  std::string array_id;
  if (!p.todo.empty()) {
    std::vector<std::string> cmd = {"sbatch", "--parsable"};
    if (f.resume) cmd.push_back("--array=" + ArrayList(p.todo));
    cmd.push_back(sdir + "/array.sbatch");
    array_id = Sbatch(cmd, "array");
    if (array_id.empty()) return kInternal;
    (*sub)["array_job"] = array_id;
    AppendJobsTxt(p.l.out_dir, "array " + array_id + " " + ArrayList(p.todo));
    std::cout << "array " << array_id << " " << ArrayList(p.todo) << "\n";
  }
  if (!p.previous_merge_active.empty()) {
    RunCommand({"scancel", p.previous_merge_active});  // it waits on the old array; replaced below
  }
  std::vector<std::string> cmd = {"sbatch", "--parsable"};
  if (!array_id.empty()) {
    cmd.push_back("--dependency=afterok:" + array_id);
    cmd.push_back("--kill-on-invalid-dep=yes");  // a failed task cancels the merge instead of parking it
  }
  cmd.push_back(sdir + "/merge.sbatch");
  const std::string merge_id = Sbatch(cmd, "merge");
  if (merge_id.empty()) {
    if (!array_id.empty()) {
      RunCommand({"scancel", array_id});
      std::cerr << "spotsim: cancelled array job " << array_id << "\n";
    }
    return kInternal;
  }
  (*sub)["merge_job"] = merge_id;
  AppendJobsTxt(p.l.out_dir, "merge " + merge_id + (array_id.empty() ? "" : " afterok:" + array_id));
  std::cout << "merge " << merge_id << (array_id.empty() ? "" : " afterok:" + array_id) << "\n";
  return out.save_or_say(*sub) ? kOk : kInternal;
}

}  // namespace

int Submit(const SubmitFlags& typed, const ResolveCampaignFn& resolve) {
  SubmitFlags f = typed;
  FillFromSubmitJson(&f);
  SubmitPlan p;
  if (const int rc = ResolveSubmit(f, resolve, &p); rc != kGoOn) return rc;
  if (const int rc = CheckCampaignFolder(f, &p); rc != kGoOn) return rc;
  if (const int rc = ChooseShards(f, &p); rc != kGoOn) return rc;
  const std::string array_text = ArrayScript(p.l);
  const std::string merge_text = MergeScript(p.l);
  if (f.scheduler == "slurm" && !f.dry_run) {
    if (const int rc = TestWithSlurm(array_text, merge_text); rc != kGoOn) return rc;
  }

  // Everything is checked: write.
  if (const int rc = WriteJobScripts(f, p, array_text, merge_text); rc != kGoOn) return rc;
  json doc = CampaignDoc(p);
  json sub = SubmissionRecord(f, p);
  doc["scheduler"] = f.scheduler;
  const SubmitJsonWriter out{doc, p.submit_json, f.dry_run};
  if (!out.save_or_say(sub)) return kInternal;
  const std::string sdir = p.l.out_dir + "/slurm";
  if (f.dry_run) {
    std::cerr << "spotsim: dry run: wrote " << sdir << "/array.sbatch and " << sdir << "/merge.sbatch ("
              << p.todo.size() << " shards); nothing submitted\n";
    return kOk;
  }
  if (f.scheduler == "parallel") {
    std::cerr << "spotsim: wrote " << sdir << "/jobs.parallel (" << p.todo.size() << " shards); run them with\n"
              << "  bash " << sdir << "/parallel.sh    # SPOT_SSHLOGINFILE=FILE for remote machines\n";
    std::cout << sdir << "/jobs.parallel\n";
    return kOk;
  }
  if (f.scheduler == "local") return RunLocally(p, &sub, out);
  return SubmitToSlurm(f, p, &sub, out);
}

namespace {

// The latest job ids of a campaign and their Slurm states.
struct JobStates {
  LatestJobs latest;
  std::map<std::string, std::string> states;
  void query() { states = QuerySlurmStates(NonEmpty(latest)); }
  bool any_active() const {
    for (const std::string& id : NonEmpty(latest)) {
      auto it = states.find(id);
      if (it != states.end() && IsActiveState(it->second)) return true;
    }
    return false;
  }
  // "RUNNING (job 12_3)"; "unknown (not in squeue)" for a state neither squeue nor sacct knows.
  std::string describe(const std::string& id) const {
    auto it = states.find(id);
    return (it != states.end() ? it->second : std::string("unknown (not in squeue)")) + " (job " + id + ")";
  }
};

// DIR/slurm/submit.json read, --timeout-s parsed (-1: none), the campaign resolved, the shard
// count read. kGoOn or kBadInput.
int LoadStatus(const StatusFlags& f, const ResolveCampaignFn& resolve, const std::string& dir, json* doc,
               double* timeout_s, scenario::ScenarioSpec* spec, int* shards) {
  std::string e;
  if (!Exists(SubmitJsonPath(dir))) {
    std::cerr << "spotsim: error: " << SubmitJsonPath(dir) << " does not exist: " << dir
              << " is not a campaign made by `spotsim submit`\n";
    return kBadInput;
  }
  if (!ReadJson(SubmitJsonPath(dir), doc, &e)) {
    std::cerr << "spotsim: error: " << e << "\n";
    return kBadInput;
  }
  *timeout_s = -1;
  if (!f.timeout_s.empty()) {
    char* end = nullptr;
    *timeout_s = std::strtod(f.timeout_s.c_str(), &end);
    if (*end != '\0' || !(*timeout_s >= 0)) {
      std::cerr << "spotsim: error: --timeout-s '" << f.timeout_s << "': expected seconds >= 0\n";
      return kBadInput;
    }
  }
  if (!resolve(FlagsFromJson(doc->value("campaign_flags", json::object())), spec)) return kBadInput;
  *shards = doc->value("shards", 0);
  if (*shards < 1) {
    std::cerr << "spotsim: error: " << SubmitJsonPath(dir) << ": no shard count\n";
    return kBadInput;
  }
  return kGoOn;
}

// Poll once a second until no job is active or timeout_s (>= 0) has passed; true on timeout.
bool WaitForJobs(JobStates* jobs, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (jobs->any_active()) {
    if (timeout_s >= 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
    jobs->query();
  }
  return false;
}

// Local runs: the exit status recorded per shard by its latest submission, and of the latest
// local merge (INT_MIN: none).
void LocalExits(const json& doc, std::map<int, int>* local_exit, int* local_merge) {
  *local_merge = INT_MIN;
  for (const json& s : doc.value("submissions", json::array())) {
    for (int i : s.value("shards", std::vector<int>{})) local_exit->erase(i);
    if (s.contains("local_exit")) {
      for (const auto& [k, v] : s["local_exit"].items()) (*local_exit)[std::stoi(k)] = v.get<int>();
    }
    if (s.contains("local_merge_exit")) *local_merge = s["local_merge_exit"].get<int>();
  }
}

// A warning per shard whose expected trial count differs from the one recorded at submission.
void WarnChangedShards(const json& doc, const std::vector<ShardProgress>& parts) {
  const std::vector<int> recorded = doc.value("expected_per_shard", std::vector<int>{});
  for (const ShardProgress& p : parts) {
    if (recorded.size() == parts.size() && recorded[static_cast<std::size_t>(p.shard)] != p.expected) {
      std::cerr << "spotsim: warning: shard " << p.shard << " now expects " << p.expected << " trials but "
                << recorded[static_cast<std::size_t>(p.shard)] << " when submitted: the scenario file "
                << doc["campaign_flags"].value("scenario_file", "") << " changed since\n";
    }
  }
}

// One line of the shard table: trials done / expected, the part's state, the job's state.
void PrintShardRow(const ShardProgress& p, const JobStates& jobs, const std::map<int, int>& local_exit) {
  std::string state = "-";
  const std::string& id = jobs.latest.shard_job[static_cast<std::size_t>(p.shard)];
  if (!id.empty()) {
    state = jobs.describe(id);
  } else if (local_exit.count(p.shard)) {
    state = "local, exit " + std::to_string(local_exit.at(p.shard));
  }
  std::string part = p.complete() ? "complete" : (p.part_exists ? "incomplete" : "missing");
  if (!p.error.empty()) part = "unreadable";
  if (p.unexpected > 0) part = "foreign rows";
  std::printf("%-6d %-15s %-9s %s\n", p.shard, (std::to_string(p.done) + "/" + std::to_string(p.expected)).c_str(),
              part.c_str(), state.c_str());
  if (!p.error.empty()) std::printf("       %s\n", p.error.c_str());
}

}  // namespace

int Status(const StatusFlags& f, const ResolveCampaignFn& resolve) {
  const std::string dir = Absolute(f.dir);
  json doc;
  double timeout_s = -1;
  scenario::ScenarioSpec spec;
  int shards = 0;
  if (const int rc = LoadStatus(f, resolve, dir, &doc, &timeout_s, &spec, &shards); rc != kGoOn) return rc;
  JobStates jobs{Latest(doc, shards), {}};
  jobs.query();
  const bool timed_out = f.wait && WaitForJobs(&jobs, timeout_s);
  std::map<int, int> local_exit;
  int local_merge = INT_MIN;
  LocalExits(doc, &local_exit, &local_merge);

  const std::vector<ShardProgress> parts = CountParts(spec, dir, shards);
  WarnChangedShards(doc, parts);
  int done = 0, expected = 0, incomplete = 0;
  std::printf("campaign %s: scenario '%s', %d shards, scheduler %s\n", dir.c_str(), spec.name.c_str(), shards,
              doc.value("scheduler", "?").c_str());
  std::printf("%-6s %-15s %-9s %s\n", "shard", "trials", "part", "state");
  for (const ShardProgress& p : parts) {
    done += p.done;
    expected += p.expected;
    if (!p.complete()) ++incomplete;
    PrintShardRow(p, jobs, local_exit);
  }
  std::string merge_state = "-";
  if (!jobs.latest.merge_job.empty()) merge_state = jobs.describe(jobs.latest.merge_job);
  else if (local_merge != INT_MIN) merge_state = "local, exit " + std::to_string(local_merge);
  const bool merged = Exists(dir + "/trials.csv");
  std::printf("merge: %s; %s/trials.csv %s\n", merge_state.c_str(), dir.c_str(), merged ? "written" : "not written");
  std::printf("total: %d/%d trials, %d of %d shards incomplete%s\n", done, expected, incomplete, shards,
              incomplete > 0 && !jobs.any_active() ? " (spotsim submit ... --resume completes them)" : "");
  std::fflush(stdout);
  if (timed_out) {
    std::cerr << "spotsim: error: --wait: jobs still active after " << f.timeout_s << " s\n";
    return kInternal;
  }
  if (f.wait && (incomplete > 0 || !merged)) {
    std::cerr << "spotsim: error: the campaign ended incomplete: " << incomplete << " of " << shards
              << " shards short of trials" << (merged ? "" : ", " + dir + "/trials.csv not merged")
              << "; `spotsim submit --out " << dir << " --resume` completes it\n";
    return kInternal;
  }
  return kOk;
}

}  // namespace spot::cluster
