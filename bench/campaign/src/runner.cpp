// The campaign runner. Why processes and not threads: a planner that segfaults, corrupts memory
// or never returns must cost one row, not the campaign; only a separate address space that the
// parent can kill gives that. The parent is single-threaded (fork is then safe), holds no planner
// state, and is the only writer of trials.csv.
#include "spot/campaign/runner.hpp"
#include "spot/campaign/interrupt_hint.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cctype>
#include <dirent.h>
#include <fstream>
#include <tuple>
#include <map>
#include <set>
#include <sstream>

#include "spot/campaign/csv.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/scenario/world_gen.hpp"

#include <nlohmann/json.hpp>

namespace spot::campaign {

using bench::Outcome;
using bench::TrialRecord;
using nlohmann::json;

bool ParseShard(const std::string& text, Shard* out, std::string* error) {
  const std::size_t slash = text.find('/');
  int i = -1, n = -1;
  auto parse = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), ::isdigit)) return false;
    *v = std::stoi(s);
    return true;
  };
  if (slash == std::string::npos || !parse(text.substr(0, slash), &i) || !parse(text.substr(slash + 1), &n)) {
    *error = "--shard '" + text + "': expected I/N with integers 0 <= I < N";
    return false;
  }
  if (n < 1) {
    *error = "--shard '" + text + "': the shard count N must be at least 1";
    return false;
  }
  if (i >= n) {
    *error = "--shard '" + text + "': the shard index I must be below N = " + std::to_string(n) +
             " (shards are 0-based)";
    return false;
  }
  *out = Shard{i, n};
  return true;
}

std::vector<PlannedTrial> PlanCampaign(const scenario::ScenarioSpec& spec) {
  std::vector<PlannedTrial> all;
  std::vector<const scenario::SweepCell*> cells;
  for (const scenario::SweepCell& c : spec.campaign.cells) cells.push_back(&c);
  if (cells.empty()) cells.push_back(nullptr);
  for (const scenario::SweepCell* cell : cells) {
    for (const scenario::MethodSpec& m : spec.campaign.methods) {
      for (int count : spec.obstacles.counts) {
        for (int t = 0; t < spec.campaign.trials; ++t) {
          PlannedTrial p;
          p.index = all.size();
          p.method = m;
          p.obstacles = count;
          p.trial = t;
          p.seed = scenario::TrialSeed(spec.campaign.seed, spec.name, count, t);
          if (cell) {
            p.cell = cell->name;
            p.cell_spec = cell->spec.get();
          }
          all.push_back(std::move(p));
        }
      }
    }
  }
  return all;
}

scenario::ScenarioSpec TrialScenario(const scenario::ScenarioSpec& spec, const PlannedTrial& planned) {
  if (!planned.cell_spec) return spec;
  scenario::ScenarioSpec s = *planned.cell_spec;
  // The campaign without its cells: copying them for every trial made planning quadratic in
  // the number of cells.
  s.campaign.cells.clear();
  s.campaign.methods = spec.campaign.methods;
  s.campaign.trials = spec.campaign.trials;
  s.campaign.seed = spec.campaign.seed;
  s.campaign.mark = spec.campaign.mark;
  s.obstacles.counts = spec.obstacles.counts;
  return s;
}

std::vector<PlannedTrial> SelectShard(const std::vector<PlannedTrial>& all, Shard shard) {
  std::vector<PlannedTrial> out;
  for (const PlannedTrial& p : all) {
    if (static_cast<int>(p.index % static_cast<std::size_t>(shard.count)) == shard.index) out.push_back(p);
  }
  return out;
}

const char* to_string(ProgressMode m) {
  switch (m) {
    case ProgressMode::kAuto: return "auto";
    case ProgressMode::kAlways: return "always";
    case ProgressMode::kNever: return "never";
  }
  return "auto";
}

std::string TraceDir(const std::string& out_dir, const std::string& cell) {
  std::string safe = cell;
  for (char& c : safe)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '=')) c = '_';
  return cell.empty() ? out_dir + "/traces" : out_dir + "/traces/" + safe;
}

