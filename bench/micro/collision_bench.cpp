// Microbenchmarks of planner/collision: hash-grid build and query (target <= 150 ns per query at
// 30 obstacles), static nearest neighbour (nanoflann, PCL, brute force) and edge clearance.
// Run: build/bin/spot_micro --benchmark_filter='Grid|Static|Edge' --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "spot/collision/clearance.hpp"
#include "spot/core/rng.hpp"
#include "spot/world/world_def.hpp"

namespace spot {
namespace {

// 30 paper-like cylinders (diameter U(0.4, 1.0) m, height 5 m, speed <= 0.5 m/s) in a 16 x 16 m
// arena, each sampled on its surface every ~0.2 m around and 0.3 m up: ~5-8 k moving points.
void CylinderCloud(int count, std::uint64_t seed, std::vector<Vec3>* pts, std::vector<Vec3>* vel) {
  Rng rng(seed);
  for (int i = 0; i < count; ++i) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(0, 16), rng.uniform(-8, 8)};
    c.radius_m = 0.5 * rng.uniform(0.4, 1.0);
    const double speed = rng.uniform(0, 0.5), heading = rng.uniform(0, 6.283185307179586);
    c.velocity_xy = speed * Vec2(std::cos(heading), std::sin(heading));
    const int around = std::max(8, static_cast<int>(6.283185307179586 * c.radius_m / 0.2));
    for (int k = 0; k < around; ++k) {
      const double a = 6.283185307179586 * k / around;
      for (double z = 0.0; z <= c.height_m; z += 0.3) {
        pts->push_back(Vec3(c.center_xy.x() + c.radius_m * std::cos(a),
                            c.center_xy.y() + c.radius_m * std::sin(a), z));
        vel->push_back(Vec3(c.velocity_xy.x(), c.velocity_xy.y(), 0.0));
      }
    }
  }
}

std::vector<std::pair<Vec3, double>> Queries(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::pair<Vec3, double>> q(n);
  for (auto& x : q) x = {Vec3{rng.uniform(0, 16), rng.uniform(-8, 8), rng.uniform(0.8, 3.0)}, rng.uniform(0, 8)};
  return q;
}

void BM_HashGridBuild(benchmark::State& state) {
  std::vector<Vec3> pts, vel;
  CylinderCloud(static_cast<int>(state.range(0)), 1, &pts, &vel);
  for (auto _ : state) {
    StHashGrid grid;
    grid.build(pts, vel, 0.0);
    benchmark::DoNotOptimize(grid.num_bins());
  }
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_HashGridBuild)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);

// The eager cost: build() plus sorting every one of the 81 bins (what a cycle pays when its
// queries touch every bin; BM_HashGridBuild is the lazy build alone).
void BM_HashGridBuildAllBins(benchmark::State& state) {
  std::vector<Vec3> pts, vel;
  CylinderCloud(static_cast<int>(state.range(0)), 1, &pts, &vel);
  double bytes_per_bin = 0.0;
  for (auto _ : state) {
    StHashGrid grid;
    grid.build(pts, vel, 0.0);
    grid.prepare_all_bins();
    benchmark::DoNotOptimize(grid.num_bins());
    bytes_per_bin = static_cast<double>(grid.built_bin_bytes()) / grid.num_bins();
  }
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["bytes_per_bin"] = bytes_per_bin;  // memory of one built bin (mean over the bins)
}
BENCHMARK(BM_HashGridBuildAllBins)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);

void BM_HashGridQuery(benchmark::State& state) {
  std::vector<Vec3> pts, vel;
  CylinderCloud(static_cast<int>(state.range(0)), 1, &pts, &vel);
  StHashGrid grid;
  grid.build(pts, vel, 0.0);
  grid.prepare_all_bins();  // queries only, not the lazy bin builds
  const auto q = Queries(4096, 2);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& x = q[i++ & 4095];
    benchmark::DoNotOptimize(grid.distance(x.first, x.second));
  }
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_HashGridQuery)->Arg(10)->Arg(30);

