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

// The grid of one moving cylinder observed at `stamp`, layers from t0, against the swept
// positions computed here: the centre at time t is c + (t - stamp) v, layer k sweeps
// [max(t0, t_k - dt/2), t_k + dt/2], the risk halo grows with t_k - stamp.
void ExpectAnalyticSweptOccupancy(double t0, double stamp) {
  TrackedObstacle ob;
  ob.id = 0;
  ob.center = Vec3(1.0, -0.5, 2.5);
  ob.size = Vec3(1.2, 1.2, 5.0);
  ob.velocity = Vec3(0.5, 0.3, 0.0);
  StOccupancyOptions opt;
  opt.half_extent_xy_m = 4.0;
  const StOccupancyGrid grid({ob}, stamp, PointCloud{}, t0, Vec3(1.0, 0.0, 1.5), 0.8, 3.0, opt);
  ASSERT_EQ(grid.layers(), 26);
  const double radius = 0.6, rr = opt.robot_radius_m, dt = opt.time_step_s;
  const Vec2 c0 = ob.center.head<2>(), v = ob.velocity.head<2>();
  auto centre_at = [&](double t) { return Vec2(c0 + v * (t - stamp)); };
  int body = 0;
  for (int k = 0; k < grid.layers(); ++k) {
    const double t = t0 + k * dt;
    EXPECT_DOUBLE_EQ(grid.layer_time(k), t);
    // Analytic centre over the layer's time span.
    const Vec2 a = centre_at(std::max(t0, t - 0.5 * dt));
    const Vec2 b = centre_at(t + 0.5 * dt);
    const double reach = radius + rr + opt.risk_base_m + opt.risk_growth_mps * (t - stamp);
    // The analytic centre at t_k is occupied in layer k.
    const Vec2 c = centre_at(t);
    EXPECT_EQ(grid.value(grid.voxel_of(Vec3(c.x(), c.y(), 1.5)), k), kBody);
    for (int z = 0; z < grid.dims()[2]; z += 3)
      for (int y = 0; y < grid.dims()[1]; ++y)
        for (int x = 0; x < grid.dims()[0]; ++x) {
          const Vec3 q = grid.center_of({x, y, z});
          const double d = SegDist(q.head<2>(), a, b);
          const std::uint8_t val = grid.value({x, y, z}, k);
          if (d <= radius - 1e-9) {
            ASSERT_EQ(val, kBody) << k << " " << x << " " << y;
            ++body;
          } else if (d > radius + 1e-9 && d <= radius + rr - 1e-9) {
            ASSERT_EQ(val, kInflated) << k << " " << x << " " << y;
          } else if (d > radius + rr + 1e-9 && d < reach - 1e-9) {
            ASSERT_GE(val, 1);
            ASSERT_LE(val, kMaxRisk);
          } else if (d > reach + 1e-9) {
            ASSERT_EQ(val, 0) << k << " " << x << " " << y;
          }
        }
  }
  EXPECT_GT(body, 1000);
  // Outside the horizon or the grid: not plannable.
  EXPECT_TRUE(grid.blocked({0, 0, 0}, grid.layers()));
  EXPECT_TRUE(grid.blocked({-1, 0, 0}, 0));
}

TEST(StOccupancy, MovingCylinderMatchesItsAnalyticSweptPosition) { ExpectAnalyticSweptOccupancy(3.0, 3.0); }

// The loop's boxes are the last scan's, 0.05 to 0.15 s older than the plan's start (the latency
// plus up to a sensor period): layer k holds the box where it is at t0 + k dt, not k dt after the
// scan.
TEST(StOccupancy, BoxObservedBeforeThePlanIsPredictedFromItsObservationTime) {
  for (double age : {0.05, 0.1, 0.15, 0.6}) ExpectAnalyticSweptOccupancy(3.0, 3.0 - age);
}

TEST(StOccupancy, ObservationTimeShiftsTheOccupancyByTheMotionSinceTheScan) {
  // A box observed 0.6 s before t0 at 0.5 m/s along x occupies, in every layer, the body and
  // inflated voxels of the same box observed at t0 0.3 m (3 voxels) further along x; taken as
  // observed at t0 (the time base before the fix) it would be 3 voxels behind.
  TrackedObstacle ob;
  ob.center = Vec3(0.07, 0.03, 2.5);
  ob.size = Vec3(0.9, 0.9, 5.0);
  ob.velocity = Vec3(0.5, 0.0, 0.0);
  TrackedObstacle ahead = ob;
  ahead.center.x() += 0.3;
  StOccupancyOptions opt;
  opt.half_extent_xy_m = 4.0;
  const StOccupancyGrid late({ob}, 0.4, PointCloud{}, 1.0, Vec3::Zero(), 0.8, 3.0, opt);
  const StOccupancyGrid now({ahead}, 1.0, PointCloud{}, 1.0, Vec3::Zero(), 0.8, 3.0, opt);
  const StOccupancyGrid stale({ob}, 1.0, PointCloud{}, 1.0, Vec3::Zero(), 0.8, 3.0, opt);
  int body = 0, stale_differs = 0;
  for (int k = 0; k < late.layers(); k += 4)
    for (int y = 0; y < late.dims()[1]; ++y)
      for (int x = 0; x < late.dims()[0]; ++x) {
        const Voxel v = {x, y, 5};
        ASSERT_EQ(late.value(v, k) == kBody, now.value(v, k) == kBody) << k << " " << x << " " << y;
        ASSERT_EQ(late.blocked(v, k), now.blocked(v, k)) << k << " " << x << " " << y;
        body += late.value(v, k) == kBody;
        stale_differs += (late.value(v, k) == kBody) != (stale.value(v, k) == kBody);
      }
  EXPECT_GT(body, 100);
  EXPECT_GT(stale_differs, 50);
}

TEST(StOccupancy, StaticPointsBlockEveryLayerWithinTheRobotRadius) {
  PointCloud cloud;
  cloud.push_back(Vec3(0.52, 0.33, 1.47));
  StOccupancyOptions opt;
  opt.half_extent_xy_m = 1.5;
  const StOccupancyGrid grid({}, 0.0, cloud, 0.0, Vec3::Zero(), 0.8, 3.0, opt);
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
    const StOccupancyGrid grid(obs, 0.0, PointCloud{}, 0.0, Vec3::Zero(), 0.5, 2.5, opt);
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
