// Campaign runner costs: world generation, CSV rows, and the per-trial overhead of process
// isolation (fork + pipe + row append with fdatasync) measured with a trial that does nothing.
// Compare the last with the wall time of a real trial (straight: ~0.3 s) for the runner's overhead.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "spot/campaign/csv.hpp"
#include "spot/campaign/runner.hpp"
#include "spot/scenario/world_gen.hpp"

namespace {

spot::scenario::ScenarioSpec PaperLike() {
  spot::scenario::ScenarioSpec s;  // defaults are the paper scenario
  s.name = "bench";
  s.campaign.methods.resize(1);
  s.campaign.methods[0].name = "noop";
  return s;
}

void BM_GenerateWorld(benchmark::State& state) {
  const spot::scenario::ScenarioSpec spec = PaperLike();
  const int n = static_cast<int>(state.range(0));
  std::uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(spot::scenario::GenerateWorld(spec, n, seed++));
}
BENCHMARK(BM_GenerateWorld)->Arg(10)->Arg(30);

void BM_FormatAndParseTrialRow(benchmark::State& state) {
  spot::bench::TrialRecord r;
  r.scenario = "paper";
  r.method = "spot";
  r.path_length_m = 16.77;
  r.message = "hit cylinder 3";
  for (auto _ : state) {
    const std::string row = spot::campaign::FormatTrialRow(r);
    spot::bench::TrialRecord back;
    std::string e;
    benchmark::DoNotOptimize(spot::campaign::ParseTrialRow(row.substr(0, row.size() - 1), &back, &e));
  }
}
BENCHMARK(BM_FormatAndParseTrialRow);

// One iteration = a campaign of 20 no-op trials in forked children; reported per trial.
void BM_IsolatedTrialOverhead(benchmark::State& state) {
  spot::scenario::ScenarioSpec spec = PaperLike();
  spec.obstacles.counts = {10};
  spec.campaign.trials = 20;
  const std::string dir = "/tmp/spot_campaign_bench_" + std::to_string(::getpid());
  const spot::campaign::TrialFunction noop = [](const spot::bench::TrialConfig&) {
    spot::bench::TrialRecord r;
    r.outcome = spot::bench::Outcome::kSuccess;
    return r;
  };
  for (auto _ : state) {
    state.PauseTiming();
    std::system(("rm -rf " + dir).c_str());
    spot::campaign::RunOptions o;
    o.out_dir = dir;
    o.jobs = static_cast<int>(state.range(0));
    o.progress = spot::campaign::ProgressMode::kNever;
    spot::campaign::PreparedCampaign p;
    std::vector<std::string> errors;
    spot::campaign::PrepareCampaign(spec, o, &p, &errors);
    state.ResumeTiming();
    std::string error;
    spot::campaign::RunSummary summary;
    if (!spot::campaign::ExecuteCampaign(p, noop, &summary, &error)) state.SkipWithError(error.c_str());
  }
  state.SetItemsProcessed(state.iterations() * spec.campaign.trials);
  std::system(("rm -rf " + dir).c_str());
}
BENCHMARK(BM_IsolatedTrialOverhead)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
