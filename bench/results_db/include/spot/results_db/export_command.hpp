// CLI11 glue of `spotsim export DIR... --sqlite FILE` (the work is in export.hpp).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
}

namespace spot::results_db {

// `method_defaults`: declared options of each method with their defaults (methods.resolved_options).
// When chosen, app.parse() runs it and stores its exit code in *exit_code.
CLI::App* AddExportCommand(CLI::App& app, std::map<std::string, std::vector<std::pair<std::string, std::string>>> method_defaults,
                           int* exit_code);

}  // namespace spot::results_db
