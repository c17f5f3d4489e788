#include "spot/campaign/meta.hpp"
#include "spot/campaign/output_lock.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>
#include <fstream>
#include <sstream>
#include <variant>

#include <nlohmann/json.hpp>

#include "spot/campaign/build_info.hpp"
#include "spot/scenario/fields.hpp"
#include "spot/scenario/scenario_io.hpp"

namespace spot::campaign {

namespace {

using nlohmann::json;

json Options(const scenario::MethodSpec& m) {
  json o = json::object();
  for (const auto& [k, ov] : m.options) {
    if (const double* d = std::get_if<double>(&ov.value)) o[k] = *d;
    else if (const bool* b = std::get_if<bool>(&ov.value)) o[k] = *b;
    else o[k] = std::get<std::string>(ov.value);
  }
  return o;
}

// The resolved scenario, as meta.json's `scenario`: every row of the field table
// (spot/scenario/fields.hpp), nested by section. (The same keys and JSON types as the hand-written
// list it replaced, so config_hash is unchanged.)
json ScenarioJson(const scenario::ScenarioSpec& s) {
  json j = json::object();
  for (const scenario::FieldInfo& f : scenario::ScenarioFields()) {
    json v = std::visit([](const auto& x) { return json(x); }, f.get(s));
    if (f.section.empty()) j[f.key] = std::move(v);
    else j[f.section][f.key] = std::move(v);
  }
  return j;
}

json CampaignJson(const scenario::ScenarioSpec& s) {
  json methods = json::array();
  for (const scenario::MethodSpec& m : s.campaign.methods) {
    json e = {{"name", m.name}, {"options", Options(m)}};
    if (!m.base.empty()) e["base"] = m.base;
    if (!m.label.empty()) e["label"] = m.label;
    if (!m.resolved.empty()) e["resolved_options"] = m.resolved;
    if (!m.plugin_path.empty()) e["plugin"] = {{"path", m.plugin_path}, {"file_hash", m.plugin_hash}};
    methods.push_back(std::move(e));
  }
  return {{"methods", methods}, {"trials", s.campaign.trials}, {"seed", s.campaign.seed}};
}

// A number as canonical text: integers and doubles of the same value compare equal (meta.json
// files written before nlohmann wrote 10 significant digits, "%.10g").
std::string Canonical(const json& v) {
  if (v.is_number()) {
    const double d = v.get<double>();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", d);
    return buf;
  }
  return v.dump();
}

DecisiveConfig FromJson(const json& scenario_j, const json& campaign_j) {
  DecisiveConfig c;
  json sc = scenario_j;
  if (sc.contains("obstacles") && sc["obstacles"].is_object()) sc["obstacles"].erase("counts");
  const json flat = sc.flatten();  // a local: items() of a temporary would dangle
  for (const auto& [ptr, v] : flat.items()) {
    std::string key = "scenario" + ptr;
    for (char& ch : key) ch = ch == '/' ? '.' : ch;
    c.world[key] = Canonical(v);
  }
  if (campaign_j.contains("seed")) c.world["campaign.seed"] = campaign_j["seed"].dump();
  if (campaign_j.contains("methods") && campaign_j["methods"].is_array()) {
    for (const json& m : campaign_j["methods"]) {
      if (!m.is_object() || !m.contains("name") || !m["name"].is_string()) continue;
      const bool resolved = m.contains("resolved_options") && m["resolved_options"].is_object();
      json opts = resolved ? m["resolved_options"] : m.contains("options") ? m["options"] : json::object();
      std::map<std::string, std::string> canon;
      for (const auto& [k, v] : opts.items()) canon[k] = v.is_string() && resolved ? v.get<std::string>() : Canonical(v);
      if (resolved) canon["(resolved)"] = "1";
      if (m.contains("base") && m["base"].is_string()) canon["(base)"] = m["base"].get<std::string>();
      // A plugin method is bound to its plugin's file: a rebuilt plugin is another method.
      if (m.contains("plugin") && m["plugin"].is_object() && m["plugin"].contains("file_hash") &&
          m["plugin"]["file_hash"].is_string())
        canon["(plugin)"] = m["plugin"]["file_hash"].get<std::string>();
      c.methods[m["name"].get<std::string>()] = canon;
    }
  }
  return c;
}

}  // namespace

std::string GitRevision() { return BuildRevisionString(); }

DecisiveConfig DecisiveConfigOf(const scenario::ScenarioSpec& spec) {
  return FromJson(ScenarioJson(spec), CampaignJson(spec));
}

bool DecisiveConfigFromMeta(const std::string& text, DecisiveConfig* out, std::string* error) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    *error = "not valid JSON";
    return false;
  }
  if (!j.contains("scenario") || !j["scenario"].is_object() || !j.contains("campaign") ||
      !j["campaign"].is_object()) {
    *error = "no `scenario` and `campaign` objects (not written by `spotsim run`)";
    return false;
  }
  *out = FromJson(j["scenario"], j["campaign"]);
  return true;
}

