// BM_TrajOptRecorded/<method>/<backend>: every recorded problem of a method (bench/micro/data,
// recorded from real spot and super-5 trials by spot_record_trajopt) solved once per iteration by
// one L-BFGS backend. Counters: mean evaluations per problem and the number solved. The figures of
// record are instruction counts (spot_optimizer_table under callgrind, results/bench/optimizer.md);
// wall time here is for a quiet machine only.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <vector>

#include "recorded_problems.hpp"

namespace {

using namespace spot;

const std::vector<bench_micro::RecordedProblem>& Problems() {
  static const std::vector<bench_micro::RecordedProblem> problems = [] {
    std::vector<bench_micro::RecordedProblem> p;
    std::string error;
    if (!bench_micro::ReadRecordedProblems(bench_micro::RecordedProblemsPath(SPOT_SOURCE_DIR), &p, &error))
      std::fprintf(stderr, "%s\n", error.c_str());
    return p;
  }();
  return problems;
}

void BM_TrajOptRecorded(benchmark::State& state, const char* method, LbfgsBackend backend) {
  std::vector<TrajOptProblem> mine;
  for (const bench_micro::RecordedProblem& rp : Problems())
    if (rp.method == method) {
      mine.push_back(rp.problem);
      mine.back().options.backend = backend;
    }
  if (mine.empty()) {
    state.SkipWithError("no recorded problems for this method");
    return;
  }
  double evaluations = 0.0, solved = 0.0;
  for (auto _ : state) {
    evaluations = solved = 0.0;
    for (const TrajOptProblem& p : mine) {
      const TrajOptResult r = OptimizeInCorridor(p);
      evaluations += r.evaluations;
      solved += r.status == TrajOptStatus::kSuccess ? 1.0 : 0.0;
      benchmark::DoNotOptimize(r.cost);
    }
  }
  state.counters["evals_per_problem"] = evaluations / static_cast<double>(mine.size());
  state.counters["solved"] = solved;
  state.counters["problems"] = static_cast<double>(mine.size());
}
BENCHMARK_CAPTURE(BM_TrajOptRecorded, spot/nlopt, "spot", LbfgsBackend::kNlopt)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajOptRecorded, spot/liblbfgs, "spot", LbfgsBackend::kLiblbfgs)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajOptRecorded, spot/lbfgspp, "spot", LbfgsBackend::kLbfgspp)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajOptRecorded, super-5/nlopt, "super-5", LbfgsBackend::kNlopt)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajOptRecorded, super-5/liblbfgs, "super-5", LbfgsBackend::kLiblbfgs)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajOptRecorded, super-5/lbfgspp, "super-5", LbfgsBackend::kLbfgspp)->Unit(benchmark::kMillisecond);

}  // namespace
