// The resource flags of `spotsim submit` (--shards, --time, --mem, --cpus-per-task, --partition,
// --concurrent), checked before anything is written. Each parser returns "" when the text is
// valid (and stores the value), else the complete message `spotsim: error: --flag '...': ...`.
#pragma once

#include <string>

namespace spot::cluster {

// --shards N: an integer from 1 to 100000.
std::string ParseShardCount(const std::string& text, int* shards);

// --time: Slurm's wall-time limit as `HH:MM:SS` or `D-HH:MM:SS` (minutes and seconds below 60,
// at least one second in total). *seconds receives the limit.
std::string ParseWallTime(const std::string& text, long long* seconds);

// --mem: a positive integer with an optional unit K, M, G or T (Slurm's default unit is M),
// e.g. 500M, 4G. *megabytes receives the amount rounded up to whole MiB.
std::string ParseMemory(const std::string& text, long long* megabytes);

// --cpus-per-task C (also the --jobs of each shard): an integer from 1 to 1024.
std::string ParseCpusPerTask(const std::string& text, int* cpus);

// --concurrent K: shards run at once by --scheduler local/parallel, an integer from 1 to 4096.
std::string ParseConcurrent(const std::string& text, int* concurrent);

// --partition P: a Slurm partition name (letters, digits, `_`, `-`, `.`; not starting with `-`).
std::string CheckPartition(const std::string& text);

}  // namespace spot::cluster
