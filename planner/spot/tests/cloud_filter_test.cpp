// The clearance map SPOT builds from its 0.1 m voxel-downsampled cloud against exact distances to
// the full cloud: the documented bound (a query reads at most voxel sqrt(3) more than the truth,
// never less) holds, static and dynamic, on random scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "spot/collision/clearance.hpp"
#include "spot/core/rng.hpp"
#include "spot/spot/cloud_filter.hpp"
#include "spot/spot/spot_planner.hpp"

namespace spot {
namespace {

TEST(CloudFilter, DownsampledClearanceIsWithinTheVoxelDiagonalOfTheExactDistance) {
  Rng rng(5);
  const double voxel = 0.1, bound = voxel * std::sqrt(3.0);
  double worst = 0.0;
  for (int scene = 0; scene < 20; ++scene) {
    PointCloud cloud;
    cloud.stamp_s = 0.0;
    for (int c = 0; c < 4; ++c) {
      const Vec3 centre(rng.uniform(-4, 4), rng.uniform(-4, 4), 0.0);
      const double r = rng.uniform(0.2, 0.5);
      const Vec3 v = c % 2 == 0 ? Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0) : Vec3::Zero();
      for (int i = 0; i < 400; ++i) {
        const double a = rng.uniform(0, 6.283185307179586);
        cloud.push_back(centre + Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(0.5, 2.5)), v, c);
      }
    }
    const PointCloud down = DownsampleCloud(cloud, voxel);
    ASSERT_LT(down.size(), cloud.size());
    const ClearanceMap map = ClearanceMap::FromCloud(down, Vec3(0, 0, 1.5));
    for (int q = 0; q < 200; ++q) {
      const Vec3 p(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0.5, 2.5));
      const double t = rng.uniform(0.0, 3.0);
      // Exact distances to the full cloud, static and at the bin time the grid predicts for.
      const double t_bin = std::round(t / 0.1) * 0.1;
      double exact_static = std::numeric_limits<double>::infinity(), exact_dynamic = exact_static;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (cloud.is_dynamic(i))
          exact_dynamic = std::min(exact_dynamic, (cloud.points[i] + t_bin * cloud.velocities[i] - p).norm());
        else
          exact_static = std::min(exact_static, (cloud.points[i] - p).norm());
      }
      const double s = map.static_distance(p), d = map.dynamic_distance(p, t);
      // Within the grid's search radius (2 m cells: exact below 2 m) the bound is two-sided.
      if (exact_static < 1.5) {
        EXPECT_GE(s, exact_static - 1e-9);
        EXPECT_LE(s, exact_static + bound);
        worst = std::max(worst, s - exact_static);
      }
      if (exact_dynamic < 1.5) {
        EXPECT_GE(d, exact_dynamic - 1e-9);
        EXPECT_LE(d, exact_dynamic + bound);
        worst = std::max(worst, d - exact_dynamic);
      }
    }
  }
  // The error is real (a query can read more clearance than there is), and below the bound.
  EXPECT_GT(worst, 0.02);
  std::printf("largest overestimate of clearance: %.3f m (bound %.3f m)\n", worst, bound);
}

// SPOT's own clearance map (SpotClearanceMap with the default options, the full cloud) against
// brute force over the raw cloud at the query time itself: static distances are exact, dynamic
// ones are off only by the grid's time bin (a query reads the nearest 0.1 s bin, so a point moving
// at v is off by at most 0.05 s x v), which is the bound: 0.025 m at 0.5 m/s, against 0.173 m
// with the 0.1 m voxels. The same scenes through a 0.1 m voxel map exceed that bound (the test
// can tell the two apart).
TEST(CloudFilter, SpotsClearanceMapIsExactUpToTheGridsTimeBin) {
  Rng rng(11);
  SpotOptions voxel_options;
  voxel_options.map_voxel_m = 0.1;
  double worst = 0.0, worst_voxel = 0.0, bound_seen = 0.0;
  int near = 0;
  for (int scene = 0; scene < 20; ++scene) {
    PointCloud cloud;
    cloud.stamp_s = rng.uniform(0.0, 10.0);
    double v_max = 0.0;
    for (int c = 0; c < 5; ++c) {
      const Vec3 centre(rng.uniform(-4, 4), rng.uniform(-4, 4), 0.0);
      const double r = rng.uniform(0.2, 0.5);
      const Vec3 v = c % 2 == 0 ? Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0) : Vec3::Zero();
      v_max = std::max(v_max, v.norm());
      for (int i = 0; i < 400; ++i) {
        const double a = rng.uniform(0, 6.283185307179586);
        cloud.push_back(centre + Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(0.5, 2.5)), v, c);
      }
    }
    const Vec3 origin(0, 0, 1.5);
    const ClearanceMap map = SpotClearanceMap(cloud, origin, 20.0, SpotOptions{});
    const ClearanceMap voxel_map = SpotClearanceMap(cloud, origin, 20.0, voxel_options);
    const double bound = 0.05 * v_max + 1e-9;
    bound_seen = std::max(bound_seen, bound);
    for (int q = 0; q < 200; ++q) {
      const Vec3 p(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0.5, 2.5));
      const double t = cloud.stamp_s + rng.uniform(0.0, 8.0);
      double exact_static = std::numeric_limits<double>::infinity(), exact_dynamic = exact_static;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (cloud.is_dynamic(i)) {
          exact_dynamic = std::min(exact_dynamic, (cloud.points[i] + (t - cloud.stamp_s) * cloud.velocities[i] - p).norm());
        } else {
          exact_static = std::min(exact_static, (cloud.points[i] - p).norm());
        }
      }
      EXPECT_NEAR(map.static_distance(p), exact_static, 1e-9);
      // Below the grid's 2 m cell the dynamic distance is exact at its bin (st_hash_grid.hpp).
      if (exact_dynamic < 1.5) {
        ++near;
        const double d = map.dynamic_distance(p, t);
        EXPECT_NEAR(d, exact_dynamic, bound) << "scene " << scene << " query " << q;
        worst = std::max(worst, std::abs(d - exact_dynamic));
        worst_voxel = std::max(worst_voxel, voxel_map.dynamic_distance(p, t) - exact_dynamic);
      }
      if (exact_static < 1.5) worst_voxel = std::max(worst_voxel, voxel_map.static_distance(p) - exact_static);
      const double exact = std::min(exact_static, exact_dynamic);
      if (exact < 1.5) {
        EXPECT_NEAR(map.clearance(p, t), exact, bound);
      }
    }
  }
  EXPECT_GT(near, 500);
  EXPECT_GT(worst_voxel, bound_seen);
  std::printf("full-cloud map: largest error %.4f m (bound 0.05 s x v_max <= %.4f m); 0.1 m voxels: %.3f m\n",
              worst, bound_seen, worst_voxel);
}

}  // namespace
}  // namespace spot
