// The predicted spatio-temporal occupancy of a moving cylinder matches its analytic swept position.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "spot/sogm/st_occupancy.hpp"

namespace spot::sogm {
namespace {

double SegDist(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double s = ab.squaredNorm() > 0 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + s * ab - q).norm();
}

TEST(StOccupancy, MovingCylinderMatchesItsAnalyticSweptPosition) {
  TrackedObstacle ob;
  ob.id = 0;
  ob.center = Vec3(1.0, -0.5, 2.5);
  ob.size = Vec3(1.2, 1.2, 5.0);
  ob.velocity = Vec3(0.5, 0.3, 0.0);
  StOccupancyOptions opt;
  opt.half_extent_xy_m = 4.0;
  const double t0 = 3.0;
  const StOccupancyGrid grid({ob}, PointCloud{}, t0, Vec3(1.0, 0.0, 1.5), 0.8, 3.0, opt);
  ASSERT_EQ(grid.layers(), 26);
  const double radius = 0.6, rr = opt.robot_radius_m, dt = opt.time_step_s;
  int body = 0;
  for (int k = 0; k < grid.layers(); ++k) {
    const double tk = k * dt;
    // Analytic centre over the layer's time span.
    const Vec2 a = ob.center.head<2>() + ob.velocity.head<2>() * std::max(0.0, tk - 0.5 * dt);
    const Vec2 b = ob.center.head<2>() + ob.velocity.head<2>() * (tk + 0.5 * dt);
    const double reach = radius + rr + opt.risk_base_m + opt.risk_growth_mps * tk;
    // The analytic centre at t_k is occupied in layer k.
    const Vec2 c = ob.center.head<2>() + ob.velocity.head<2>() * tk;
    EXPECT_EQ(grid.value(grid.voxel_of(Vec3(c.x(), c.y(), 1.5)), k), kBody);
    for (int z = 0; z < grid.dims()[2]; z += 3)
      for (int y = 0; y < grid.dims()[1]; ++y)
        for (int x = 0; x < grid.dims()[0]; ++x) {
          const Vec3 q = grid.center_of({x, y, z});
          const double d = SegDist(q.head<2>(), a, b);
          const std::uint8_t v = grid.value({x, y, z}, k);
          if (d <= radius - 1e-9) {
            ASSERT_EQ(v, kBody) << k << " " << x << " " << y;
            ++body;
          } else if (d > radius + 1e-9 && d <= radius + rr - 1e-9) {
            ASSERT_EQ(v, kInflated) << k << " " << x << " " << y;
          } else if (d > radius + rr + 1e-9 && d < reach - 1e-9) {
            ASSERT_GE(v, 1);
            ASSERT_LE(v, kMaxRisk);
          } else if (d > reach + 1e-9) {
            ASSERT_EQ(v, 0) << k << " " << x << " " << y;
          }
        }
  }
  EXPECT_GT(body, 1000);
  // Outside the horizon or the grid: not plannable.
  EXPECT_TRUE(grid.blocked({0, 0, 0}, grid.layers()));
  EXPECT_TRUE(grid.blocked({-1, 0, 0}, 0));
}

TEST(StOccupancy, StaticPointsBlockEveryLayerWithinTheRobotRadius) {
  PointCloud cloud;
  cloud.push_back(Vec3(0.52, 0.33, 1.47));
  StOccupancyOptions opt;
  opt.half_extent_xy_m = 1.5;
  const StOccupancyGrid grid({}, cloud, 0.0, Vec3::Zero(), 0.8, 3.0, opt);
  for (int k : {0, 10, 25})
    for (int z = 0; z < grid.dims()[2]; ++z)
      for (int y = 0; y < grid.dims()[1]; ++y)
        for (int x = 0; x < grid.dims()[0]; ++x) {
          const double d = (grid.center_of({x, y, z}) - cloud.points[0]).norm();
          ASSERT_EQ(grid.blocked({x, y, z}, k), d <= opt.robot_radius_m) << x << " " << y << " " << z;
        }
  const std::vector<Vec3> pts = grid.obstacle_points(Aabb{Vec3(-2, -2, 0), Vec3(2, 2, 4)}, 0, 25);
  ASSERT_EQ(pts.size(), 1u);
}

}  // namespace
}  // namespace spot::sogm
