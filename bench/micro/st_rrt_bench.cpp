// Microbenchmarks of planner/st_rrt: ST-RRT* cost per 1000 samples (target <= 5 ms) in a paper-like
// world (16 x 16 m, 20 or 30 moving cylinders sampled on their surface, sensing from the start).
// Run: build/bin/spot_micro --benchmark_filter=StRrt --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "spot/core/rng.hpp"
#include "spot/st_rrt/st_rrt_star.hpp"
#include "spot/world/world_def.hpp"

namespace spot {
namespace {

ClearanceMap PaperLikeMap(int cylinders, std::uint64_t seed, const Vec3& origin) {
  Rng rng(seed);
  std::vector<Vec3> dyn, vel, stat;
  for (int i = 0; i < cylinders; ++i) {
    Vec2 c{rng.uniform(0, 16), rng.uniform(-8, 8)};
    if ((c - Vec2(0, 0)).norm() < 2.5 || (c - Vec2(16, 0)).norm() < 2.5) continue;
    const double r = 0.5 * rng.uniform(0.4, 1.0);
    const double speed = rng.uniform(0, 0.5), heading = rng.uniform(0, 6.283185307179586);
    const Vec3 v(speed * std::cos(heading), speed * std::sin(heading), 0.0);
    const int around = std::max(8, static_cast<int>(6.283185307179586 * r / 0.2));
    for (int k = 0; k < around; ++k) {
      const double a = 6.283185307179586 * k / around;
      for (double z = 0.0; z <= 5.0; z += 0.3) {
        const Vec3 p(c.x() + r * std::cos(a), c.y() + r * std::sin(a), z);
        if ((p - origin).norm() > 6.0) continue;  // sensing range
        dyn.push_back(p);
        vel.push_back(v);
      }
    }
  }
  for (double x = -1; x <= 17; x += 0.2) {
    for (double y = -9; y <= 9; y += 0.2) {
      const Vec3 p(x, y, 0.0);
      if ((p - origin).norm() <= 6.0) stat.push_back(p);  // the ground
    }
  }
  return ClearanceMap(stat, dyn, vel, 0.0, origin, ClearanceOptions{});
}

StRrtProblem PaperProblem() {
  StRrtProblem p;
  p.start = Vec3(0, 0, 1.5);
  p.goal = Vec3(16, 0, 1.5);
  p.bounds.lo = Vec3(-2, -8, 0.8);
  p.bounds.hi = Vec3(18, 8, 3.0);
  return p;
}

// Initial mode: a fresh tree, state.range(1) samples (reported per 1000 samples).
void BM_StRrtPlan(benchmark::State& state) {
  const StRrtProblem prob = PaperProblem();
  const ClearanceMap map = PaperLikeMap(static_cast<int>(state.range(0)), 11, prob.start);
  const std::int64_t samples = state.range(1);
  std::uint64_t seed = 0;
  double nodes = 0, solved = 0, runs = 0;
  for (auto _ : state) {
    Rng rng(seed++);
    StRrtStar rrt;
    const StRrtResult r = rrt.plan(prob, map, rng, samples);
    nodes += r.num_nodes;
    solved += r.status == StRrtStatus::kSolved;
    runs += 1;
  }
  state.counters["nodes"] = nodes / runs;
  state.counters["solved"] = solved / runs;
  // Time per 1000 samples = reported time * 1000 / samples.
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_StRrtPlan)->Args({20, 1000})->Args({30, 1000})->Args({30, 5000})->Unit(benchmark::kMillisecond);

// Incremental mode: 1000 more samples into a tree that already holds 5000 samples' worth.
void BM_StRrtRefine1000(benchmark::State& state) {
  const StRrtProblem prob = PaperProblem();
  const ClearanceMap map = PaperLikeMap(30, 11, prob.start);
  Rng rng(1);
  StRrtStar base;
  base.plan(prob, map, rng, 5000);
  for (auto _ : state) {
    state.PauseTiming();
    StRrtStar rrt;
    Rng r2(2);
    rrt.plan(prob, map, r2, 5000);
    state.ResumeTiming();
    rrt.refine(map, r2, 1000);
    benchmark::DoNotOptimize(rrt.best_cost());
  }
}
BENCHMARK(BM_StRrtRefine1000)->Unit(benchmark::kMillisecond)->Iterations(20);

// Evaluate against a new map (every node re-checked).
void BM_StRrtEvaluate(benchmark::State& state) {
  const StRrtProblem prob = PaperProblem();
  const ClearanceMap map = PaperLikeMap(30, 11, prob.start);
  const ClearanceMap map2 = PaperLikeMap(30, 12, prob.start);
  for (auto _ : state) {
    state.PauseTiming();
    StRrtStar rrt;
    Rng rng(3);
    rrt.plan(prob, map, rng, 5000);
    state.ResumeTiming();
    benchmark::DoNotOptimize(rrt.evaluate(map2).pruned);
  }
}
BENCHMARK(BM_StRrtEvaluate)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
}  // namespace spot