std::string TracePath(const std::string& out_dir, const std::string& method, int obstacles, int trial,
                      const std::string& cell) {
  return TraceDir(out_dir, cell) + "/" + method + "-" + std::to_string(obstacles) + "-" + std::to_string(trial) + ".jsonl";
}

namespace {

bool FileExists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

// The obstacles section's mark (a world that cannot be spawned is that section's problem).
scenario::SourceMark SectionMark(const scenario::SourceMark& m) {
  if (m.file.empty()) return m;
  return scenario::SourceMark{m.file, std::max(m.line, 1), std::max(m.column, 1)};
}

// Every input of scenario::TryGenerateWorld but the count and the seed, as exact text.
std::string WorldInputsKey(const scenario::ScenarioSpec& s) {
  std::ostringstream k;
  k << std::hexfloat;
  for (const Vec3* v : {&s.arena.lo, &s.arena.hi, &s.start, &s.goal}) k << v->x() << ',' << v->y() << ',' << v->z() << ';';
  const scenario::ObstacleSpec& o = s.obstacles;
  k << o.diameter_m.lo << ',' << o.diameter_m.hi << ';' << o.height_m << ';' << static_cast<int>(o.velocity_model) << ';'
    << o.speed_mps.lo << ',' << o.speed_mps.hi << ';' << o.axis_velocity_mps.lo << ',' << o.axis_velocity_mps.hi << ';'
    << o.clear_of_start_goal_m << ';' << o.min_gap_m << ';' << o.max_spawn_attempts;
  return k.str();
}

}  // namespace

bool CheckWorlds(const scenario::ScenarioSpec& spec, const std::vector<PlannedTrial>& trials,
                 std::vector<std::string>* errors) {
  // A world depends on the arena, start, goal and obstacle settings of its scenario, the count
  // and the seed only: cells that sweep other fields share their worlds, checked once.
  std::set<std::tuple<std::string, int, int>> checked;
  std::map<const scenario::ScenarioSpec*, std::string> world_key;
  for (const PlannedTrial& t : trials) {
    auto [k, fresh] = world_key.emplace(t.cell_spec, std::string());
    if (fresh) k->second = WorldInputsKey(t.cell_spec ? *t.cell_spec : spec);
    if (!checked.insert({k->second, t.obstacles, t.trial}).second) continue;
    WorldDef w;
    std::string e;
    if (!scenario::TryGenerateWorld(TrialScenario(spec, t), t.obstacles, t.seed, &w, &e)) {
      errors->push_back(FormatDiagnostic(Diagnostic{
          SectionMark(spec.obstacles.mark), "obstacles",
          std::to_string(t.obstacles) + " obstacles, trial " + std::to_string(t.trial) +
              (t.cell.empty() ? "" : ", cell '" + t.cell + "'") + ": " + e}));
      return false;
    }
  }
  return true;
}

namespace {

// On resume: the folder's meta.json must describe the same trials (scenario, seed, options of the
// methods already there) unless --force-config; more trials, methods or counts extend it.
bool CheckResumeConfig(const scenario::ScenarioSpec& spec, const RunOptions& options, std::string* previous_meta,
                       std::vector<std::string>* errors) {
  const std::string path = options.out_dir + "/meta.json";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    // trials.csv is only created after meta.json: a folder with rows but no meta.json lost the
    // record of the configuration its rows were made with, and rows of another one would mix in.
    if (options.force_config) return true;
    errors->push_back("spotsim: error: --resume: " + path + " is missing or unreadable, so nothing says which "
                      "configuration the rows of " + options.out_dir + "/trials.csv were made with; pass "
                      "--force-config to resume anyway");
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  *previous_meta = ss.str();
  DecisiveConfig before;
  std::string e;
  if (!DecisiveConfigFromMeta(*previous_meta, &before, &e)) {
    if (options.force_config) return true;
    errors->push_back("spotsim: error: " + path + ": " + e + "; pass --force-config to resume anyway");
    return false;
  }
  const std::vector<std::string> diff = ConfigDifferences(before, DecisiveConfigOf(spec));
  if (diff.empty() || options.force_config) return true;
  std::string keys;
  for (const std::string& k : diff) keys += (keys.empty() ? "" : ", ") + k;
  errors->push_back("spotsim: error: --resume: the configuration differs from " + path + " in " + keys +
                    " (trials with these settings would not be comparable); pass --force-config to resume anyway");
  return false;
}

}  // namespace

