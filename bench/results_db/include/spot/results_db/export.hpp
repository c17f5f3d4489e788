// `spotsim export DIR... --sqlite FILE`: result folders into one SQLite database (schema: README
// "Results database" and SchemaSql() below). Several campaigns accumulate in one file; a campaign is
// identified by its world (config_hash), its methods with their options and the revision that flew
// its trials, so exporting it again, or a rerun of it, adds nothing. The file is written atomically
// (a copy is changed, fsynced and renamed over it; untouched when nothing is added).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace spot::results_db {

// The schema version in schema_info ('version').
inline constexpr int kSchemaVersion = 2;  // 2: failure_cause, max/rms_tracking_error_m

// The CREATE statements of the schema (idempotent: IF NOT EXISTS).
const std::string& SchemaSql();

struct ExportRequest {
  std::vector<std::string> dirs;
  std::string sqlite_path;
  // Declared options of each method with their default values as text (for methods.resolved_options).
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> method_defaults;
};

struct ExportSummary {
  int campaigns_added = 0, campaigns_known = 0;
  int trials_added = 0, trials_known = 0;
};

// Returns 0, 2 (bad input: a folder without trials.csv or meta.json, a file that is not such a
// database; nothing written) or 1 (internal failure), with *error.
int ExportSqlite(const ExportRequest& request, ExportSummary* summary, std::string* error);

}  // namespace spot::results_db
