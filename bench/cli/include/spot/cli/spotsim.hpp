// The spotsim command line (README.md and results/SCHEMA.md, docs/modules.md): run, merge, table, validate.
// The trial function and the method check are injected, so that the same front end drives the
// real closed loop (bench/cli/main.cpp) and the test double (bench/campaign/tests).
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "spot/campaign/runner.hpp"
#include "spot/core/dynamic_limits.hpp"
#include "spot/scenario/scenario.hpp"

namespace spot::cli {

// One option of a method (`spotsim methods`).
struct MethodOptionInfo {
  std::string name, type, unit, default_value, doc;
  // Closed range of a number (infinite: unbounded).
  double min = -1e300, max = 1e300;
};
// A registered method, its declared caps (when it declares any), its options and its labels.
struct MethodInfo {
  std::string name;
  bool has_caps = false;
  DynamicLimits caps;
  std::vector<MethodOptionInfo> options;
  std::string label, latex_label;
  // Row in the paper's Table I (0: none).
  int paper_row = 0;
};

// What the front end needs from the rest of the program.
struct CliHooks {
  // Runs one trial (in a forked child). Required for `run`.
  campaign::TrialFunction run_trial;
  // nullopt when the method and its options are valid, else the problem at the method's (or the
  // option's) mark; a spec from a --method flag has no mark. loop::MethodRegistry::check has this
  // contract. When unset, a name is valid iff it is in method_names and it has no options.
  std::function<std::optional<Diagnostic>(const scenario::MethodSpec&)> check_method;
  // Known method names (for suggestions and --help).
  std::vector<std::string> method_names;
  // Every method with its options, for `spotsim methods` (may be empty: then names only).
  std::vector<MethodInfo> methods;
  // Declared caps by method name at the method's defaults (for `table`; may be empty).
  std::map<std::string, DynamicLimits> method_caps;
  // The methods a file without `campaign.methods` runs (the registry's paper methods, in order).
  std::vector<std::string> default_methods;
  // Every option of a valid method spec with its resolved value as text (meta.json
  // `resolved_options`); may be unset (then nothing is recorded).
  std::function<std::map<std::string, std::string>(const scenario::MethodSpec&)> resolve_method;
  // Loads planner plugins (`--plugin`, `campaign.plugins`) and refreshes every method hook above
  // with their methods; appends one message per refused plugin to *errors (then nothing of it is
  // registered). Paths already loaded are skipped. Unset: `--plugin` is refused.
  std::function<bool(const std::vector<std::string>& paths, std::vector<std::string>* errors)> load_plugins;
  // The plugin a registered method comes from: {path as given, file hash} (meta.json `plugin`);
  // absent for built-ins.
  std::map<std::string, std::pair<std::string, std::string>> method_plugins;
  // Stop after checking the command line (for `run`: after its flags and the scenario file are
  // checked, before anything is planned or written); returns 0 when it is valid. For the fuzzer
  // (bench/fuzz) and tests: nothing runs, nothing is written, the process never exits.
  bool parse_only = false;
};

// Exit codes: 0 success, 2 bad input (nothing written), 1 internal failure.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

// Parse argv and run the subcommand. Messages go to stderr, tables and `validate` results to stdout.
int SpotsimMain(int argc, char** argv, const CliHooks& hooks);

}  // namespace spot::cli