bool PrepareCampaign(const scenario::ScenarioSpec& spec, const RunOptions& options,
                     PreparedCampaign* out, std::vector<std::string>* errors) {
  const std::size_t errors_before = errors->size();
  if (options.out_dir.empty()) errors->push_back("spotsim: error: --out: an output folder is required");
  if (options.jobs < 1) errors->push_back("spotsim: error: --jobs must be at least 1");
  if (options.shard.count < 1 || options.shard.index < 0 || options.shard.index >= options.shard.count) {
    errors->push_back("spotsim: error: --shard: index must be in [0, N)");
  }
  if (spec.campaign.methods.empty()) errors->push_back("spotsim: error: the campaign has no method");
  if (spec.obstacles.counts.empty()) errors->push_back("spotsim: error: the campaign has no obstacle count");
  if (errors->size() != errors_before) return false;

  PreparedCampaign p;
  p.spec = &spec;
  p.options = options;
  p.all = PlanCampaign(spec);
  std::vector<PlannedTrial> mine = SelectShard(p.all, options.shard);
  p.git_revision = GitRevision();
  p.watchdog_s = options.watchdog_s < 0 ? 60.0 + 20.0 * spec.time_limit_s : options.watchdog_s;

  // Every world this shard needs must be generable: a scenario that cannot be spawned is bad
  // input, reported now rather than as hundreds of error rows.
  if (!CheckWorlds(spec, mine, errors)) return false;

  const std::string csv = options.out_dir + "/trials.csv";
  std::set<std::string> done;
  if (FileExists(csv)) {
    if (!options.resume) {
      errors->push_back("spotsim: error: " + csv +
                        " exists; pass --resume to continue that campaign or choose another --out");
      return false;
    }
    std::string e;
    if (!CheckResumeConfig(spec, options, &p.previous_meta, errors)) return false;
    if (!ReadTrialsCsv(csv, &p.existing, &e, &p.torn_tail_bytes)) {
      errors->push_back(e);
      return false;
    }
    for (const TrialRecord& r : p.existing) {
      const std::string key = TrialKeyString(r.method, r.obstacles, r.trial, r.cell);
      if (r.scenario != spec.name) {
        errors->push_back("spotsim: error: " + csv + " holds scenario '" + r.scenario +
                          "', not '" + spec.name + "': cannot resume it with this scenario");
        return false;
      }
      // Every row, of this run's methods or not, must carry the seed this campaign gives its
      // (obstacles, trial): a row of another seed or scenario is foreign.
      const std::uint64_t expected = scenario::TrialSeed(spec.campaign.seed, spec.name, r.obstacles, r.trial);
      if (expected != r.seed) {
        errors->push_back("spotsim: error: " + csv + ": trial " + key + " has seed " + std::to_string(r.seed) +
                          " but this campaign gives " + std::to_string(expected) +
                          " (a row of another campaign, e.g. another --seed): cannot resume");
        return false;
      }
      done.insert(key);
    }
    // Rows of trials whose trace could not be written whole are run again.
    std::vector<TrialRecord> kept;
    for (TrialRecord& r : p.existing) {
      if (r.outcome == Outcome::kError && r.message.rfind(kTraceIncompleteMessage, 0) == 0)
        done.erase(TrialKeyString(r.method, r.obstacles, r.trial, r.cell));
      else
        kept.push_back(std::move(r));
    }
    p.rewrite_existing = kept.size() != p.existing.size();
    p.existing = std::move(kept);
  }
  for (PlannedTrial& t : mine) {
    if (done.count(TrialKeyString(t.method.name, t.obstacles, t.trial, t.cell)) == 0) p.todo.push_back(std::move(t));
  }
  *out = std::move(p);
  return true;
}

