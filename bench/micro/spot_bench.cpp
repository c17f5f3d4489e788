// Microbenchmarks of SPOT's planning cycle (planner/spot): one full Initial cycle (clearance map,
// ST-RRT* from scratch, corridor, MINCO, commit and re-root) and one Incremental cycle (map, safety
// monitor, tree evaluation and refinement) on a synthetic request of a 20-obstacle paper world seen
// by an analytic 360 x 20 lidar (6 m, +-30 deg, 0.4 m above the body).
// Run: build/bin/spot_micro --benchmark_filter=Spot --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "spot/core/world_def.hpp"
#include "spot/fsm/spot_planner.hpp"
#include "spot/scenario/scenario.hpp"
#include "spot/scenario/world_gen.hpp"

namespace spot {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Ground-truth segmented lidar scan of `world` at time t from the vehicle at p.
PlanRequest SyntheticRequest(const WorldDef& world, const Vec3& p, double t,
                             const PiecewisePolynomial& active) {
  PlanRequest req;
  req.t_now_s = t;
  req.latency_s = 0.05;
  req.goal = world.goal;
  req.bounds = Aabb{Vec3(world.arena.lo.x() - 2, world.arena.lo.y() - 2, 0.8),
                    Vec3(world.arena.hi.x() + 2, world.arena.hi.y() + 2, 3.0)};
  req.active = active;
  if (active.empty()) {
    req.measured.p = p;
    req.measured.t_s = t;
    req.start = req.measured;
    req.start.t_s = t + req.latency_s;
  } else {
    req.measured = active.state(t);
    req.start = active.state(t + req.latency_s);
  }
  const Vec3 o = req.measured.p + Vec3(0, 0, 0.4);
  req.cloud.stamp_s = t;
  const double range = 6.0;
  for (int h = 0; h < 360; ++h) {
    const double az = 2 * kPi * h / 360;
    for (int v = 0; v < 20; ++v) {
      const double el = (-30.0 + 60.0 * v / 19) * kPi / 180;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double best = range;
      int hit = -3;
      if (d.z() < 0) {
        const double s = -o.z() / d.z();
        if (s < best) { best = s; hit = kLabelGround; }
      }
      for (std::size_t k = 0; k < world.cylinders.size(); ++k) {
        const CylinderDef& c = world.cylinders[k];
        const Vec2 cc = CylinderCenterAt(c, world.arena, t);
        const Vec2 q = o.head<2>() - cc;
        const Vec2 dh = d.head<2>();
        const double a = dh.squaredNorm(), b = 2 * q.dot(dh), cq = q.squaredNorm() - c.radius_m * c.radius_m;
        const double disc = b * b - 4 * a * cq;
        if (a < 1e-12 || disc < 0) continue;
        const double s = (-b - std::sqrt(disc)) / (2 * a);
        if (s > 0 && s < best && o.z() + s * d.z() <= c.height_m) { best = s; hit = int(k); }
      }
      if (hit == -3) continue;
      Vec3 vel = Vec3::Zero();
      if (hit >= 0) {
        const Vec2 vv = CylinderVelocityAt(world.cylinders[hit], world.arena, t);
        vel = Vec3(vv.x(), vv.y(), 0);
      }
      req.cloud.push_back(o + best * d, vel, hit);
    }
  }
  for (std::size_t k = 0; k < world.cylinders.size(); ++k) {
    const CylinderDef& c = world.cylinders[k];
    const Vec2 cc = CylinderCenterAt(c, world.arena, t);
    if ((cc - req.measured.p.head<2>()).norm() - c.radius_m > range) continue;
    const Vec2 vv = CylinderVelocityAt(c, world.arena, t);
    TrackedObstacle ob;
    ob.id = int(k);
    ob.center = Vec3(cc.x(), cc.y(), 0.5 * c.height_m);
    ob.size = Vec3(2 * c.radius_m + 0.5, 2 * c.radius_m + 0.5, c.height_m);
    ob.velocity = Vec3(vv.x(), vv.y(), 0);
    req.obstacles.push_back(ob);
  }
  return req;
}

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
