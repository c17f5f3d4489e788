// `spotsim merge DIR... --out DIR`: join the trials.csv of shard (or partial) runs.
#pragma once

#include <string>
#include <vector>

namespace spot::campaign {

// Merge the inputs' trials.csv into out_dir/trials.csv (canonical order) and out_dir/meta.json
// (listing the sources and embedding their meta.json). Rejects, before writing anything: an
// unreadable input, rows of different scenarios, the same (method, obstacles, trial) twice
// (identical or conflicting), an out_dir that already holds trials.csv. Returns 0 on success,
// 2 on bad input, 1 on an internal failure; *error holds the message.
int MergeResults(const std::vector<std::string>& inputs, const std::string& out_dir, int* rows_written,
                 std::string* error);

}  // namespace spot::campaign
