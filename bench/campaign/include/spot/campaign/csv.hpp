// trials.csv: the row format of results/SCHEMA.md, reading (tolerant of a torn last line) and
// the canonical order used for comparisons (cell, method, obstacles, trial).
#pragma once

#include "spot/diagnostic/diagnostic.hpp"

#include <string>
#include <vector>

#include "spot/bench/trial.hpp"

namespace spot::campaign {

// The columns of trials.csv, in order (results/SCHEMA.md).
const std::vector<std::string>& TrialCsvColumns();

// The header line, newline-terminated.
std::string TrialCsvHeader();

// One row, newline-terminated. Floats: fixed 6 decimals (deterministic in text; -0 printed as 0);
// plan_ms_* and wall_s with 3 decimals. The message is always quoted, newlines become spaces, so
// that a row is exactly one line.
std::string FormatTrialRow(const bench::TrialRecord& r);
// The `failure_cause` text written for a row: empty on success; the record's cause, or the one its
// outcome implies (rows made outside the loop, e.g. a runner's error row); empty for a collision
// read from a file without the column (only the loop can attribute a collision).
std::string FailureCauseText(const bench::TrialRecord& r);

// Parse one row (without its newline). False with *error when malformed.
bool ParseTrialRow(const std::string& line, bench::TrialRecord* out, std::string* error);

// Outcome / collision names back to enums. False when unknown.
bool ParseOutcome(const std::string& s, bench::Outcome* out);
bool ParseCollisionWith(const std::string& s, bench::CollisionWith* out);

// Read a trials.csv. A last line without newline is torn (written when a run was killed): it is
// skipped and reported in *torn_tail_bytes (the file is not modified). A missing file is an error.
// Header mismatch or a malformed complete row is an error naming the line.
bool ReadTrialsCsv(const std::string& path, std::vector<bench::TrialRecord>* rows, Diagnostic* error,
                   long* torn_tail_bytes = nullptr);
// The same with the problem as text (FormatDiagnostic; "PATH: cannot open" for a missing file).
bool ReadTrialsCsv(const std::string& path, std::vector<bench::TrialRecord>* rows, std::string* error,
                   long* torn_tail_bytes = nullptr);

// Sort rows into the canonical order: cell, method (byte order), obstacles, trial.
void SortCanonical(std::vector<bench::TrialRecord>* rows);

// The row with the non-deterministic columns (plan_ms_median, plan_ms_max, wall_s) blanked:
// equal between two runs of the same campaign whatever --jobs or --shard.
std::string DeterministicRow(const bench::TrialRecord& r);

// Write header + rows to path atomically (temporary file, fsync, rename). False with *error.
bool WriteTrialsCsvAtomic(const std::string& path, const std::vector<bench::TrialRecord>& rows,
                          std::string* error);

// The (cell, method, obstacles, trial) key of a row as one string, e.g. "spot/10/3" (no cell) or
// "latency_s=0.2/spot/10/3".
std::string TrialKeyString(const std::string& method, int obstacles, int trial, const std::string& cell = "");

}  // namespace spot::campaign
