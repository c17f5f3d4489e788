// Microbenchmarks of SPOT's planning cycle (planner/spot): one full Initial cycle (clearance map,
// ST-RRT* from scratch, corridor, MINCO, commit and re-root) and one Incremental cycle (map, safety
// monitor, tree evaluation and refinement) on a synthetic request of a 20-obstacle paper world seen
// by an analytic 360 x 20 lidar (6 m, +-30 deg, 0.4 m above the body).
// Run: build/bin/spot_micro --benchmark_filter=Spot --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "spot/spot/spot_planner.hpp"
#include "spot/scenario/scenario.hpp"
#include "spot/scenario/world_gen.hpp"
#include "spot/world/world_def.hpp"
#include "synthetic_request.hpp"

namespace spot {
namespace {

using bench::SyntheticRequest;

WorldDef World20() { return scenario::GenerateWorld(scenario::ScenarioSpec{}, 20, 1234); }

// Initial mode: a fresh planner plans from the start at rest.
void BM_SpotInitialCycle(benchmark::State& state) {
  const WorldDef world = World20();
  const PlanRequest req = SyntheticRequest(world, world.start, 0.0, {});
  std::uint64_t seed = 0;
  double ok = 0, runs = 0;
  for (auto _ : state) {
    SpotPlanner planner;
    planner.reset(++seed);
    const PlanResult r = planner.plan(req);
    benchmark::DoNotOptimize(r.trajectory);
    ok += r.mode == PlannerMode::kIncremental ? 1 : 0;
    runs += 1;
  }
  state.counters["success"] = ok / runs;
  state.counters["cloud_points"] = static_cast<double>(req.cloud.size());
}
BENCHMARK(BM_SpotInitialCycle)->Unit(benchmark::kMillisecond);

// Incremental mode: 1 s into the flight, a refinement cycle (the common case of a planning call).
void BM_SpotIncrementalCycle(benchmark::State& state) {
  const WorldDef world = World20();
  const PlanRequest req0 = SyntheticRequest(world, world.start, 0.0, {});
  SpotPlanner probe;
  probe.reset(1);
  const PlanResult first = probe.plan(req0);
  if (first.status != PlanStatus::kNewTrajectory) {
    state.SkipWithError("initial plan failed");
    return;
  }
  const PlanRequest req1 = SyntheticRequest(world, world.start, 1.0, first.trajectory);
  double keep = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    SpotPlanner planner;
    planner.reset(1);
    planner.plan(req0);
    state.ResumeTiming();
    const PlanResult r = planner.plan(req1);
    benchmark::DoNotOptimize(r.work);
    keep += r.status == PlanStatus::kKeepTrajectory ? 1 : 0;
    runs += 1;
  }
  state.counters["kept"] = keep / runs;
}
BENCHMARK(BM_SpotIncrementalCycle)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spot
