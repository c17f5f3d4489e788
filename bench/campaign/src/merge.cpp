#include "spot/campaign/merge.hpp"

#include <sys/stat.h>

#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "spot/campaign/csv.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/campaign/output_lock.hpp"

namespace spot::campaign {

namespace {

bool Exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

using nlohmann::json;

// "spotsim: error: merge: " + what, into *error; returns 2 (bad input).
int BadInput(std::string* error, const std::string& what) {
  *error = "spotsim: error: merge: " + what;
  return 2;
}

// What the sources' meta.json say together: each parsed, the decisive config of the first with
// the method options of all, and the union of their campaign methods in first-seen order.
struct SourceMetas {
  std::vector<json> metas;
  DecisiveConfig config;
  json methods = json::array();
};

// Add the campaign methods of one meta.json not seen yet.
void AddNewMethods(const json& m, std::map<std::string, bool>* seen, json* methods) {
  if (!m.contains("campaign") || !m["campaign"].contains("methods") || !m["campaign"]["methods"].is_array()) return;
  for (const json& mm : m["campaign"]["methods"]) {
    if (mm.is_object() && mm.contains("name") && mm["name"].is_string() && !(*seen)[mm["name"].get<std::string>()]) {
      (*seen)[mm["name"].get<std::string>()] = true;
      methods->push_back(mm);
    }
  }
}

// Every input must describe the same campaign: the same scenario and seed (config_hash) and the
// same options for a method present in two inputs. 0, or 2 with *error.
int ReadSourceMetas(const std::vector<std::string>& inputs, SourceMetas* out, std::string* error) {
  std::map<std::string, bool> method_seen;
  for (const std::string& dir : inputs) {
    std::string text;
    ReadFileText(dir + "/meta.json", &text);
    json m = json::parse(text, nullptr, false);
    DecisiveConfig c;
    std::string e;
    if (text.empty() || m.is_discarded() || !DecisiveConfigFromMeta(text, &c, &e)) {
      const std::string why = text.empty() ? std::string("missing or empty") : e.empty() ? std::string("not valid JSON") : e;
      return BadInput(error, dir + "/meta.json: " + why);
    }
    if (out->metas.empty()) {
      out->config = c;
    } else {
      const std::vector<std::string> diff = ConfigDifferences(out->config, c);
      if (!diff.empty()) {
        std::string keys;
        for (const std::string& k : diff) keys += (keys.empty() ? "" : ", ") + k;
        // The hash covers the scenario and seed only: when only method options differ it is the
        // same on both sides, and printing it twice would read as "equal".
        const std::string h1 = ConfigHash(c), h0 = ConfigHash(out->config);
        return BadInput(error, dir + " is another campaign than " + inputs.front() + " (" +
                                   (h1 != h0 ? "config_hash " + h1 + " vs " + h0 + "; " : "") + "differs in " + keys + ")");
      }
    }
    for (const auto& [name, opts] : c.methods) out->config.methods.emplace(name, opts);
    AddNewMethods(m, &method_seen, &out->methods);
    out->metas.push_back(std::move(m));
  }
  return 0;
}

// The rows of every input's trials.csv: one scenario, no torn row, no trial key twice. 0, or 2
// with *error.
int ReadSourceTrials(const std::vector<std::string>& inputs, std::vector<bench::TrialRecord>* all,
                     std::string* error) {
  std::map<std::string, std::pair<std::string, std::string>> seen;  // key -> (input, deterministic row)
  std::string scenario;
  for (const std::string& dir : inputs) {
    std::vector<bench::TrialRecord> rows;
    long torn = 0;
    if (!ReadTrialsCsv(dir + "/trials.csv", &rows, error, &torn)) return BadInput(error, *error);
    if (torn > 0) {
      return BadInput(error, dir + "/trials.csv ends in a torn row (an interrupted run): "
                                   "finish it with `spotsim run ... --resume` first");
    }
    for (bench::TrialRecord& r : rows) {
      if (scenario.empty()) scenario = r.scenario;
      if (r.scenario != scenario) {
        return BadInput(error, dir + " holds scenario '" + r.scenario + "' but another input holds '" + scenario + "'");
      }
      const std::string key = TrialKeyString(r.method, r.obstacles, r.trial, r.cell);
      const std::string det = DeterministicRow(r);
      auto [it, inserted] = seen.emplace(key, std::make_pair(dir, det));
      if (!inserted) {
        return BadInput(error, "trial " + key + " is in both " + it->second.first + " and " + dir +
                                   (it->second.second == det ? " (duplicate)" : " with different results (conflict)"));
      }
      all->push_back(std::move(r));
    }
  }
  return 0;
}

// One merged meta.json: the campaign (scenario and seed of the sources, the union of their
// methods), so that it can be merged or resumed again, and each source's meta.json parsed.
json MergedMeta(const std::vector<std::string>& inputs, const SourceMetas& src, std::size_t rows) {
  json j;
  j["tool"] = "spotsim merge";
  j["sources"] = inputs;
  j["rows"] = rows;
  j["config_hash"] = ConfigHash(src.config);
  if (src.metas.front().contains("scenario")) j["scenario"] = src.metas.front()["scenario"];
  json campaign = src.metas.front().value("campaign", json::object());
  campaign["methods"] = src.methods;
  j["campaign"] = campaign;
  j["git_revision"] = GitRevision();
  j["host"] = HostName();
  j["end_utc"] = UtcNow();
  j["source_meta"] = src.metas;
  return j;
}

}  // namespace

static int MergeInto(const std::vector<std::string>& inputs, const std::string& out_dir, int* rows_written,
                     std::string* error);

// 116 lines, left whole on purpose for now: its error messages are being moved to the shared
// Diagnostic type (issue 14, item 4); split it into read-metas / read-rows / write stages then.
int MergeResults(const std::vector<std::string>& inputs, const std::string& out_dir, int* rows_written,
                 std::string* error) {
  if (inputs.empty()) {
    *error = "spotsim: error: merge: no input folder";
    return 2;
  }
  if (out_dir.empty()) {
    *error = "spotsim: error: merge: --out is required";
    return 2;
  }
  OutputLock lock;
  std::string lock_error;
  if (lock.Acquire(out_dir, &lock_error) != OutputLock::Status::kHeld) return BadInput(error, "--out: " + lock_error);
  if (Exists(out_dir + "/trials.csv")) {
    lock.Release(true);
    *error = "spotsim: error: " + out_dir + "/trials.csv exists; merge into a new folder";
    return 2;
  }
  if (const int rc = MergeInto(inputs, out_dir, rows_written, error)) {
    lock.Release(true);  // a refused merge leaves no folder behind
    return rc;
  }
  return 0;
}

// Read, check and write, with the lock held and no trials.csv in out_dir.
static int MergeInto(const std::vector<std::string>& inputs, const std::string& out_dir, int* rows_written,
              std::string* error) {
  SourceMetas src;
  if (const int rc = ReadSourceMetas(inputs, &src, error)) return rc;
  std::vector<bench::TrialRecord> all;
  if (const int rc = ReadSourceTrials(inputs, &all, error)) return rc;
  SortCanonical(&all);
  std::string e;
  if (!MakeDirs(out_dir, &e)) {
    *error = "spotsim: error: merge: cannot create " + out_dir + ": " + e;
    return 1;
  }
  // trials.csv is the commit point: meta.json first, so that a kill leaves either no
  // trials.csv (the merge can simply be run again) or both files whole.
  const json j = MergedMeta(inputs, src, all.size());
  if (!WriteFileAtomic(out_dir + "/meta.json", j.dump(2, ' ', false, json::error_handler_t::replace) + "\n", error)) {
    return 1;
  }
  if (!WriteTrialsCsvAtomic(out_dir + "/trials.csv", all, error)) return 1;
  if (rows_written) *rows_written = static_cast<int>(all.size());
  return 0;
}

}  // namespace spot::campaign
