// Microbenchmarks of planner/corridor: one CIRI polytope in a lidar-like cloud, the MVIE, vertex
// enumeration of a consecutive intersection, and the spatio-temporal corridor of a 6 m path.
#include <benchmark/benchmark.h>

#include "spot/core/rng.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/corridor/ellipsoid.hpp"
#include "spot/corridor/st_corridor.hpp"
#include "spot/corridor/vertices.hpp"

namespace spot {
namespace {

// About `target` points on vertical cylinders (radius 0.2-0.5 m) within 6 m of the origin,
// keeping 0.7 m clear of the segment (-1,0,1.5)-(7,0,1.5); velocities set for every third cylinder.
PointCloud CylinderCloud(int target, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud cloud;
  const int cylinders = 20;
  const int per = target / cylinders;
  for (int c = 0; c < cylinders; ++c) {
    Vec3 centre;
    do {
      centre = Vec3{rng.uniform(-1, 7), rng.uniform(-4, 4), 0.0};
    } while (std::abs(centre.y()) < 1.3);
    const double r = rng.uniform(0.2, 0.5);
    const Vec3 vel = c % 3 == 0 ? Vec3{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0} : Vec3::Zero();
    for (int i = 0; i < per; ++i) {
      const double a = rng.uniform(0, 6.283185307179586);
      cloud.push_back(centre + Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(0.0, 3.0)), vel);
    }
  }
  return cloud;
}

void BM_CiriPolytope(benchmark::State& state) {
  const PointCloud cloud = CylinderCloud(static_cast<int>(state.range(0)), 1);
  CorridorOptions opt;  // SPOT: r = 0.5 m, 4 iterations, box +-1 m
  const Vec3 a(0, 0, 1.5), b(1.5, 0.2, 1.6);
  for (auto _ : state) {
    PolytopeResult r = BuildPolytope(a, b, cloud.points, SeedBox(a, b, opt), opt);
    benchmark::DoNotOptimize(r.polytope.b.data());
  }
}
BENCHMARK(BM_CiriPolytope)->Arg(3000)->Unit(benchmark::kMicrosecond);

void BM_Mvie(benchmark::State& state) {
  Rng rng(2);
  HPolytope p = HPolytope::FromAabb(Aabb{Vec3(-1, -1, -1), Vec3(1, 1, 1)});
  for (int i = 0; i < state.range(0); ++i) {
    const Vec3 n = Vec3{rng.normal(), rng.normal(), rng.normal()}.normalized();
    p.add_halfspace(n, rng.uniform(0.4, 1.0));
  }
  for (auto _ : state) {
    MvieResult r = MaxVolumeInscribedEllipsoid(p);
    benchmark::DoNotOptimize(r.ellipsoid.L.data());
  }
}
BENCHMARK(BM_Mvie)->Arg(20)->Unit(benchmark::kMicrosecond);

void BM_IntersectionVertices(benchmark::State& state) {
  const PointCloud cloud = CylinderCloud(3000, 3);
  CorridorOptions opt;
  const Vec3 a(0, 0, 1.5), b(1.5, 0.2, 1.6), c(3.0, -0.2, 1.4);
  const HPolytope p1 = BuildPolytope(a, b, cloud.points, SeedBox(a, b, opt), opt).polytope;
  const HPolytope p2 = BuildPolytope(b, c, cloud.points, SeedBox(b, c, opt), opt).polytope;
  for (auto _ : state) {
    std::vector<Vec3> v = EnumerateVertices(Intersect(p1, p2));
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(BM_IntersectionVertices)->Unit(benchmark::kMicrosecond);

void BM_StCorridor6m(benchmark::State& state) {
  const PointCloud cloud = CylinderCloud(3000, 4);
  std::vector<PathNode> path;
  for (int k = 0; k <= 6; ++k) path.push_back(PathNode{Vec3(1.0 * k, 0.1 * (k % 2), 1.5), 1.3 * k});
  StCorridorOptions opt;
  for (auto _ : state) {
    StCorridorResult r = BuildSpatioTemporalCorridor(path, cloud, opt);
    if (r.status != CorridorStatus::kSuccess) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.corridor.polytopes.data());
  }
}
BENCHMARK(BM_StCorridor6m)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spot
