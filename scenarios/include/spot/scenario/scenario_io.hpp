// Reading and validating scenario/campaign files (YAML; the schema is in scenarios/README section
// of the top-level README and in results/SCHEMA.md "Scenario files"). This is the only place
// yaml-cpp is used: callers get plain ScenarioSpec structs and a list of diagnostics.
//
// Contract: validation never stops at the first problem. Every error is reported with the 1-based
// line and column of the offending node, as `FILE:LINE:COL: error: <key path>: <message>`:
// syntax errors, unknown keys (with a "did you mean" suggestion), duplicate keys, wrong types,
// out-of-range values, inconsistent pairs (lo > hi, rates that do not divide). Method names and
// options are NOT checked here (the method registry lives in bench/); a file without
// `campaign.methods` leaves the list empty with `methods_default` set, and the command line fills
// in the registry's paper methods.
#pragma once

#include <string>
#include <vector>

#include "spot/scenario/scenario.hpp"

namespace spot::scenario {

// One validation error with where it was found (the project's one Diagnostic type).
using spot::Diagnostic;
using spot::FormatDiagnostic;

// The outcome of reading one file: the spec (defaults where keys are absent) and its errors.
struct LoadResult {
  ScenarioSpec spec;
  std::vector<Diagnostic> errors;
  // True when there is no error.
  bool ok() const { return errors.empty(); }
};

// Bounds on what a scenario file may make the reader do (results/SCHEMA.md "Limits"), so that a
// small file can never take long or much memory: beyond them the file is refused with an error
// at the node where the bound was crossed, before anything is expanded.
// - YAML nodes visited with aliases expanded: at most the file's bytes + kYamlNodeSlack, and
//   nested at most kYamlMaxDepth deep (a "billion laughs" of nested aliases is refused).
// - Sweep cells (the product of campaign.sweep's list lengths, or campaign.cells' length): at
//   most kMaxSweepCells, and cells x the nodes of one cell's scenario at most kMaxSweepWork.
inline constexpr long long kYamlNodeSlack = 10000;
inline constexpr int kYamlMaxDepth = 64;
inline constexpr long long kMaxSweepCells = 10000;
inline constexpr long long kMaxSweepWork = 2000000;

// A method option value from its text, typed as a scenario file types it: a quoted scalar is a
// string; true/false a bool; a finite number a double; anything else a string. (The mark is empty.)
OptionValue TypeOptionScalar(const std::string& text, bool quoted);

// Read and validate a scenario file. A missing/unreadable file is one diagnostic at line 0.
LoadResult LoadScenarioFile(const std::string& path);

// Parse and validate YAML text; file_name is used in marks only.
LoadResult ParseScenarioText(const std::string& text, const std::string& file_name);

// Levenshtein distance (insert, delete, substitute all cost 1).
int EditDistance(const std::string& a, const std::string& b);

// The candidate closest to key by edit distance when it is close enough to be a likely typo
// (distance <= max(2, |key| / 3)); empty when none is.
std::string SuggestClosest(const std::string& key, const std::vector<std::string>& candidates);

// Enum names as written in the files.
const char* to_string(VelocityModel m);
const char* to_string(SensorKind k);
const char* to_string(LatencyModel m);

}  // namespace spot::scenario