// Queries as ST-RRT* issues them: along tree edges (1.5 m over 2 s, one sample per 0.1 s bin)
// from random nodes of the arena and horizon, consecutive samples neighbours in space and time.
// The uniform benchmark above is the cold-memory worst case; this one is the tree's access pattern.
std::vector<std::pair<Vec3, double>> EdgeQueries(std::size_t edges, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::pair<Vec3, double>> q;
  for (std::size_t e = 0; e < edges; ++e) {
    const Vec3 a{rng.uniform(0, 16), rng.uniform(-8, 8), rng.uniform(0.8, 3.0)};
    const Vec3 d = Vec3{rng.normal(), rng.normal(), 0.2 * rng.normal()}.normalized() * 1.5;
    const double t0 = rng.uniform(0, 6);
    for (int k = 0; k <= 20; ++k) q.push_back({a + d * (k / 20.0), t0 + 0.1 * k});
  }
  return q;
}

void BM_HashGridQueryAlongEdges(benchmark::State& state) {
  std::vector<Vec3> pts, vel;
  CylinderCloud(static_cast<int>(state.range(0)), 1, &pts, &vel);
  StHashGrid grid;
  grid.build(pts, vel, 0.0);
  grid.prepare_all_bins();
  const auto q = EdgeQueries(200, 8);  // 4200 queries
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& x = q[i];
    i = i + 1 == q.size() ? 0 : i + 1;
    benchmark::DoNotOptimize(grid.distance(x.first, x.second));
  }
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_HashGridQueryAlongEdges)->Arg(10)->Arg(30);

// Named by backend: BM_StaticNearest/<nanoflann|pcl|brute>/<points>.
void BM_StaticNearest(benchmark::State& state, StaticIndexBackend backend) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Rng rng(3);
  std::vector<Vec3> pts(n);
  for (auto& p : pts) p = Vec3{rng.uniform(0, 16), rng.uniform(-8, 8), rng.uniform(0, 5)};
  const auto index = MakeStaticIndex(backend, pts);
  const auto q = Queries(4096, 4);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(index->distance(q[i++ & 4095].first));
  state.SetLabel(to_string(backend));
}
BENCHMARK_CAPTURE(BM_StaticNearest, nanoflann, StaticIndexBackend::kNanoflann)
    ->Arg(1000)->Arg(10000)->Arg(100000)->Arg(600000);
BENCHMARK_CAPTURE(BM_StaticNearest, pcl, StaticIndexBackend::kPcl)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(600000);
BENCHMARK_CAPTURE(BM_StaticNearest, brute, StaticIndexBackend::kBruteForce)->Arg(1000)->Arg(10000)->Arg(100000);

void BM_StaticIndexBuild(benchmark::State& state, StaticIndexBackend backend) {
  Rng rng(5);
  std::vector<Vec3> pts(static_cast<std::size_t>(state.range(0)));
  for (auto& p : pts) p = Vec3{rng.uniform(0, 16), rng.uniform(-8, 8), rng.uniform(0, 5)};
  for (auto _ : state) benchmark::DoNotOptimize(MakeStaticIndex(backend, pts)->size());
  state.SetLabel(to_string(backend));
}
BENCHMARK_CAPTURE(BM_StaticIndexBuild, nanoflann, StaticIndexBackend::kNanoflann)
    ->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StaticIndexBuild, pcl, StaticIndexBackend::kPcl)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// One ST-RRT* edge (1.5 m over 2 s, 21 samples at 0.1 s) against 20 k static points and 30 moving
// cylinders; BM_EdgeClearance/both (static and dynamic), /dynamic_only (what the tree checks).
void BM_EdgeClearance(benchmark::State& state, ClearanceTerms terms) {
  std::vector<Vec3> dyn, vel;
  CylinderCloud(30, 1, &dyn, &vel);
  Rng rng(6);
  std::vector<Vec3> stat(20000);
  for (auto& p : stat) p = Vec3{rng.uniform(0, 16), rng.uniform(-8, 8), rng.uniform(0, 5)};
  ClearanceOptions opt;
  opt.free_beyond_range = false;
  const ClearanceMap map(stat, dyn, vel, 0.0, Vec3(8, 0, 1.5), opt);
  const auto q = Queries(4096, 7);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& a = q[i++ & 4095];
    const Vec3 b = a.first + Vec3(1.5, 0, 0);
    benchmark::DoNotOptimize(map.edge_clearance(a.first, a.second, b, a.second + 2.0, {}, terms));
  }
  state.SetLabel(to_string(terms));
}
BENCHMARK_CAPTURE(BM_EdgeClearance, both, ClearanceTerms::kBoth);
BENCHMARK_CAPTURE(BM_EdgeClearance, dynamic_only, ClearanceTerms::kDynamicOnly);

}  // namespace
}  // namespace spot