std::vector<std::string> ConfigDifferences(const DecisiveConfig& before, const DecisiveConfig& now) {
  std::vector<std::string> diff;
  std::set<std::string> keys;
  for (const auto& kv : before.world) keys.insert(kv.first);
  for (const auto& kv : now.world) keys.insert(kv.first);
  // A scenario key one side lacks (a meta.json written before that field existed) compares as the
  // field's default, the value of a default ScenarioSpec: a new field's default keeps the old
  // behaviour. A key without a default (none in a default spec) is a difference.
  static const DecisiveConfig kDefaults = DecisiveConfigOf(scenario::ScenarioSpec{});
  const auto value_of = [](const DecisiveConfig& c, const std::string& k) -> const std::string* {
    const auto it = c.world.find(k);
    if (it != c.world.end()) return &it->second;
    if (k.rfind("scenario.", 0) != 0) return nullptr;
    const auto d = kDefaults.world.find(k);
    return d == kDefaults.world.end() ? nullptr : &d->second;
  };
  for (const std::string& k : keys) {
    const std::string* a = value_of(before, k);
    const std::string* b = value_of(now, k);
    if (!a || !b || *a != *b) diff.push_back(k);
  }
  for (const auto& [name, opts] : now.methods) {
    const auto it = before.methods.find(name);
    if (it == before.methods.end()) continue;
    // A folder written before resolved options were recorded compares by its written options.
    const bool a_resolved = it->second.count("(resolved)") > 0, b_resolved = opts.count("(resolved)") > 0;
    if (a_resolved != b_resolved) continue;
    std::set<std::string> option_keys;
    for (const auto& kv : it->second) option_keys.insert(kv.first);
    for (const auto& kv : opts) option_keys.insert(kv.first);
    for (const std::string& k : option_keys) {
      const auto a = it->second.find(k), b = opts.find(k);
      const std::string av = a == it->second.end() ? "(unset)" : a->second;
      const std::string bv = b == opts.end() ? "(unset)" : b->second;
      if (av == bv) continue;
      diff.push_back("campaign.methods." + name + (k == "(base)" ? ".base" : k == "(plugin)" ? ".plugin.file_hash" : ".options." + k) + " (" + av + " vs " + bv + ")");
    }
  }
  return diff;
}

