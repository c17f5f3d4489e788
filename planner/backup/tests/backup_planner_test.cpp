// Backup mode (paper Sec. III-E): C_static from static points only, backup goal on the escape ray,
// and a backup trajectory that escapes an oncoming obstacle without touching static points.
#include <gtest/gtest.h>

#include <cmath>

#include "spot/core/rng.hpp"

#include "spot/backup/backup_planner.hpp"
#include "spot/core/dynamic_limits.hpp"

namespace spot {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Surface points of a vertical cylinder, all moving with v (static when v = 0).
void AddCylinder(PointCloud* cloud, const Vec2& c, double r, const Vec3& v) {
  for (int i = 0; i < 36; ++i) {
    const double a = 2 * kPi * i / 36;
    for (double z = 0.2; z <= 3.2; z += 0.2)
      cloud->push_back(Vec3(c.x() + r * std::cos(a), c.y() + r * std::sin(a), z), v, 0);
  }
}

// A static wall y = y0 for x in [x0, x1], z in [0, 3.2].
void AddWall(PointCloud* cloud, double y0, double x0, double x1) {
  for (double x = x0; x <= x1; x += 0.1)
    for (double z = 0.0; z <= 3.2; z += 0.1) cloud->push_back(Vec3(x, y0, z), Vec3::Zero(), 1);
}

// The vehicle hovering at (5, 0, 1.5); an obstacle 2.5 m ahead coming toward it at 0.4 m/s; a
// static wall on the right at y = -1.5.
PlanRequest OncomingRequest() {
  PlanRequest req;
  req.t_now_s = 10.0;
  req.start.t_s = 10.05;
  req.start.p = Vec3(5, 0, 1.5);
  req.start.v = Vec3::Zero();
  req.measured = req.start;
  req.latency_s = 0.05;
  req.goal = Vec3(16, 0, 1.5);
  req.bounds = Aabb{Vec3(-2, -10, 0.8), Vec3(18, 10, 3.0)};
  req.cloud.stamp_s = 10.0;
  AddCylinder(&req.cloud, Vec2(7.5, 0.3), 0.4, Vec3(-0.4, 0, 0));
  AddWall(&req.cloud, -1.5, 3.0, 8.0);
  TrackedObstacle o;
  o.id = 0;
  o.center = Vec3(7.5, 0.3, 2.5);
  o.size = Vec3(1.3, 1.3, 5.0);
  o.velocity = Vec3(-0.4, 0, 0);
  req.obstacles = {o};
  return req;
}

TEST(BackupPlanner, RayExitDistanceMatchesTheBoxOracle) {
  const HPolytope box = HPolytope::FromAabb(Aabb{Vec3(-1, -2, -3), Vec3(1, 2, 3)});
  EXPECT_NEAR(RayExitDistance(box, Vec3::Zero(), Vec3::UnitX()), 1.0, 1e-12);
  EXPECT_NEAR(RayExitDistance(box, Vec3::Zero(), -Vec3::UnitY()), 2.0, 1e-12);
  const Vec3 diag = Vec3(1, 1, 0).normalized();
  EXPECT_NEAR(RayExitDistance(box, Vec3(0.5, 0, 0), diag), 0.5 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(RayExitDistance(box, Vec3(5, 0, 0), Vec3::UnitX()), 0.0);  // outside
}

TEST(BackupPlanner, StaticPolytopeExcludesStaticPointsAndIgnoresDynamicOnes) {
  const PlanRequest req = OncomingRequest();
  const BackupOptions opt;
  const PolytopeResult poly =
      BuildStaticPolytope(req.start.p, StaticPoints(req.cloud), req.bounds, opt);
  ASSERT_EQ(poly.status, CorridorStatus::kSuccess) << poly.message;
  EXPECT_TRUE(poly.polytope.contains(req.start.p));
  int dynamic_inside = 0;
  for (std::size_t i = 0; i < req.cloud.size(); ++i) {
    if (req.cloud.is_dynamic(i)) {
      dynamic_inside += poly.polytope.contains(req.cloud.points[i]) ? 1 : 0;
    } else {
      EXPECT_GE(poly.polytope.max_violation(req.cloud.points[i]),
                opt.polytope.robot_radius_m - 1e-6);
    }
  }
  // The moving cylinder is 2 m ahead inside the +-3 m box: C_static must not have been cut by it.
  EXPECT_GT(dynamic_inside, 0);
}

TEST(BackupPlanner, BackupGoalLiesOnTheEscapeRayInsideThePolytope) {
  const PlanRequest req = OncomingRequest();
  const BackupOptions opt;
  const PolytopeResult poly =
      BuildStaticPolytope(req.start.p, StaticPoints(req.cloud), req.bounds, opt);
  ASSERT_EQ(poly.status, CorridorStatus::kSuccess);
  const Vec3 dir = EscapeDirection(req.start.p, req.start.v, req.obstacles, req.goal);
  const Vec3 g = BackupGoal(poly.polytope, req.start.p, dir, opt);
  EXPECT_TRUE(poly.polytope.contains(g, 1e-9));
  // On the ray, and exactly goal_margin_m short of the boundary along it.
  const Vec3 d = g - req.start.p;
  EXPECT_NEAR(d.cross(dir).norm(), 0.0, 1e-9);
  EXPECT_GT(d.dot(dir), 0.0);
  EXPECT_NEAR(RayExitDistance(poly.polytope, g, dir), opt.goal_margin_m, 1e-9);
  // Away from the oncoming obstacle (it is ahead in +x).
  EXPECT_LT(dir.x(), 0.0);
}

TEST(BackupPlanner, BackupTrajectoryEscapesTheOncomingObstacle) {
  const PlanRequest req = OncomingRequest();
  const ClearanceMap map = ClearanceMap::FromCloud(req.cloud, req.measured.p);
  Rng rng(42);
  const BackupResult r = PlanBackup(req, map, rng);
  ASSERT_NE(r.status, BackupStatus::kFailed) << r.message;
  EXPECT_NE(r.status, BackupStatus::kBraking) << r.message;
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_TRUE(r.trajectory.all_finite());
  // Starts at the committed state.
  EXPECT_NEAR(r.trajectory.t_begin(), req.start.t_s, 1e-9);
  EXPECT_NEAR((r.trajectory.position(req.start.t_s) - req.start.p).norm(), 0.0, 1e-6);
  EXPECT_NEAR((r.trajectory.velocity(req.start.t_s) - req.start.v).norm(), 0.0, 1e-6);
  // Ends near the backup goal, farther from the obstacle's predicted centre than where it started.
  const double t_end = r.trajectory.t_end();
  const Vec3 end = r.trajectory.position(t_end);
  // Toward the backup goal (all the way unless the corridor had to be truncated at a segment that
  // a moving obstacle sweeps; the FSM then leaves Backup when the trajectory ends).
  EXPECT_LT((end - r.backup_goal).norm(), (req.start.p - r.backup_goal).norm());
  if (r.message.find("truncated") == std::string::npos) {
    EXPECT_LT((end - r.backup_goal).norm(), 1.0) << r.message;
  }
  auto obstacle_at = [&](double t) {
    return Vec3(7.5 - 0.4 * (t - req.cloud.stamp_s), 0.3, 0.0);
  };
  auto horizontal = [](Vec3 v) { v.z() = 0; return v.norm(); };
  EXPECT_GT(horizontal(end - obstacle_at(t_end)), horizontal(req.start.p - obstacle_at(t_end)));
  // Whichever candidate won (tree or escape line), it keeps the vehicle (radius 0.3 m) off the
  // moving cylinder (radius 0.4 m), within the caps, conflict-free over the window.
  EXPECT_TRUE(r.status == BackupStatus::kTreeTrajectory || r.status == BackupStatus::kStraight)
      << r.message;
  EXPECT_TRUE(WithinLimits(r.trajectory, DynamicLimits{1.0, 2.0})) << r.message;
  EXPECT_FALSE(std::isfinite(r.first_conflict_s)) << r.message;
  for (double t = r.trajectory.t_begin(); t <= t_end; t += 0.05)
    EXPECT_GT(horizontal(r.trajectory.position(t) - obstacle_at(t)) - 0.4, 0.3) << t;
  // Never closer than the vehicle radius to the wall (static) points.
  const std::vector<Vec3> wall = StaticPoints(req.cloud);
  for (double t = r.trajectory.t_begin(); t <= t_end; t += 0.05)
    for (const Vec3& q : wall) ASSERT_GT((r.trajectory.position(t) - q).norm(), 0.3) << t;
}

TEST(BackupPlanner, BrakingTrajectoryComesToRest) {
  State s;
  s.t_s = 3.0;
  s.p = Vec3(1, 2, 1.5);
  s.v = Vec3(1.0, -0.5, 0.1);
  const PiecewisePolynomial b = BrakingTrajectory(s, Aabb{Vec3(-10, -10, 0), Vec3(10, 10, 5)});
  EXPECT_NEAR((b.position(3.0) - s.p).norm(), 0.0, 1e-9);
  EXPECT_NEAR((b.velocity(3.0) - s.v).norm(), 0.0, 1e-9);
  EXPECT_NEAR(b.velocity(b.t_end()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(b.acceleration(b.t_end()).norm(), 0.0, 1e-9);
}

TEST(BackupPlanner, EscapeLineGetsGoingWithinTheCapsAndStopsOnTheLine) {
  // From rest, a 3 m line: peak speed reaches the cap (1 m/s; a rest-to-rest min-jerk move over
  // 3 m at the old 0.5 m/s peak would take 11 s), the acceleration stays within 1.05 x 2 m/s^2,
  // after 2 s the vehicle is more than 1 m along, and it ends at rest at most 3 m along the line.
  const DynamicLimits caps{1.0, 2.0};
  Rng rng(5);
  for (int k = 0; k < 50; ++k) {
    State s;
    s.t_s = 2.0;
    s.p = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), 1.5);
    if (k > 0) s.v = Vec3(rng.uniform(-0.7, 0.7), rng.uniform(-0.7, 0.7), 0);
    if (k > 0) s.a = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0);
    const double ang = rng.uniform(-kPi, kPi);
    const Vec3 dir(std::cos(ang), std::sin(ang), 0);
    const PiecewisePolynomial e = EscapeLineTrajectory(s, dir, 3.0, caps);
    ASSERT_FALSE(e.empty()) << k;
    TrajectoryPeaks peaks;
    EXPECT_TRUE(WithinLimits(e, caps, kHandOverTolerance, &peaks)) << k;
    EXPECT_NEAR((e.position(s.t_s) - s.p).norm(), 0.0, 1e-9);
    EXPECT_NEAR((e.velocity(s.t_s) - s.v).norm(), 0.0, 1e-9);
    EXPECT_NEAR((e.acceleration(s.t_s) - s.a).norm(), 0.0, 1e-9);
    EXPECT_NEAR(e.velocity(e.t_end()).norm(), 0.0, 1e-9);
    const Vec3 end = e.position(e.t_end());
    EXPECT_LE((end - s.p).dot(dir), 3.0 + 1e-9) << k;
    if (k == 0) {
      EXPECT_GT(peaks.speed_mps, 0.95);
      EXPECT_GT((e.position(s.t_s + 2.0) - s.p).norm(), 1.0);
      EXPECT_NEAR((end - s.p).cross(dir).norm(), 0.0, 1e-9);  // from rest: on the line
      EXPECT_LT(e.duration(), 5.0);
    }
  }
  // Too short a line: nothing.
  EXPECT_TRUE(EscapeLineTrajectory(State{}, Vec3::UnitX(), 0.1, caps).empty());
}

TEST(BackupPlanner, BrakingWithLimitsStaysWithinTheCaps) {
  State s;
  s.p = Vec3(0, 0, 1.5);
  s.v = Vec3(1.0, 0.3, 0);
  s.a = Vec3(-1.8, 0.9, 0);
  const DynamicLimits caps{1.0, 2.0};
  const PiecewisePolynomial b =
      BrakingTrajectory(s, Aabb{Vec3(-10, -10, 0), Vec3(10, 10, 5)}, caps, 1.0, 0.3);
  EXPECT_TRUE(WithinLimits(b, caps));
  EXPECT_NEAR(b.velocity(b.t_end()).norm(), 0.0, 1e-9);
  // The plain 0.3 s stop from that state would not be (the oracle that the growth is needed).
  EXPECT_FALSE(WithinLimits(BrakingTrajectory(s, Aabb{Vec3(-10, -10, 0), Vec3(10, 10, 5)}, 10.0, 0.3), caps));
}

}  // namespace
}  // namespace spot
