// DIR/meta.json: what produced a result folder (results/SCHEMA.md "meta.json").
#pragma once

#include <map>
#include <string>
#include <vector>

#include "spot/campaign/runner.hpp"

namespace spot::campaign {

// The git revision this binary was built from (build_info.hpp: baked in at build time), with
// "-dirty" when tracked files had changed; "unknown" when built outside git.
std::string GitRevision();

// The compiler that built this binary (__VERSION__).
std::string CompilerVersion();

// This machine's host name.
std::string HostName();

// Now as ISO 8601 UTC, e.g. 2026-01-31T12:00:00Z.
std::string UtcNow();

// meta.json text for a prepared run; end_utc empty while the run is in progress.
std::string MetaJson(const PreparedCampaign& prepared, const std::string& start_utc,
                     const std::string& end_utc, const RunSummary* summary);

// Everything that decides a trial's outcome, flattened to "key -> canonical JSON value":
// `scenario.<field>...` for the resolved scenario without obstacles.counts (another count extends
// a campaign), `campaign.seed`, and `campaign.methods.<name>.options` per method. The trial count
// and the method list are not in it: more trials or another method extend the campaign.
struct DecisiveConfig {
  std::map<std::string, std::string> world;    // scenario.* and campaign.seed
  // Method name -> option name -> canonical value: its resolved options (every declared option,
  // meta.json `resolved_options`) when recorded, else the options as written; a variant also has
  // the key "(base)". "(resolved)" marks resolved ones: two methods compare only like with like.
  std::map<std::string, std::map<std::string, std::string>> methods;
};
DecisiveConfig DecisiveConfigOf(const scenario::ScenarioSpec& spec);
// The same, read back from a meta.json written by `spotsim run` (its `scenario` and `campaign`).
bool DecisiveConfigFromMeta(const std::string& meta_json_text, DecisiveConfig* out, std::string* error);
// The keys in which two configurations differ: every world key that differs or is missing on one
// side (a scenario key missing on one side compares as its field's default: a file written before
// the field existed), and for every method present in both each option (or its base) that differs, as
// `campaign.methods.NAME.options.KEY (A vs B)`. Empty: compatible.
std::vector<std::string> ConfigDifferences(const DecisiveConfig& before, const DecisiveConfig& now);
// FNV-1a hash (16 hex digits) of the world keys (scenario and seed): equal for every part of one
// campaign (shards, resumed runs, added methods or counts).
std::string ConfigHash(const DecisiveConfig& c);

// Create a folder and its parents (mkdir -p).
bool MakeDirs(const std::string& path, std::string* error);

// Write text to path atomically (temporary file, fsync, rename).
bool WriteFileAtomic(const std::string& path, const std::string& text, std::string* error);

// The whole file as text; false (and *text empty) when it cannot be opened.
bool ReadFileText(const std::string& path, std::string* text);

}  // namespace spot::campaign
