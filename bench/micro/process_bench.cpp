// One round trip of the process protocol (docs/process-protocol.md): encode a 30-obstacle
// `plan` request, send it, read and decode the reply. Planners: the trivial C++ echo
// (spot_echo_planner) and the Python example (examples/process/wait_or_go.py), each without and
// with the segmented cloud. Counters: the request's bytes and points.
#include <benchmark/benchmark.h>

#include <string>

#include "spot/process/process_planner.hpp"
#include "spot/scenario/world_gen.hpp"
#include "synthetic_request.hpp"

namespace spot {
namespace {

void BM_ProcessRoundTrip(benchmark::State& state) {
  const bool python = state.range(0) == 1;
  const bool cloud = state.range(1) == 1;
  const WorldDef world = scenario::GenerateWorld(scenario::ScenarioSpec{}, 30, 4321);
  PlanRequest req = bench::SyntheticRequest(world, Vec3(8, 0, 1.5), 10.0, {});
  process::ProcessPlannerOptions o;
  o.name = python ? "wait-or-go" : "echo";
  if (python) {
    o.command = {"python3", std::string(SPOT_SOURCE_DIR) + "/examples/process/wait_or_go.py"};
    o.options_json = cloud ? R"({"wants_cloud": true})" : "{}";
  } else {
    o.command = {SPOT_ECHO_PLANNER};
    if (cloud) o.command.push_back("--cloud");
  }
  o.context.bounds = req.bounds;
  process::ProcessPlanner planner(o);
  planner.reset(1);
  if (!planner.failure().empty()) {
    state.SkipWithError(planner.failure().c_str());
    return;
  }
  for (auto _ : state) {
    PlanResult out = planner.plan(req);
    if (out.status == PlanStatus::kError) {
      state.SkipWithError(out.message.c_str());
      break;
    }
    benchmark::DoNotOptimize(out);
  }
  state.counters["request_bytes"] = static_cast<double>(planner.last_request_bytes());
  state.counters["points"] = static_cast<double>(req.cloud.size());
  state.counters["obstacles"] = static_cast<double>(req.obstacles.size());
}
BENCHMARK(BM_ProcessRoundTrip)
    ->ArgNames({"python", "cloud"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace spot
