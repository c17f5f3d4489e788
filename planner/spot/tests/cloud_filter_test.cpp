// The clearance map SPOT builds from its 0.1 m voxel-downsampled cloud against exact distances to
// the full cloud: the documented bound (a query reads at most voxel sqrt(3) more than the truth,
// never less) holds, static and dynamic, on random scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "spot/collision/clearance.hpp"
#include "spot/core/rng.hpp"
#include "spot/spot/cloud_filter.hpp"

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

}  // namespace
}  // namespace spot
