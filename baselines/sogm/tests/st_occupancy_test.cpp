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

// Oracle of obstacle_points without a static cloud: every body voxel of the box and layers with a
// 6-neighbour outside the grid or not body, in (k, z, y, x) order, from value() alone.
std::vector<Vec3> BoundaryBodyVoxels(const StOccupancyGrid& g, const Aabb& box, int k0, int k1) {
  std::vector<Vec3> out;
  const Voxel lo = g.voxel_of(box.lo), hi = g.voxel_of(box.hi);
  const Voxel d = g.dims();
  auto body = [&](const Voxel& v, int k) {
    return v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[0] < d[0] && v[1] < d[1] && v[2] < d[2] && g.value(v, k) == kBody;
  };
  for (int k = std::max(0, k0); k <= std::min(g.layers() - 1, k1); ++k)
    for (int z = std::max(0, lo[2]); z <= std::min(d[2] - 1, hi[2]); ++z)
      for (int y = std::max(0, lo[1]); y <= std::min(d[1] - 1, hi[1]); ++y)
        for (int x = std::max(0, lo[0]); x <= std::min(d[0] - 1, hi[0]); ++x) {
          if (!body({x, y, z}, k)) continue;
          const bool inner = body({x + 1, y, z}, k) && body({x - 1, y, z}, k) && body({x, y + 1, z}, k) &&
                             body({x, y - 1, z}, k) && body({x, y, z + 1}, k) && body({x, y, z - 1}, k);
          if (!inner) out.push_back(g.center_of({x, y, z}));
        }
  return out;
}

TEST(StOccupancy, ObstaclePointsAreTheBoundaryBodyVoxelsWithAndWithoutShortObstacles) {
  // Full-height cylinders only (the column store's path) and with one short box (the 3-D layers'
  // path): the same points in the same order as the voxel-by-voxel definition.
  std::uint64_t state = 12345;
  auto uniform = [&](double a, double b) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return a + (b - a) * static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  StOccupancyOptions opt;
  opt.half_extent_xy_m = 2.5;
  std::size_t points[2] = {0, 0};  // per path: the queries did meet obstacles
  for (int scene = 0; scene < 8; ++scene) {
    TrackedObstacles obs;
    for (int i = 0; i < 6; ++i) {
      TrackedObstacle ob;
      ob.id = i;
      ob.center = Vec3(uniform(-2.5, 2.5), uniform(-2.5, 2.5), 2.0);
      const double diameter = uniform(0.3, 1.2);
      ob.size = Vec3(diameter, diameter, 20.0);
      ob.velocity = Vec3(uniform(-1, 1), uniform(-1, 1), 0.0);
      obs.push_back(ob);
    }
    if (scene % 2) {
      TrackedObstacle low;
      low.id = 9;
      low.center = Vec3(uniform(-1, 1), uniform(-1, 1), 1.2);
      low.size = Vec3(0.8, 0.8, 0.6);
      obs.push_back(low);
    }
    const StOccupancyGrid grid(obs, PointCloud{}, 0.0, Vec3::Zero(), 0.5, 2.5, opt);
    for (int q = 0; q < 6; ++q) {
      const Vec3 a(uniform(-3, 3), uniform(-3, 3), uniform(0, 3));
      const Vec3 b(uniform(-3, 3), uniform(-3, 3), uniform(0, 3));
      const Aabb box{a.cwiseMin(b), a.cwiseMax(b)};
      const int k0 = static_cast<int>(uniform(0, 20)), k1 = k0 + static_cast<int>(uniform(0, 8));
      const std::vector<Vec3> got = grid.obstacle_points(box, k0, k1);
      const std::vector<Vec3> want = BoundaryBodyVoxels(grid, box, k0, k1);
      ASSERT_EQ(got.size(), want.size()) << "scene " << scene << " query " << q;
      points[scene % 2] += got.size();
      for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want[i]) << "scene " << scene << " point " << i;
    }
  }
  EXPECT_GT(points[0], 100u);
  EXPECT_GT(points[1], 100u);
}

}  // namespace
}  // namespace spot::sogm
