// Closed-loop throughput: real-time factor of a `straight` trial among 30 moving obstacles.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "spot/bench/trial.hpp"
#include "spot/core/rng.hpp"

namespace {

using namespace spot;

WorldDef ThirtyObstacleWorld() {
  Rng rng(17);
  WorldDef w;
  w.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  w.start = Vec3(0, 0, 1.5);
  w.goal = Vec3(16, 0, 1.5);
  for (int i = 0; i < 30; ++i) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(0, 16), rng.uniform(-8, 8)};
    c.radius_m = rng.uniform(0.2, 0.5);
    const double sp = rng.uniform(0, 0.5), hd = rng.uniform(0, 2 * M_PI);
    c.velocity_xy = sp * Vec2(std::cos(hd), std::sin(hd));
    w.cylinders.push_back(c);
  }
  return w;
}

void BM_StraightTrialRealTimeFactor(benchmark::State& state) {
  scenario::ScenarioSpec spec;
  // Collisions end a straight trial early; the vehicle's contacts are what the loop must detect,
  // but for a throughput figure the whole 16 m flight is wanted: shrink the collision cylinder to
  // a point-like 1 mm and fly the full line (the sensing and tracking load is unchanged).
  spec.vehicle.collision_radius_m = 1e-3;
  spec.vehicle.collision_height_m = 1e-3;
  bench::TrialConfig c;
  c.scenario = &spec;
  c.method.name = "straight";
  c.world = ThirtyObstacleWorld();
  c.seed = 1;
  double sim_s = 0.0, wall_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const bench::TrialRecord r = bench::RunTrial(c);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim_s += r.flight_time_s;
    benchmark::DoNotOptimize(r.path_length_m);
  }
  state.counters["real_time_factor"] = wall_s > 0 ? sim_s / wall_s : 0.0;
  state.counters["sim_s_per_trial"] = sim_s / static_cast<double>(state.iterations());
}
BENCHMARK(BM_StraightTrialRealTimeFactor)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