TrialRecord RunOneTrial(const scenario::ScenarioSpec& spec, const PlannedTrial& planned,
                        const TrialFunction& trial_fn, const std::string& trace_path,
                        double wall_limit_s) {
  const auto t0 = std::chrono::steady_clock::now();
  TrialRecord r;
  const scenario::ScenarioSpec trial_spec = TrialScenario(spec, planned);
  bench::TrialConfig config;
  config.scenario = &trial_spec;
  config.cell = planned.cell;
  config.method = planned.method;
  config.obstacles = planned.obstacles;
  config.trial = planned.trial;
  config.seed = planned.seed;
  config.trace_path = trace_path;
  config.wall_limit_s = wall_limit_s;
  std::string gen_error;
  if (!scenario::TryGenerateWorld(trial_spec, planned.obstacles, planned.seed, &config.world, &gen_error)) {
    r.outcome = Outcome::kError;
    r.message = "world generation: " + gen_error;
  } else {
    try {
      r = trial_fn(config);
    } catch (const std::exception& e) {
      r = TrialRecord{};
      r.outcome = Outcome::kError;
      r.message = std::string("exception: ") + e.what();
    } catch (...) {
      r = TrialRecord{};
      r.outcome = Outcome::kError;
      r.message = "exception of unknown type";
    }
  }
  // Numbers that a table would average must be finite; a NaN is a numerical failure of the
  // trial, recorded as such (the value itself is zeroed so the row stays parseable). The one
  // exception: min_clearance_m = +inf is the honest value of a flight that never had an obstacle.
  std::string bad;
  for (auto [name, v] : {std::pair<const char*, double*>{"path_length_m", &r.path_length_m},
                         {"flight_time_s", &r.flight_time_s},
                         {"min_clearance_m", &r.min_clearance_m},
                         {"plan_ms_median", &r.plan_ms_median},
                         {"plan_ms_max", &r.plan_ms_max},
                         {"wall_s", &r.wall_s}}) {
    if (v == &r.min_clearance_m && std::isinf(*v) && *v > 0) continue;  // printed as "inf"
    if (!std::isfinite(*v)) {
      bad += (bad.empty() ? "" : ", ") + std::string(name);
      *v = 0.0;
    }
  }
  if (!bad.empty()) {
    r.outcome = Outcome::kError;
    r.message = "non-finite value in the trial record (" + bad + ")" + (r.message.empty() ? "" : "; " + r.message);
  }
  if (r.outcome != Outcome::kCollision) r.collision_with = bench::CollisionWith::kNone;
  r.scenario = spec.name;
  r.method = planned.method.name;
  r.obstacles = planned.obstacles;
  r.trial = planned.trial;
  r.seed = planned.seed;
  r.cell = planned.cell;
  if (r.wall_s <= 0.0) {
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return r;
}

namespace {

// Progress on stderr: a redrawn line on a terminal, else a plain line every 5 %.
class Progress {
 public:
  Progress(ProgressMode mode, int total, int already_done)
      : total_(total), base_(already_done), start_(std::chrono::steady_clock::now()) {
    // auto: only on a terminal (a log file or a pipe gets nothing); always: also into a file or a
    // pipe, as a plain line every 5 %; never: nothing.
    tty_ = ::isatty(STDERR_FILENO) != 0;
    enabled_ = mode == ProgressMode::kAlways || (mode == ProgressMode::kAuto && tty_);
  }

  void Update(const TrialRecord& r) {
    ++done_;
    if (r.outcome == Outcome::kSuccess) ++success_;
    else ++failures_;
    if (r.outcome == Outcome::kError) ++errors_;
    if (!enabled_) return;
    const int step = total_ > 0 ? (20 * done_) / total_ : 20;
    if (tty_) {
      std::fprintf(stderr, "\r%s\x1b[K", Line().c_str());
      if (done_ == total_) std::fputc('\n', stderr);
    } else if (step != last_step_ || done_ == total_) {
      last_step_ = step;
      std::fprintf(stderr, "%s\n", Line().c_str());
    }
    std::fflush(stderr);
  }

 private:
  static std::string Clock(double s) {
    char buf[32];
    const long t = static_cast<long>(s + 0.5);
    if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm%02lds", t / 3600, (t / 60) % 60, t % 60);
    else std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
    return buf;
  }

  std::string Line() const {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done_ > 0 ? elapsed / done_ * (total_ - done_) : 0.0;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "spotsim: %d/%d trials (+%d resumed) | success %.1f %% | failures %d (errors %d) | "
                  "elapsed %s | ETA %s",
                  done_, total_, base_, done_ > 0 ? 100.0 * success_ / done_ : 0.0, failures_, errors_,
                  Clock(elapsed).c_str(), Clock(eta).c_str());
    return buf;
  }

  int total_, base_;
  int done_ = 0, success_ = 0, failures_ = 0, errors_ = 0, last_step_ = 0;
  bool tty_ = false, enabled_ = true;
  std::chrono::steady_clock::time_point start_;
};

// Appends rows to trials.csv: one write() per row, then fdatasync, so a kill at any moment
// leaves whole rows plus at most one torn last line (which ReadTrialsCsv skips).
class RowAppender {
 public:
  bool Open(const std::string& path, long drop_tail_bytes, std::string* error) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      *error = path + ": " + std::strerror(errno);
      return false;
    }
    struct stat st;
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      *error = path + ": not a regular file";
      return false;
    }
    if (drop_tail_bytes > 0 && st.st_size >= drop_tail_bytes) {
      if (::ftruncate(fd_, st.st_size - drop_tail_bytes) != 0) {
        *error = path + ": cannot drop the torn last line: " + std::strerror(errno);
        return false;
      }
      st.st_size -= drop_tail_bytes;
    }
    if (st.st_size == 0) return Append(TrialCsvHeader(), error);
    return true;
  }
  bool Append(const std::string& text, std::string* error) {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        // A full disk or a file-size limit (EFBIG: SIGXFSZ is ignored) mid-row: cut the part
        // written so that the file still ends in a whole row.
        *error = std::string("trials.csv: write failed: ") + std::strerror(n == 0 ? EIO : errno);
        struct stat st;
        if (done > 0 && ::fstat(fd_, &st) == 0) (void)!::ftruncate(fd_, st.st_size - static_cast<off_t>(done));
        return false;
      }
      done += static_cast<std::size_t>(n);
    }
    // write() alone already survives a SIGKILL of this process (the data is in the kernel); the
    // sync bounds what a machine crash can lose. At most once a second: a per-row sync would cost
    // ~6 ms per trial on ext4, over 1 % of a short trial.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_sync_ >= std::chrono::seconds(1)) {
      ::fdatasync(fd_);
      last_sync_ = now;
    }
    return true;
  }
  void Sync() {
    if (fd_ >= 0) ::fdatasync(fd_);
  }
  ~RowAppender() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  int fd_ = -1;
  std::chrono::steady_clock::time_point last_sync_{};
};

