// DIR/meta.json: what produced a result folder (results/SCHEMA.md "meta.json").
#pragma once

#include <string>
#include <vector>

#include "spot/campaign/runner.hpp"

namespace spot::campaign {

// `git rev-parse HEAD` of the source tree (SPOT_SOURCE_DIR, else the working directory), with
// "-dirty" when `git status --porcelain` reports changes; "unknown" when git is unavailable.
std::string GitRevision();

// The compiler that built this binary (__VERSION__).
std::string CompilerVersion();

// This machine's host name.
std::string HostName();

// Now as ISO 8601 UTC, e.g. 2026-01-31T12:00:00Z.
std::string UtcNow();

// A JSON string literal (quoted, escaped).
std::string JsonString(const std::string& s);

// meta.json text for a prepared run; end_utc empty while the run is in progress.
std::string MetaJson(const PreparedCampaign& prepared, const std::string& start_utc,
                     const std::string& end_utc, const RunSummary* summary);

// Write text to path atomically (temporary file, fsync, rename).
bool WriteFileAtomic(const std::string& path, const std::string& text, std::string* error);

}  // namespace spot::campaign
