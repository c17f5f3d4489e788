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
  sub->add_option("--scenario", f->campaign.scenario_file, "scenario/campaign YAML file")->required();
  sub->add_option("--shards", f->shards, "number of shards (array tasks), each `spotsim run --shard I/N`")->required();
  sub->add_option("--out", f->out, "campaign folder: DIR/parts/I, DIR/slurm/, merged DIR/trials.csv")->required();
  sub->add_option("--method", f->campaign.methods, "methods, comma-separated (overrides the file)");
  sub->add_option("--obstacles", f->campaign.obstacles, "obstacle counts, comma-separated (overrides the file)");
  sub->add_option("--trials", f->campaign.trials, "trials per cell (overrides the file)");
  sub->add_option("--seed", f->campaign.seed, "campaign seed (overrides the file)");
  sub->add_option("--scheduler", f->scheduler, "slurm (default) | local | parallel");
  sub->add_option("--partition", f->partition, "Slurm partition (default: the cluster's)");
  sub->add_option("--time", f->time, "Slurm time limit per task, HH:MM:SS or D-HH:MM:SS");
  sub->add_option("--cpus-per-task", f->cpus_per_task, "CPUs per task = --jobs of each shard (default 1)");
  sub->add_option("--mem", f->mem, "Slurm memory per task, e.g. 2G (units K, M, G, T)");
  sub->add_option("--concurrent", f->concurrent, "local/parallel: shards at once (default: cores / cpus-per-task)");
  sub->add_flag("--dry-run", f->dry_run, "only write the scripts into DIR/slurm/");
  sub->add_flag("--resume", f->resume, "resubmit only the shards whose part is missing or incomplete");
  sub->callback([f, resolve, exit_code] { Guarded(exit_code, [&] { return Submit(*f, resolve); }); });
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