// A running child.
struct Child {
  pid_t pid = -1;
  int fd = -1;
  std::string buffer;
  std::chrono::steady_clock::time_point start;
  const PlannedTrial* trial = nullptr;
};

TrialRecord ErrorRecord(const scenario::ScenarioSpec& spec, const PlannedTrial& t, const std::string& msg,
                        double wall_s) {
  TrialRecord r;
  r.scenario = spec.name;
  r.method = t.method.name;
  r.obstacles = t.obstacles;
  r.trial = t.trial;
  r.seed = t.seed;
  r.cell = t.cell;
  r.outcome = Outcome::kError;
  r.message = msg;
  r.wall_s = wall_s;
  return r;
}

std::string DescribeStatus(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "trial process killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  if (WIFEXITED(status)) return "trial process exited with status " + std::to_string(WEXITSTATUS(status)) +
                                " without a record";
  return "trial process ended without a record";
}

// Turn a finished child into its record.
// *from_child: the record is the child's own (it ran to its end), not one made here.
TrialRecord Reap(const scenario::ScenarioSpec& spec, Child& c, bool killed_by_watchdog, double watchdog_s,
                 bool* from_child) {
  *from_child = false;
  int status = 0;
  while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
  }
  ::close(c.fd);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count();
  if (killed_by_watchdog) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "watchdog: no result after %.6g s of wall time; trial process killed", watchdog_s);
    return ErrorRecord(spec, *c.trial, buf, wall);
  }
  const bool clean_exit = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!c.buffer.empty() && c.buffer.back() == '\n' && clean_exit) {
    TrialRecord r;
    std::string e;
    if (ParseTrialRow(c.buffer.substr(0, c.buffer.size() - 1), &r, &e)) {
      *from_child = true;
      return r;
    }
    return ErrorRecord(spec, *c.trial, "malformed record from the trial process: " + e, wall);
  }
  return ErrorRecord(spec, *c.trial, DescribeStatus(status), wall);
}

