// Microbenchmarks of the baselines' hot paths on the request the SPOT cycle benchmarks use (a
// 20-obstacle paper world seen by the analytic lidar, synthetic_request.hpp): SUPER's occupancy
// map update (ray casting one scan into the log-odds grid) and its 26-connected A*, SOGM's
// space-time occupancy prediction (the grid build) and its space-time A*, and each planner's whole
// planning call. Options are the planners' defaults (SuperOptions, SogmOptions).
// Run: build/bin/spot_micro --benchmark_filter='Super|Sogm' --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "spot/scenario/scenario.hpp"
#include "spot/scenario/world_gen.hpp"
#include "spot/sogm/sogm_planner.hpp"
#include "spot/sogm/st_astar.hpp"
#include "spot/sogm/st_occupancy.hpp"
#include "spot/super/backup_optimizer.hpp"
#include "spot/super/grid_astar.hpp"
#include "spot/super/occupancy_map.hpp"
#include "spot/super/super_planner.hpp"
#include "synthetic_request.hpp"

namespace spot {
namespace {

PlanRequest Request20() {
  const WorldDef world = scenario::GenerateWorld(scenario::ScenarioSpec{}, 20, 1234);
  return bench::SyntheticRequest(world, world.start, 0.0, {});
}

// SUPER's map as SuperPlanner::integrate creates it (inflation: robot radius + half cell diagonal).
super::OccupancyMap SuperMap(const PlanRequest& req) {
  const super::SuperOptions so = super::Super5Options();
  super::OccupancyMapOptions mo;
  mo.resolution_m = so.resolution_m;
  mo.inflation_radius_m = so.robot_radius_m + 0.5 * std::sqrt(3.0) * so.resolution_m;
  mo.max_ray_range_m = so.sensor_range_m;
  Aabb extent = req.bounds;
  extent.lo -= Vec3(so.map_margin_m, so.map_margin_m, 0.5);
  extent.hi += Vec3(so.map_margin_m, so.map_margin_m, 0.5);
  return super::OccupancyMap(extent, mo);
}

// One scan (every return of the request's cloud) fused into a map that already holds it.
void BM_SuperMapUpdate(benchmark::State& state) {
  const PlanRequest req = Request20();
  super::OccupancyMap map = SuperMap(req);
  const Vec3 origin = req.measured.p + Vec3(0, 0, 0.4);
  map.integrate_scan(origin, req.cloud.points);
  for (auto _ : state) {
    map.integrate_scan(origin, req.cloud.points);
    benchmark::DoNotOptimize(map.resolution());
  }
  state.counters["rays"] = static_cast<double>(req.cloud.size());
}
BENCHMARK(BM_SuperMapUpdate)->Unit(benchmark::kMicrosecond);

// SUPER's front end: A* from the start toward the goal, at most the planning horizon away, through
// cells that are in the map, not inflated and inside the bounds (as SuperPlanner::plan_once).
void BM_SuperGridAStar(benchmark::State& state) {
  const PlanRequest req = Request20();
  super::OccupancyMap map = SuperMap(req);
  const Vec3 origin = req.measured.p + Vec3(0, 0, 0.4);
  map.integrate_scan(origin, req.cloud.points);
  const super::SuperOptions so = super::Super5Options();
  auto blocked = [&](const super::Index3& c) {
    return !map.in_map(c) || map.inflated(c) || !req.bounds.contains(map.center_of(c));
  };
  const Vec3 to_goal = req.goal - req.start.p;
  const Vec3 local_goal = req.start.p + to_goal * std::min(1.0, so.planning_horizon_m / to_goal.norm());
  super::GridAStarOptions ao;
  ao.max_expansions = so.astar_max_expansions;
  ao.max_radius_cells = static_cast<int>(std::ceil((so.planning_horizon_m + 2.0) / so.resolution_m));
  // The passable box and a workspace kept across calls, as the planner passes them.
  super::Index3 box_lo = map.index_of(req.bounds.lo), box_hi = map.index_of(req.bounds.hi);
  for (int k = 0; k < 3; ++k) {
    box_lo[k] = std::max(box_lo[k], 0);
    box_hi[k] = std::min(box_hi[k], map.dims()[k] - 1);
  }
  ao.passable_box = std::make_pair(box_lo, box_hi);
  super::GridAStarWorkspace workspace;
  int expansions = 0;
  for (auto _ : state) {
    const super::GridSearchResult r =
        super::GridAStar(map.index_of(req.start.p), map.index_of(local_goal), blocked, ao, &workspace);
    expansions = r.expansions;
    benchmark::DoNotOptimize(r.cells.data());
  }
  state.counters["expansions"] = expansions;
}
BENCHMARK(BM_SuperGridAStar)->Unit(benchmark::kMicrosecond);

// SOGM's occupancy prediction: the space-time grid (obstacles swept over the 5 s horizon).
void BM_SogmOccupancyPrediction(benchmark::State& state) {
  const PlanRequest req = Request20();
  const sogm::SogmOptions so;
  for (auto _ : state) {
    const sogm::StOccupancyGrid grid(req.obstacles, req.cloud.stamp_s, req.cloud, req.start.t_s, req.start.p,
                                     req.bounds.lo.z(), req.bounds.hi.z(), so.occupancy);
    benchmark::DoNotOptimize(grid.layers());
  }
  state.counters["obstacles"] = static_cast<double>(req.obstacles.size());
}
BENCHMARK(BM_SogmOccupancyPrediction)->Unit(benchmark::kMillisecond);

// SOGM's space-time A* on that grid: risk from the grid, cost-to-go as the straight distance (no
// blocked columns), budgets and weights from SogmOptions.
void BM_SogmSpaceTimeAStar(benchmark::State& state) {
  const PlanRequest req = Request20();
  const sogm::SogmOptions so;
  const sogm::StOccupancyGrid grid(req.obstacles, req.cloud.stamp_s, req.cloud, req.start.t_s, req.start.p,
                                   req.bounds.lo.z(), req.bounds.hi.z(), so.occupancy);
  const double res = so.occupancy.resolution_m;
  sogm::StProblem problem;
  problem.start_cell = grid.voxel_of(req.start.p);
  const Vec3 g0 = grid.center_of({0, 0, 0}) - Vec3::Constant(0.5 * res);
  problem.goal_cells = (req.goal - g0) / res;
  problem.risk = [&](const std::array<int, 3>& c, int n) {
    if (!req.bounds.contains(grid.center_of(c))) return -1.0;
    const std::uint8_t v = grid.value(c, n);
    return v >= sogm::kInflated ? -1.0 : v / double(sogm::kMaxRisk);
  };
  const sogm::Voxel dims = grid.dims();
  const std::vector<std::uint8_t> none(static_cast<std::size_t>(dims[0]) * dims[1], 0);
  const std::vector<double> to_go =
      sogm::ColumnCostToGo(dims[0], dims[1], none, problem.goal_cells, res, so.search.goal_tolerance_m);
  problem.cost_to_go_m = [&](const std::array<int, 3>& c) {
    const int x = std::clamp(c[0], 0, dims[0] - 1), y = std::clamp(c[1], 0, dims[1] - 1);
    return to_go[static_cast<std::size_t>(y) * dims[0] + x];
  };
  int expansions = 0;
  for (auto _ : state) {
    const sogm::StSearchResult r = sogm::StAStar(problem, so.search);
    expansions = r.expansions;
    benchmark::DoNotOptimize(r.states.data());
  }
  state.counters["expansions"] = expansions;
}
BENCHMARK(BM_SogmSpaceTimeAStar)->Unit(benchmark::kMillisecond);

// SUPER's backup optimisation (backup_optimizer.hpp) on the exploratory trajectory and backup
// polytope of the 20-obstacle request's plan: t0 its start, te the last 0.02 s sample still inside
// the polytope, SUPER's heuristic branch time, duration and rest point. One iteration is one
// optimisation under SUPER's L-BFGS settings; "evaluations" its cost evaluations.
void BM_SuperJointBackup(benchmark::State& state) {
  const PlanRequest req = Request20();
  super::SuperPlanner planner;
  planner.reset(1);
  const PlanResult r = planner.plan(req);
  if (r.status != PlanStatus::kNewTrajectory || !planner.last_plan()) {
    state.SkipWithError("the request's plan failed");
    return;
  }
  const super::SuperPlan& plan = *planner.last_plan();
  const double t0 = plan.exploratory.t_begin();
  double te = t0;
  for (double t = t0; t < plan.exploratory.t_end() && plan.backup_polytope.contains(plan.exploratory.position(t), 1e-6);
       t += 0.02)
    te = t;
  const double amax = planner.options().max_accel_mps2;
  const super::JointBackupProblem pr = super::SupersBackupProblem(plan.exploratory, t0, te, plan.backup_polytope, amax);
  const super::JointBackupOptions o = super::SuperJointBackupOptions(planner.options());  // the planner's backup
  int evaluations = 0;
  for (auto _ : state) {
    const super::JointBackupResult b = super::OptimizeJointBackup(pr, o);
    evaluations = b.evaluations;
    benchmark::DoNotOptimize(b.trajectory);
  }
  state.counters["evaluations"] = evaluations;
  state.counters["faces"] = pr.polytope.num_faces();
  state.counters["window_s"] = pr.te_s - pr.t0_s;
}
BENCHMARK(BM_SuperJointBackup)->Unit(benchmark::kMillisecond);

// One whole planning call of a fresh planner (map/grid, search, trajectory).
template <class P>
void BM_BaselinePlanCall(benchmark::State& state) {
  const PlanRequest req = Request20();
  double ok = 0, runs = 0;
  for (auto _ : state) {
    P planner;
    planner.reset(1);
    const PlanResult r = planner.plan(req);
    benchmark::DoNotOptimize(r.trajectory);
    ok += r.status == PlanStatus::kNewTrajectory ? 1 : 0;
    runs += 1;
  }
  state.counters["new_trajectory"] = ok / runs;
}
BENCHMARK_TEMPLATE(BM_BaselinePlanCall, super::SuperPlanner)->Name("BM_SuperPlanCall")->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BaselinePlanCall, sogm::SogmPlanner)->Name("BM_SogmPlanCall")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spot