std::string ConfigHash(const DecisiveConfig& c) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto feed = [&h](const std::string& s) {
    for (unsigned char ch : s) h = (h ^ ch) * 0x100000001b3ULL;
    h = (h ^ 0xffu) * 0x100000001b3ULL;  // separator
  };
  for (const auto& [k, v] : c.world) {
    feed(k);
    feed(v);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string CompilerVersion() {
#ifdef __VERSION__
  return __VERSION__;
#else
  return "unknown";
#endif
}

std::string HostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string MetaJson(const PreparedCampaign& p, const std::string& start_utc, const std::string& end_utc,
                     const RunSummary* summary) {
  const scenario::ScenarioSpec& s = *p.spec;
  const RunOptions& o = p.options;
  json j;
  j["tool"] = "spotsim run";
  j["argv"] = o.argv;
  j["scenario_file"] = s.source_file;
  j["scenario"] = ScenarioJson(s);
  j["campaign"] = CampaignJson(s);
  j["config_hash"] = ConfigHash(DecisiveConfigOf(s));
  j["run"] = {{"out", o.out_dir},
              {"jobs", o.jobs},
              {"shard", std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count)},
              {"resume", o.resume},
              {"force_config", o.force_config},
              {"trace", o.trace},
              {"watchdog_s", p.watchdog_s},
              {"isolate", o.isolate},
              {"trials_in_campaign", p.all.size()},
              {"trials_to_run", p.todo.size()}};
  json seeds = json::array();
  std::set<std::pair<int, int>> seen;
  for (const PlannedTrial& t : p.all) {
    if (!seen.insert({t.obstacles, t.trial}).second) continue;
    seeds.push_back({{"obstacles", t.obstacles}, {"trial", t.trial}, {"seed", t.seed}});
  }
  j["trial_seeds"] = seeds;
  const std::string rev = p.git_revision.empty() ? GitRevision() : p.git_revision;
  j["git_revision"] = rev;
  j["compiler"] = CompilerVersion();
  j["host"] = HostName();
  j["start_utc"] = start_utc;
  j["end_utc"] = end_utc.empty() ? json(nullptr) : json(end_utc);
  if (summary) {
    j["summary"] = {{"planned", summary->planned}, {"skipped_resumed", summary->skipped}, {"ran", summary->ran},
                    {"success", summary->success}, {"errors", summary->errors},      {"wall_s", summary->wall_s}};
  }
  // Traces (issue 15): which were kept, where, and how much disk they take (at the end).
  j["traces"] = {{"mode", !o.trace ? "off" : o.trace_failures_only ? "failures" : "all"},
                 {"dir", o.trace ? json(o.out_dir + "/traces") : json(nullptr)}};
  if (summary) {
    j["traces"]["files"] = summary->trace_files;
    j["traces"]["bytes"] = summary->trace_bytes;
  }
  // History: every run into this folder, oldest first; a resume appends, never overwrites.
  json history = json::array();
  if (!p.previous_meta.empty()) {
    const json prev = json::parse(p.previous_meta, nullptr, false);
    if (prev.is_object() && prev.contains("history") && prev["history"].is_array()) {
      history = prev["history"];
    } else if (prev.is_object()) {  // a folder written before the history existed: its one run
      json e = {{"time_utc", prev.value("start_utc", "")}, {"argv", prev.value("argv", json::array())},
                {"binary_revision", prev.value("git_revision", "unknown")}};
      if (prev.contains("summary") && prev["summary"].is_object()) e["trials_run"] = prev["summary"].value("ran", 0);
      history.push_back(e);
    }
  }
  json entry = {{"time_utc", start_utc},
                {"argv", o.argv},
                {"binary_revision", rev},
                {"config_hash", j["config_hash"]},
                {"trials_to_run", p.todo.size()}};
  entry["trials_run"] = summary ? json(summary->ran) : json(nullptr);
  history.push_back(entry);
  j["history"] = history;
  // NaN and infinities (a watchdog or summary gone wrong) become null: the file stays valid JSON.
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

bool MakeDirs(const std::string& path, std::string* error) {
  std::string cur;
  std::stringstream ss(path);
  std::string part;
  if (!path.empty() && path[0] == '/') cur = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST) {
      *error = cur + ": " + std::strerror(errno);
      return false;
    }
  }
  return true;
}

bool ReadFileText(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  if (in) ss << in.rdbuf();
  *text = ss.str();
  return static_cast<bool>(in);
}

bool WriteFileAtomic(const std::string& path, const std::string& text, std::string* error) {
  // A name of this process alone (two writers never share a temporary), removed on any failure
  // so that nothing torn is left; every write, the sync and the close are checked (a full disk
  // or a file-size limit shows up at any of them: EFBIG, ENOSPC, EDQUOT).
  const std::string tmp = UniqueTempPath(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = tmp + ": " + std::strerror(errno);
    return false;
  }
  auto fail = [&](const std::string& what) {
    *error = path + ": " + what + ": " + std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    return false;
  };
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return fail("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return fail("sync failed");
  if (::close(fd) != 0) {
    *error = path + ": close failed: " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = path + ": " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace spot::campaign