// The name a trace is written under while its trial runs (--trace all and failures alike).
std::string PartialTracePath(const RunOptions& o, const PlannedTrial& t) {
  return TracePath(o.out_dir, t.method.name, t.obstacles, t.trial, t.cell) + ".part";
}

// True when the trace at `path` ends in its whole `outcome` line (the last one every trace
// writes): a trace cut short by a full disk or a file-size limit does not.
bool TraceComplete(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 1 << 20);
  std::string text(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  if (!in.read(&text[0], tail) || text.empty() || text.back() != '\n') return false;
  text.pop_back();
  const std::size_t nl = text.rfind('\n');
  const json last = json::parse(nl == std::string::npos ? text : text.substr(nl + 1), nullptr, false);
  return last.is_object() && last.value("type", "") == "outcome";
}

// A trial's row is about to be recorded: give its trace the final name, or drop it when only
// failures are kept and the trial succeeded. Runs before the row is appended (resume safety).
// A trial that ended with a record but whose trace is incomplete becomes an error row with
// kTraceIncompleteMessage (the partial trace deleted), which --resume runs again.
void FinalizeTrace(const RunOptions& o, TrialRecord* r, bool clean_exit) {
  if (!o.trace) return;
  const std::string final_path = TracePath(o.out_dir, r->method, r->obstacles, r->trial, r->cell);
  const std::string part = final_path + ".part";
  if (o.trace_failures_only && r->outcome == Outcome::kSuccess) {
    ::unlink(part.c_str());
    ::unlink(final_path.c_str());  // a stale one from an earlier, killed run
  } else if (clean_exit && !TraceComplete(part)) {
    ::unlink(part.c_str());
    ::unlink(final_path.c_str());
    const std::string was = std::string(bench::to_string(r->outcome)) + (r->message.empty() ? "" : ": " + r->message);
    r->outcome = Outcome::kError;
    r->collision_with = bench::CollisionWith::kNone;
    r->message = std::string(kTraceIncompleteMessage) + " (the trial itself ended " + was + ")";
  } else if (FileExists(part)) {
    ::rename(part.c_str(), final_path.c_str());
  }
}

// End of a traced run: delete stray *.part files (trials of a killed run that are rerun on the
// next resume) and count the final traces and their bytes.
void SweepTraces(const std::string& dir, RunSummary* s) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d)) names.emplace_back(e->d_name);
  ::closedir(d);
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) {
    const std::string path = dir + "/" + n;
    auto ends_with = [&](const char* suf) {
      const std::size_t k = std::strlen(suf);
      return n.size() > k && n.compare(n.size() - k, k, suf) == 0;
    };
    struct stat st;
    if (n != "." && n != ".." && ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      SweepTraces(path, s);  // traces/<cell>/ of a sweep
    } else if (ends_with(".jsonl.part")) {
      ::unlink(path.c_str());
    } else if (ends_with(".jsonl") && ::stat(path.c_str(), &st) == 0) {
      ++s->trace_files;
      s->trace_bytes += static_cast<long long>(st.st_size);
    }
  }
}

