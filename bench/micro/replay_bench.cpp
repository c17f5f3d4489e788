// Replay benchmarks, the figures of record for planning cost: a real 30-obstacle paper trial's
// sequence of plan requests (bench/micro/data/replay/<method>.spotreq, recorded by
// spot_record_requests) through a fresh planner of the current build, call by call. One iteration
// is the whole sequence; the counters are per call (thread CPU time of plan()): the median and the
// max over calls of each call's median over the iterations, overall and per mode the call ran in
// (SPOT: initial, incremental, backup, as they occur, and hover, whose calls search from scratch
// again). Open loop: the requests are the old flight's
// (its states and clouds), whatever the planner answers now (request_replay.hpp).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "request_replay.hpp"
#include "spot/bench/median.hpp"

namespace {

using namespace spot;
using bench_micro::ReplayedCall;

const trace::RequestRecording* LoadRecording(const std::string& method, std::string* error) {
  static std::map<std::string, trace::RequestRecording> cache;
  auto it = cache.find(method);
  if (it != cache.end()) return &it->second;
  trace::RequestRecording rec;
  if (!trace::ReadRequestRecording(bench_micro::ReplayRecordingPath(SPOT_SOURCE_DIR, method), &rec, error))
    return nullptr;
  return &cache.emplace(method, std::move(rec)).first->second;
}

// Median and max over calls, in ms, under `prefix`.
void SetCallCounters(benchmark::State& state, const std::string& prefix, std::vector<double> per_call_ms) {
  state.counters[prefix + "calls"] = static_cast<double>(per_call_ms.size());
  if (per_call_ms.empty()) return;
  state.counters[prefix + "max_ms"] = *std::max_element(per_call_ms.begin(), per_call_ms.end());
  state.counters[prefix + "median_ms"] = bench::Median(std::move(per_call_ms));
}

void BM_Replay(benchmark::State& state, const std::string& method) {
  std::string error;
  const trace::RequestRecording* rec = LoadRecording(method, &error);
  if (!rec) {
    state.SkipWithError(error.c_str());
    return;
  }
  const loop::MethodRegistry methods = loop::BuiltinMethods();
  // cpu_ms[call][iteration]; the modes of the last iteration.
  std::vector<std::vector<double>> cpu_ms(rec->calls.size());
  std::vector<PlannerMode> modes(rec->calls.size(), PlannerMode::kInitial);
  for (auto _ : state) {
    state.PauseTiming();
    std::unique_ptr<Planner> planner = bench_micro::FreshPlanner(*rec, methods, &error);
    if (!planner) {
      state.SkipWithError(error.c_str());
      return;
    }
    state.ResumeTiming();
    const std::vector<ReplayedCall> calls = bench_micro::Replay(*rec, planner.get(), false);
    for (std::size_t k = 0; k < calls.size(); ++k) {
      cpu_ms[k].push_back(calls[k].cpu_ms);
      modes[k] = calls[k].mode;
    }
  }
  std::vector<double> all;
  std::map<PlannerMode, std::vector<double>> by_mode;
  for (std::size_t k = 0; k < cpu_ms.size(); ++k) {
    if (cpu_ms[k].empty()) continue;
    const double ms = bench::Median(cpu_ms[k]);
    all.push_back(ms);
    by_mode[modes[k]].push_back(ms);
  }
  SetCallCounters(state, "", all);
  for (PlannerMode m : {PlannerMode::kInitial, PlannerMode::kIncremental, PlannerMode::kBackup, PlannerMode::kHover}) {
    auto it = by_mode.find(m);
    if (it != by_mode.end()) SetCallCounters(state, std::string(to_string(m)) + "_", it->second);
  }
}

BENCHMARK_CAPTURE(BM_Replay, spot, std::string("spot"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Replay, sogm, std::string("sogm"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Replay, super_5, std::string("super-5"))->Unit(benchmark::kMillisecond);

}  // namespace
