// CLI11 glue of `spotsim submit` and `spotsim status` (the work is in submit.hpp), so that
// spotsim.cpp needs one line per command.
#pragma once

#include "spot/cluster/submit.hpp"

namespace CLI {
class App;
}

namespace spot::cluster {

// Register `submit` on app:
//   spotsim submit --scenario F --shards N --out DIR [--method M,... --obstacles N,... --trials T
//                  --seed S --trace [all|failures] --watchdog-s S --no-isolate]
//                  [--scheduler slurm|local|parallel] [--partition P] [--time HH:MM:SS]
//                  [--cpus-per-task C] [--mem M] [--account A] [--qos Q] [--sbatch-arg OPT]...
//                  [--concurrent K] [--dry-run] [--resume]
//   spotsim submit --out DIR --resume   (everything else from DIR/slurm/submit.json)
// When chosen, app.parse() runs it and stores its exit code in *exit_code. `argv` is recorded.
CLI::App* AddSubmitCommand(CLI::App& app, ResolveCampaignFn resolve, std::vector<std::string> argv, int* exit_code);

// Register `status` on app: spotsim status DIR [--wait [--timeout-s S]].
CLI::App* AddStatusCommand(CLI::App& app, ResolveCampaignFn resolve, int* exit_code);

}  // namespace spot::cluster