[[noreturn]] void ChildMain(const PreparedCampaign& p, const PlannedTrial& t, const TrialFunction& fn,
                            int write_fd, pid_t parent) {
  // Die with the runner: a killed campaign must not leave trials running.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(3);
  // Drop the parent's descriptors, the output folder's lock among them: a trial process that
  // outlives a killed runner for a moment must not keep the folder locked (nor trials.csv open).
  for (int fd = 3; fd < 1024; ++fd)
    if (fd != write_fd) ::close(fd);
  const std::string trace = p.options.trace ? PartialTracePath(p.options, t) : "";
  const TrialRecord r = RunOneTrial(*p.spec, t, fn, trace, p.watchdog_s);
  const std::string row = FormatTrialRow(r);
  std::size_t done = 0;
  while (done < row.size()) {
    const ssize_t n = ::write(write_fd, row.data() + done, row.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(4);
    done += static_cast<std::size_t>(n);
  }
  ::_exit(0);  // no atexit handlers, no stdio flush of the parent's buffers
}

// Stage "prepare": the output folders (traces/ and one per sweep cell when tracing).
bool MakeOutputDirs(const PreparedCampaign& p, std::string* error) {
  const RunOptions& o = p.options;
  if (!MakeDirs(o.out_dir, error)) return false;
  if (o.trace && !MakeDirs(o.out_dir + "/traces", error)) return false;
  if (o.trace)
    for (const scenario::SweepCell& c : p.spec->campaign.cells)
      if (!MakeDirs(TraceDir(o.out_dir, c.name), error)) return false;
  return true;
}

// Stage "record": every finished trial's trace is finalized, its row appended to trials.csv
// (crash-safe), counted in the summary, shown by the progress line and kept for the canonical
// rewrite at the end.
class TrialSink {
 public:
  TrialSink(const PreparedCampaign& p, RunSummary* summary)
      : options_(p.options), summary_(*summary), rows_(p.existing),
        progress_(p.options.progress, summary->planned, summary->skipped) {}

  bool Open(const PreparedCampaign& p, std::string* error) {
    const std::string path = options_.out_dir + "/trials.csv";
    // Rows to be run again leave the file first, so that it never holds a key twice.
    if (p.rewrite_existing) return WriteTrialsCsvAtomic(path, p.existing, error) && out_.Open(path, 0, error);
    return out_.Open(path, p.torn_tail_bytes, error);
  }

  // from_child: the trial ran to its end (its trace must then be complete).
  bool Record(TrialRecord r, bool from_child, std::string* error) {
    FinalizeTrace(options_, &r, from_child);
    if (!out_.Append(FormatTrialRow(r), error)) return false;
    InterruptHintTrialDone();
    ++summary_.ran;
    if (r.outcome == Outcome::kSuccess) ++summary_.success;
    if (r.outcome == Outcome::kError) ++summary_.errors;
    rows_.push_back(r);
    progress_.Update(r);
    return true;
  }

  // The appended file is in completion order: sync it, then rewrite it in canonical order.
  bool Close(std::string* error) {
    out_.Sync();
    SortCanonical(&rows_);
    return WriteTrialsCsvAtomic(options_.out_dir + "/trials.csv", rows_, error);
  }

 private:
  const RunOptions& options_;
  RunSummary& summary_;
  RowAppender out_;
  std::vector<TrialRecord> rows_;
  Progress progress_;
};

// Every trial in this process, one after the other (no isolation: a crash ends the campaign).
bool RunInProcess(const PreparedCampaign& p, const TrialFunction& trial_fn, TrialSink* sink, std::string* error) {
  for (const PlannedTrial& t : p.todo) {
    const std::string trace = p.options.trace ? PartialTracePath(p.options, t) : "";
    if (!sink->Record(RunOneTrial(*p.spec, t, trial_fn, trace, p.watchdog_s), true, error)) return false;
  }
  return true;
}

// Fork one child for trial t; its record comes back through a pipe (ChildMain).
bool SpawnChild(const PreparedCampaign& p, const PlannedTrial& t, const TrialFunction& trial_fn, pid_t parent,
                std::vector<Child>* running, std::string* error) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    return false;
  }
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    return false;
  }
  if (pid == 0) {
    ::close(fds[0]);
    ChildMain(p, t, trial_fn, fds[1], parent);
  }
  ::close(fds[1]);
  Child c;
  c.pid = pid;
  c.fd = fds[0];
  c.start = std::chrono::steady_clock::now();
  c.trial = &t;
  running->push_back(std::move(c));
  return true;
}

