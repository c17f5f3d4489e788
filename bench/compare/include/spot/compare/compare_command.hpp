// CLI11 glue of `spotsim compare` (the work is in compare.hpp), so that spotsim.cpp needs one line:
//   spotsim compare DIR [DIR...] [--methods A,B,...] [--reference A] [--as CAMPAIGN:method=label,...]
//                   [--format md|csv|json]
// Output on stdout; bad input (unpaired campaigns, unknown method) exit 2 with the reason on stderr.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace spot::compare {

// When chosen, app.parse() runs it and stores its exit code in *exit_code. preferred_references:
// the methods a default --reference is chosen from, in order (the registry's paper methods).
CLI::App* AddCompareCommand(CLI::App& app, int* exit_code, std::vector<std::string> preferred_references = {});

}  // namespace spot::compare
