// Simulator microbenchmarks: physics step, controller step, lidar scan, depth frame.
#include <benchmark/benchmark.h>

#include <cmath>

#include "spot/core/rng.hpp"
#include "spot/sim/controller.hpp"
#include "spot/sim/sensors.hpp"
#include "spot/sim/world.hpp"

namespace {

using namespace spot;

// The paper arena with n moving cylinders (the benchmark scene shared by the sim benchmarks).
WorldDef PaperLikeWorld(int n, std::uint64_t seed) {
  Rng rng(seed);
  WorldDef w;
  w.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  w.start = Vec3(0, 0, 1.5);
  w.goal = Vec3(16, 0, 1.5);
  for (int i = 0; i < n; ++i) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(0, 16), rng.uniform(-8, 8)};
    c.radius_m = rng.uniform(0.2, 0.5);
    const double sp = rng.uniform(0, 0.5), hd = rng.uniform(0, 2 * M_PI);
    c.velocity_xy = sp * Vec2(std::cos(hd), std::sin(hd));
    w.cylinders.push_back(c);
  }
  return w;
}

sim::WorldModel Model(int n) {
  sim::WorldModel m;
  m.world = PaperLikeWorld(n, 3);
  return m;
}

void BM_PhysicsStep(benchmark::State& state) {
  sim::RigidBodyState s0;
  s0.p = Vec3(8, 0, 1.5);
  sim::World world(Model(static_cast<int>(state.range(0))), s0);
  const double h = world.model().vehicle.hover_rpm();
  for (auto _ : state) {
    world.step({h, h + 1, h, h + 1});
    benchmark::DoNotOptimize(world.vehicle().p);
  }
}
BENCHMARK(BM_PhysicsStep)->Arg(30);

void BM_ControllerStep(benchmark::State& state) {
  const sim::QuadrotorParams p;
  sim::DslPidController ctrl(p);
  sim::RigidBodyState s;
  s.p = Vec3(1, 0, 1.5);
  sim::TrackingReference ref{Vec3(1.1, 0.05, 1.5), Vec3(0.5, 0, 0), Vec3(0.1, 0, 0), 0.0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctrl.compute(s, ref, 1.0 / 48.0));
  }
}
BENCHMARK(BM_ControllerStep);

// Named by ray backend: BM_LidarScan/bullet (Bullet ray tests), /analytic (closed form, the trials').
void BM_LidarScan(benchmark::State& state, sim::RayBackend backend) {
  sim::RigidBodyState s0;
  s0.p = Vec3(8, 0, 1.5);
  sim::World world(Model(30), s0);
  sim::LidarParams lp;  // 360 x 20
  lp.backend = backend;
  PointCloud cloud;
  sim::ScanStats st;
  for (auto _ : state) {
    st = sim::ScanLidar(world, lp, &cloud);
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.counters["rays"] = static_cast<double>(st.rays);
  state.counters["object_tests"] = static_cast<double>(st.object_tests);
  state.counters["points"] = static_cast<double>(cloud.size());
}
BENCHMARK_CAPTURE(BM_LidarScan, bullet, sim::RayBackend::kBullet)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LidarScan, analytic, sim::RayBackend::kAnalytic)->Unit(benchmark::kMicrosecond);

// Reference: the same 7200 rays through Bullet's own broadphase (btCollisionWorld::rayTest).
void BM_LidarScanBulletBroadphase(benchmark::State& state) {
  sim::RigidBodyState s0;
  s0.p = Vec3(8, 0, 1.5);
  sim::World world(Model(30), s0);
  const Vec3 o = s0.p + Vec3(0, 0, 0.4);
  int hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (int k = 0; k < 360; ++k)
      for (int j = 0; j < 20; ++j) {
        const double az = 2 * M_PI * k / 360, el = (-30.0 + 60.0 * j / 19) * M_PI / 180;
        const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        hits += world.cast_ray(o, o + 6.0 * d).hit;
      }
    benchmark::DoNotOptimize(hits);
  }
  state.counters["points"] = hits;
}
BENCHMARK(BM_LidarScanBulletBroadphase)->Unit(benchmark::kMicrosecond);

// BM_DepthFrame/<bullet|analytic>/<width>/<height>.
void BM_DepthFrame(benchmark::State& state, sim::RayBackend backend) {
  sim::RigidBodyState s0;
  s0.p = Vec3(2, 0, 1.5);
  sim::World world(Model(30), s0);
  sim::DepthCameraParams cp;  // 160 x 96
  cp.width_px = static_cast<int>(state.range(0));
  cp.height_px = static_cast<int>(state.range(1));
  cp.backend = backend;
  sim::DepthImage img;
  for (auto _ : state) {
    sim::CaptureDepth(world, cp, &img, nullptr);
    benchmark::DoNotOptimize(img.depth_m.data());
  }
}
BENCHMARK_CAPTURE(BM_DepthFrame, bullet, sim::RayBackend::kBullet)->Args({160, 96})->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DepthFrame, analytic, sim::RayBackend::kAnalytic)
    ->Args({160, 96})->Args({320, 192})->Unit(benchmark::kMicrosecond);

}  // namespace