// Wait for output from the running children (at most 200 ms when a watchdog is set), read what
// came, and list the children that are done (pipe closed) or killed by the watchdog, in index order.
bool PollChildren(const PreparedCampaign& p, std::vector<Child>* running, std::vector<std::size_t>* finished,
                  std::vector<bool>* watchdog, std::string* error) {
  std::vector<pollfd> pfds;
  for (const Child& c : *running) pfds.push_back(pollfd{c.fd, POLLIN, 0});
  int timeout_ms = -1;
  if (p.watchdog_s > 0) timeout_ms = 200;
  const int rc = ::poll(pfds.data(), pfds.size(), timeout_ms);
  if (rc < 0 && errno != EINTR) {
    *error = std::string("poll: ") + std::strerror(errno);
    return false;
  }
  const auto now = std::chrono::steady_clock::now();
  finished->clear();
  watchdog->assign(running->size(), false);
  for (std::size_t i = 0; i < running->size(); ++i) {
    Child& c = (*running)[i];
    if (rc > 0 && (pfds[i].revents & (POLLIN | POLLHUP | POLLERR))) {
      char buf[4096];
      const ssize_t n = ::read(c.fd, buf, sizeof buf);
      if (n > 0) {
        c.buffer.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) finished->push_back(i);
      continue;
    }
    if (p.watchdog_s > 0 && std::chrono::duration<double>(now - c.start).count() > p.watchdog_s) {
      ::kill(c.pid, SIGKILL);
      (*watchdog)[i] = true;
      finished->push_back(i);
    }
  }
  return true;
}

// Every trial in a forked child, at most options.jobs at a time (a crash or a hang is one
// trial's error record).
bool RunIsolated(const PreparedCampaign& p, const TrialFunction& trial_fn, TrialSink* sink, std::string* error) {
  std::vector<Child> running;
  std::size_t next = 0;
  const pid_t parent = ::getpid();
  std::vector<std::size_t> finished;
  std::vector<bool> watchdog;
  while (next < p.todo.size() || !running.empty()) {
    for (; next < p.todo.size() && static_cast<int>(running.size()) < p.options.jobs; ++next)
      if (!SpawnChild(p, p.todo[next], trial_fn, parent, &running, error)) return false;
    if (!PollChildren(p, &running, &finished, &watchdog, error)) return false;
    // Reap in index order, then erase from the back so indices stay valid.
    for (std::size_t i : finished) {
      bool from_child = false;
      TrialRecord r = Reap(*p.spec, running[i], watchdog[i], p.watchdog_s, &from_child);
      if (!sink->Record(std::move(r), from_child, error)) return false;
    }
    for (auto it = finished.rbegin(); it != finished.rend(); ++it)
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(*it));
  }
  return true;
}

}  // namespace

bool ExecuteCampaign(const PreparedCampaign& p, const TrialFunction& trial_fn, RunSummary* summary,
                     std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  const RunOptions& o = p.options;
  if (!MakeOutputDirs(p, error)) return false;
  const std::string start_utc = UtcNow();
  RunSummary s;
  s.planned = static_cast<int>(p.todo.size());
  s.skipped = static_cast<int>(SelectShard(p.all, o.shard).size()) - s.planned;
  // meta.json of a run in progress (rewritten with the summary at the end).
  if (!WriteFileAtomic(o.out_dir + "/meta.json", MetaJson(p, start_utc, "", nullptr), error)) return false;
  TrialSink sink(p, &s);
  if (!sink.Open(p, error)) return false;
  const InterruptHint hint(s.planned + s.skipped, s.skipped, ResumeCommand(o.argv));
  if (!(o.isolate ? RunIsolated(p, trial_fn, &sink, error) : RunInProcess(p, trial_fn, &sink, error))) return false;
  if (!sink.Close(error)) return false;
  if (o.trace) SweepTraces(o.out_dir + "/traces", &s);
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!WriteFileAtomic(o.out_dir + "/meta.json", MetaJson(p, start_utc, UtcNow(), &s), error)) return false;
  if (summary) *summary = s;
  return true;
}

}  // namespace spot::campaign
