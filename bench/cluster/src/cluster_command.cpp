// CLI11 glue for submit and status: every value is taken as text and checked by Submit/Status,
// so that each complaint reads "spotsim: error: --flag '...': ..." and exits 2.
#include "spot/cluster/cluster_command.hpp"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>
#include <memory>

namespace spot::cluster {

namespace {

template <typename Fn>
void Guarded(int* exit_code, Fn fn) {
  try {
    *exit_code = fn();
  } catch (const std::exception& e) {
    std::cerr << "spotsim: internal error: " << e.what() << "\n";
    *exit_code = 1;
  }
}

}  // namespace

CLI::App* AddSubmitCommand(CLI::App& app, ResolveCampaignFn resolve, std::vector<std::string> argv, int* exit_code) {
  auto f = std::make_shared<SubmitFlags>();
  f->argv = std::move(argv);
  CLI::App* sub = app.add_subcommand("submit", "run a campaign as N shards: a Slurm job array (default), local processes or a GNU parallel job list");
  sub->add_option("--scenario", f->campaign.scenario_file, "scenario/campaign YAML file (with --resume: from submit.json)");
  sub->add_option("--shards", f->shards, "number of shards (array tasks), each `spotsim run --shard I/N` (with --resume: from submit.json)");
  sub->add_option("--out", f->out, "campaign folder: DIR/parts/I, DIR/slurm/, merged DIR/trials.csv")->required();
  sub->add_option("--method", f->campaign.methods, "methods, comma-separated (overrides the file)");
  sub->add_option("--obstacles", f->campaign.obstacles, "obstacle counts, comma-separated (overrides the file)");
  sub->add_option("--trials", f->campaign.trials, "trials per cell (overrides the file)");
  sub->add_option("--seed", f->campaign.seed, "campaign seed (overrides the file)");
  CLI::Option* trace = sub->add_option("--trace", f->campaign.trace,
                                       "as run's: traces of every trial (alone) or of the failed ones (failures), merged into DIR/traces")
                           ->expected(0, 1)
                           ->type_name("[all|failures]");
  sub->add_option("--watchdog-s", f->campaign.watchdog_s, "as run's: per-trial wall-time limit [s]");
  auto plugins = std::make_shared<std::vector<std::string>>();
  sub->add_option("--plugin", *plugins, "as run's: load a planner plugin (repeatable; the path travels to every task)")
      ->type_name("PATH");
  auto no_isolate = std::make_shared<bool>(false);
  sub->add_flag("--no-isolate", *no_isolate, "as run's: trials in the task's process (debugging)");
  CLI::Option* sched = sub->add_option("--scheduler", f->scheduler, "slurm (default) | local | parallel");
  sub->add_option("--partition", f->partition, "Slurm partition (default: the cluster's)");
  sub->add_option("--time", f->time, "Slurm time limit per task, HH:MM:SS or D-HH:MM:SS");
  CLI::Option* cpus = sub->add_option("--cpus-per-task", f->cpus_per_task, "CPUs per task = --jobs of each shard (default 1)");
  sub->add_option("--mem", f->mem, "Slurm memory per task, e.g. 2G (units K, M, G, T)");
  sub->add_option("--account", f->account, "Slurm account to charge (sbatch --account)");
  sub->add_option("--qos", f->qos, "Slurm quality of service (sbatch --qos)");
  sub->add_option("--sbatch-arg", f->sbatch_args, "one more sbatch option for every job, e.g. --sbatch-arg=--constraint=avx2 (repeatable)")
      ->allow_extra_args(false)
      ->type_name("OPTION");
  sub->add_option("--concurrent", f->concurrent, "local/parallel: shards at once (default: cores / cpus-per-task)");
  sub->add_flag("--dry-run", f->dry_run, "only write the scripts into DIR/slurm/");
  sub->add_flag("--resume", f->resume,
                "resubmit only the shards whose part is missing or incomplete; flags not given come from DIR/slurm/submit.json");
  sub->callback([f, resolve, exit_code, trace, sched, cpus, no_isolate, plugins] {
    if (trace->count() > 0 && f->campaign.trace.empty()) f->campaign.trace = "all";
    for (const std::string& p : *plugins) f->campaign.plugins += (f->campaign.plugins.empty() ? "" : ",") + p;
    if (*no_isolate) f->campaign.no_isolate = "1";
    if (f->resume) {  // not given: from submit.json
      if (sched->count() == 0) f->scheduler.clear();
      if (cpus->count() == 0) f->cpus_per_task.clear();
    }
    Guarded(exit_code, [&] { return Submit(*f, resolve); });
  });
  return sub;
}

CLI::App* AddStatusCommand(CLI::App& app, ResolveCampaignFn resolve, int* exit_code) {
  auto f = std::make_shared<StatusFlags>();
  CLI::App* sub = app.add_subcommand("status", "per-shard progress (trials done / expected) and Slurm state of a submitted campaign");
  sub->add_option("dir", f->dir, "campaign folder given to `submit --out`")->required();
  sub->add_flag("--wait", f->wait, "wait until no job of the campaign is queued or running");
  sub->add_option("--timeout-s", f->timeout_s, "with --wait: give up after S seconds (exit 1)");
  sub->callback([f, resolve, exit_code] { Guarded(exit_code, [&] { return Status(*f, resolve); }); });
  return sub;
}

}  // namespace spot::cluster
