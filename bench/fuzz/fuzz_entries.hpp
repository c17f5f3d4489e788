// The fuzzed entry points (bench/fuzz): each takes arbitrary bytes and must return without a
// crash, a hang or a sanitizer report, whatever the input. The libFuzzer drivers (fuzz_*.cpp,
// built with -DSPOT_BUILD_FUZZERS=ON under Clang) and the corpus replay test (corpus_test.cpp, in
// the normal suite) call the same functions.
#pragma once

#include <cstddef>
#include <cstdint>

namespace spot::fuzz {

// Scenario loader: YAML text in, the spec or FILE:LINE:COL diagnostics out.
void ScenarioText(const std::uint8_t* data, std::size_t size);
// Sweep expansion: the input is the body of campaign.sweep (YAML, indented under it) of a small
// fixed scenario. Checked: a loaded file has as many cells as the product of its lists, at most
// kMaxSweepCells, each name once; a refused one has only FILE:LINE:COL errors.
void SweepText(const std::uint8_t* data, std::size_t size);
// YAML documents with anchors and aliases: the input follows a fixed prelude that defines a few
// anchors (so that mutations reuse them). Checked: FILE:LINE:COL errors only; the reader's work
// is bounded by the expansion budget (libFuzzer's -timeout and -rss_limit_mb catch the rest).
void YamlAliasText(const std::uint8_t* data, std::size_t size);
// Trace reader: JSONL text in (ParseTrace, then frames at a few times).
void TraceText(const std::uint8_t* data, std::size_t size);
// trials.csv reader (the resume path): each line through ParseTrialRow, the whole text through
// ReadTrialsCsv (torn-last-line handling) via a temporary file.
void TrialsCsvText(const std::uint8_t* data, std::size_t size);
// A process planner's replies (docs/process-protocol.md): the first byte picks the decoder (hello,
// plan, or the f32le-base64 cloud encoding), the rest is the line a planner sent. Checked: a
// decoded hello speaks protocol 1 under a name; a decoded plan's status and mode count are the
// JSON's; a new trajectory is finite, starts at the request's start (1e-6 s, 1e-3 m), and holds
// the JSON's breaks and coefficients (or, from waypoints, a piece per gap starting at each
// waypoint's time, position and velocity); any other status carries none; a decoded cloud prints
// back to the same text.
void ProcessReplyText(const std::uint8_t* data, std::size_t size);
// spotsim's command line: the input split at newlines into arguments, parsed and checked by
// SpotsimMain with CliHooks::parse_only (nothing runs, nothing is written, no exit). Arguments
// holding '/' are dropped so that only the (empty) working directory can be named.
void SpotsimArgs(const std::uint8_t* data, std::size_t size);

}  // namespace spot::fuzz
