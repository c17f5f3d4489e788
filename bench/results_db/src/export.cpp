// One transaction over a copy of the database; the copy replaces the file only when it changed.
#include "spot/results_db/export.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "spot/bench/trial.hpp"
#include "spot/campaign/csv.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/results_db/sqlite.hpp"

namespace spot::results_db {

using json = nlohmann::json;

const std::string& SchemaSql() {
  static const std::string kSql = R"SQL(
CREATE TABLE IF NOT EXISTS schema_info (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS campaigns (
  campaign_id INTEGER PRIMARY KEY,
  identity TEXT NOT NULL UNIQUE,  -- config_hash | revision | methods with options (JSON)
  source_dir TEXT NOT NULL,       -- the folder it was first exported from
  scenario TEXT NOT NULL,
  seed INTEGER,
  trials INTEGER,                 -- campaign.trials (per cell)
  config_hash TEXT NOT NULL,
  revision TEXT NOT NULL,         -- git revision of the binary that flew the trials
  compiler TEXT,
  host TEXT,
  tool TEXT,                      -- 'spotsim run' or 'spotsim merge'
  start_utc TEXT,
  end_utc TEXT,
  history TEXT,                   -- meta.json history (JSON array)
  meta TEXT NOT NULL,             -- meta.json as written
  exported_utc TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS methods (
  campaign_id INTEGER NOT NULL REFERENCES campaigns(campaign_id),
  name TEXT NOT NULL,
  options TEXT NOT NULL,           -- as given in the campaign (JSON object)
  resolved_options TEXT NOT NULL,  -- every declared option, defaults filled in (JSON object)
  PRIMARY KEY (campaign_id, name));
CREATE TABLE IF NOT EXISTS trials (
  campaign_id INTEGER NOT NULL REFERENCES campaigns(campaign_id),
  scenario TEXT NOT NULL,
  method TEXT NOT NULL,
  obstacles INTEGER NOT NULL,
  trial INTEGER NOT NULL,
  seed TEXT NOT NULL,              -- unsigned 64-bit, as decimal text
  outcome TEXT NOT NULL,
  collision_with TEXT NOT NULL,
  path_length_m REAL NOT NULL,
  flight_time_s REAL NOT NULL,
  replans INTEGER NOT NULL,
  backups INTEGER NOT NULL,
  min_clearance_m REAL NOT NULL,
  plan_calls INTEGER NOT NULL,
  plan_ms_median REAL NOT NULL,
  plan_ms_max REAL NOT NULL,
  wall_s REAL NOT NULL,
  message TEXT NOT NULL,
  max_speed_mps REAL NOT NULL,
  max_accel_mps2 REAL NOT NULL,
  cell TEXT NOT NULL,
  failure_cause TEXT NOT NULL,     -- empty on success
  max_tracking_error_m REAL NOT NULL,
  rms_tracking_error_m REAL NOT NULL,
  PRIMARY KEY (campaign_id, cell, method, obstacles, trial));
CREATE VIEW IF NOT EXISTS cells AS
  SELECT campaign_id, cell, method, obstacles, COUNT(*) AS n,
         SUM(outcome = 'success') AS successes,
         SUM(outcome = 'collision') AS collisions,
         SUM(outcome = 'timeout') AS timeouts,
         SUM(outcome = 'error') AS errors,
         SUM(outcome = 'out_of_bounds') AS out_of_bounds
  FROM trials GROUP BY campaign_id, cell, method, obstacles;
)SQL";
  return kSql;
}

namespace {

bool Exists(const std::string& p) { return ::access(p.c_str(), F_OK) == 0; }

bool CopyFile(const std::string& from, const std::string& to, std::string* error) {
  std::ifstream in(from, std::ios::binary);
  std::ofstream out(to, std::ios::binary | std::ios::trunc);
  if (!in || !out) {
    *error = "cannot copy " + from + " to " + to;
    return false;
  }
  out << in.rdbuf();
  out.flush();
  if (!out) {
    *error = "cannot write " + to;
    return false;
  }
  return true;
}

bool FsyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// The revision that flew a folder's trials: a run's git_revision; a merge's sources' (joined by
// ',' when they differ), not the merging binary's.
std::string TrialsRevision(const json& meta) {
  if (meta.contains("source_meta") && meta["source_meta"].is_array() && !meta["source_meta"].empty()) {
    std::set<std::string> revs;
    for (const json& m : meta["source_meta"]) revs.insert(TrialsRevision(m));
    std::string s;
    for (const std::string& r : revs) s += (s.empty() ? "" : ",") + r;
    return s;
  }
  return meta.value("git_revision", std::string("unknown"));
}

// name -> options (JSON object) of a meta.json's campaign.methods.
std::map<std::string, json> MethodOptions(const json& meta) {
  std::map<std::string, json> out;
  const json campaign = meta.value("campaign", json::object());
  if (campaign.contains("methods") && campaign["methods"].is_array())
    for (const json& m : campaign["methods"])
      if (m.is_object() && m.contains("name") && m["name"].is_string())
        out[m["name"].get<std::string>()] = m.value("options", json::object());
  return out;
}

json Resolved(const json& given, const std::vector<std::pair<std::string, std::string>>& defaults) {
  json r = json::object();
  for (const auto& [name, text] : defaults) {
    const json parsed = json::parse(text, nullptr, false);
    r[name] = parsed.is_discarded() ? json(text) : parsed;
  }
  if (given.is_object())
    for (auto it = given.begin(); it != given.end(); ++it) r[it.key()] = it.value();
  return r;
}

struct Folder {
  std::string dir, meta_text;
  json meta;
  std::vector<bench::TrialRecord> rows;
};

bool ReadFolder(const std::string& dir, Folder* f, std::string* error) {
  f->dir = dir;
  long torn = 0;
  if (!campaign::ReadTrialsCsv(dir + "/trials.csv", &f->rows, error, &torn)) return false;
  bool ok = false;
  ok = campaign::ReadFileText(dir + "/meta.json", &f->meta_text);
  if (!ok) {
    *error = dir + "/meta.json: missing (the campaign's identity and config come from it)";
    return false;
  }
  f->meta = json::parse(f->meta_text, nullptr, false);
  campaign::DecisiveConfig config;
  std::string e;
  if (f->meta.is_discarded() || !campaign::DecisiveConfigFromMeta(f->meta_text, &config, &e)) {
    *error = dir + "/meta.json: " + (f->meta.is_discarded() ? std::string("not valid JSON") : e);
    return false;
  }
  return true;
}

constexpr const char* kInsertTrial =
    "INSERT OR IGNORE INTO trials VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, "
    "?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24)";

void BindTrial(Statement* s, std::int64_t campaign_id, const bench::TrialRecord& r) {
  s->bind(1, campaign_id);
  s->bind(2, r.scenario);
  s->bind(3, r.method);
  s->bind(4, r.obstacles);
  s->bind(5, r.trial);
  s->bind(6, std::to_string(r.seed));
  s->bind(7, std::string(bench::to_string(r.outcome)));
  s->bind(8, std::string(bench::to_string(r.collision_with)));
  s->bind(9, r.path_length_m);
  s->bind(10, r.flight_time_s);
  s->bind(11, r.replans);
  s->bind(12, r.backups);
  s->bind(13, r.min_clearance_m);
  s->bind(14, r.plan_calls);
  s->bind(15, r.plan_ms_median);
  s->bind(16, r.plan_ms_max);
  s->bind(17, r.wall_s);
  s->bind(18, r.message);
  s->bind(19, r.max_speed_mps);
  s->bind(20, r.max_accel_mps2);
  s->bind(21, r.cell);
  s->bind(22, campaign::FailureCauseText(r));
  s->bind(23, r.max_tracking_error_m);
  s->bind(24, r.rms_tracking_error_m);
}

// Add one folder; counts into *summary.
bool AddFolder(Database& db, const Folder& f, const ExportRequest& rq, ExportSummary* summary, std::string* error) {
  const std::map<std::string, json> options = MethodOptions(f.meta);
  json methods_json = json::object();
  for (const auto& [name, opts] : options) methods_json[name] = opts;
  const std::string config_hash = f.meta.value("config_hash", std::string());
  const std::string revision = TrialsRevision(f.meta);
  const std::string identity = config_hash + "|" + revision + "|" + methods_json.dump();
  Statement find;
  if (!db.prepare("SELECT campaign_id FROM campaigns WHERE identity = ?1", &find, error)) return false;
  find.bind(1, identity);
  bool done = false;
  std::int64_t id = -1;
  if (find.step(&done)) id = find.integer(0);
  else if (!done) return *error = db.last_error(), false;
  if (id >= 0) {
    ++summary->campaigns_known;
  } else {
    Statement ins;
    if (!db.prepare("INSERT INTO campaigns (identity, source_dir, scenario, seed, trials, config_hash, revision, "
                    "compiler, host, tool, start_utc, end_utc, history, meta, exported_utc) "
                    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)",
                    &ins, error))
      return false;
    const json scenario = f.meta.value("scenario", json::object());
    const json campaign = f.meta.value("campaign", json::object());
    ins.bind(1, identity);
    ins.bind(2, f.dir);
    ins.bind(3, scenario.value("name", std::string()));
    if (campaign.contains("seed") && campaign["seed"].is_number_integer()) ins.bind(4, campaign["seed"].get<std::int64_t>());
    else ins.bind_null(4);
    if (campaign.contains("trials") && campaign["trials"].is_number_integer()) ins.bind(5, campaign["trials"].get<std::int64_t>());
    else ins.bind_null(5);
    ins.bind(6, config_hash);
    ins.bind(7, revision);
    ins.bind(8, f.meta.value("compiler", std::string()));
    ins.bind(9, f.meta.value("host", std::string()));
    ins.bind(10, f.meta.value("tool", std::string()));
    ins.bind(11, f.meta.value("start_utc", std::string()));
    ins.bind(12, f.meta.value("end_utc", std::string()));
    ins.bind(13, f.meta.value("history", json::array()).dump());
    ins.bind(14, f.meta_text);
    ins.bind(15, campaign::UtcNow());
    if (!ins.run()) return *error = db.last_error(), false;
    id = db.last_insert_rowid();
    ++summary->campaigns_added;
    Statement m;
    if (!db.prepare("INSERT INTO methods VALUES (?1, ?2, ?3, ?4)", &m, error)) return false;
    for (const auto& [name, opts] : options) {
      const auto d = rq.method_defaults.find(name);
      m.bind(1, id);
      m.bind(2, name);
      m.bind(3, opts.dump());
      m.bind(4, Resolved(opts, d == rq.method_defaults.end() ? decltype(d->second){} : d->second).dump());
      if (!m.run()) return *error = db.last_error(), false;
    }
  }
  Statement t;
  if (!db.prepare(kInsertTrial, &t, error)) return false;
  for (const bench::TrialRecord& r : f.rows) {
    BindTrial(&t, id, r);
    if (!t.run()) return *error = db.last_error(), false;
    if (db.changes() > 0) ++summary->trials_added;
    else ++summary->trials_known;
  }
  return true;
}

}  // namespace

int ExportSqlite(const ExportRequest& rq, ExportSummary* summary, std::string* error) {
  *summary = ExportSummary{};
  std::vector<Folder> folders(rq.dirs.size());
  for (std::size_t i = 0; i < rq.dirs.size(); ++i)
    if (!ReadFolder(rq.dirs[i], &folders[i], error)) return 2;
  const std::string tmp = rq.sqlite_path + ".tmp-" + std::to_string(::getpid());
  const bool existed = Exists(rq.sqlite_path);
  if (existed && !CopyFile(rq.sqlite_path, tmp, error)) return 1;
  int rc = 0;
  {
    Database db;
    if (!db.open(tmp, error)) {
      ::unlink(tmp.c_str());
      return existed ? 2 : 1;
    }
    if (existed) {
      Statement v;
      bool done = false;
      std::string e;
      const bool ours = db.prepare("SELECT value FROM schema_info WHERE key = 'version'", &v, &e) && v.step(&done) &&
                        v.text(0) == std::to_string(kSchemaVersion);
      if (!ours) {
        *error = rq.sqlite_path + ": not a spotsim results database of schema version " +
                 std::to_string(kSchemaVersion) + " (left untouched)";
        rc = 2;
      }
    }
    if (rc == 0 && !db.exec("BEGIN IMMEDIATE;" + SchemaSql() +
                                "INSERT OR IGNORE INTO schema_info VALUES ('version', '" +
                                std::to_string(kSchemaVersion) + "');",
                            error))
      rc = 1;
    for (std::size_t i = 0; rc == 0 && i < folders.size(); ++i)
      if (!AddFolder(db, folders[i], rq, summary, error)) rc = 1;
    if (rc == 0 && !db.exec("COMMIT;", error)) rc = 1;
  }
  const bool changed = !existed || summary->campaigns_added > 0 || summary->trials_added > 0;
  if (rc != 0 || !changed) {
    ::unlink(tmp.c_str());
    return rc;
  }
  if (!FsyncFile(tmp) || std::rename(tmp.c_str(), rq.sqlite_path.c_str()) != 0) {
    *error = "cannot replace " + rq.sqlite_path;
    ::unlink(tmp.c_str());
    return 1;
  }
  return 0;
}

}  // namespace spot::results_db
