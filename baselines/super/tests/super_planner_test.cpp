// SUPER planner: the backup comes to rest inside its polytope, the committed trajectory stays in
// known-free space and clear of every obstacle, on a scripted lidar scan of a few cylinders.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "spot/super/super_planner.hpp"

namespace spot::super {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Cyl { double x, y, r; };

// An ideal lidar (the closed loop's pattern: 360 x 20 beams over +-30 deg, 6 m) against vertical
// cylinders of height 5 m and the ground plane.
PointCloud Scan(const Vec3& origin, const std::vector<Cyl>& cyls) {
  PointCloud cloud;
  for (int v = 0; v < 20; ++v)
    for (int h = 0; h < 360; ++h) {
      const double el = (-30.0 + v * 60.0 / 19.0) * kPi / 180.0, az = h * kPi / 180.0;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double best = 6.0;
      if (d.z() < 0) best = std::min(best, -origin.z() / d.z());
      for (const Cyl& c : cyls) {
        const double ox = origin.x() - c.x, oy = origin.y() - c.y;
        const double a = d.x() * d.x() + d.y() * d.y(), b = 2 * (ox * d.x() + oy * d.y());
        const double cc = ox * ox + oy * oy - c.r * c.r, disc = b * b - 4 * a * cc;
        if (a < 1e-12 || disc < 0) continue;
        const double t = (-b - std::sqrt(disc)) / (2 * a);
        if (t > 0 && t < best && origin.z() + t * d.z() <= 5.0) best = t;
      }
      if (best < 6.0) cloud.push_back(origin + best * d);
    }
  return cloud;
}

double DistanceToCylinders(const Vec3& p, const std::vector<Cyl>& cyls) {
  double d = std::numeric_limits<double>::infinity();
  for (const Cyl& c : cyls) d = std::min(d, std::hypot(p.x() - c.x, p.y() - c.y) - c.r);
  return d;
}

TEST(SuperBackup, RefusesABackupThatWouldBrakeHarderThanTheLimit) {
  // 5 m/s needs at least v^2 / (2 a) = 2.5 m to stop at 5 m/s^2; the polytope leaves 1 m.
  const HPolytope poly = HPolytope::FromAabb(Aabb{Vec3(0, -1, 0.5), Vec3(1.5, 1, 2.5)}).normalized();
  State branch;
  branch.t_s = 0.0;
  branch.p = Vec3(0.5, 0.0, 1.5);
  branch.v = Vec3(5.0, 0.0, 0.0);
  EXPECT_TRUE(BackupToRest(branch, poly, 5.0, 5.0, 120.0).empty());
}

TEST(SuperBackup, BackupEndsAtRestInsideItsPolytopeWithinTheAccelerationLimit) {
  // Room for a smooth stop from 5.2 m/s (about 1.4 v^2 / (2 a) = 3.8 m along the velocity).
  const HPolytope poly = HPolytope::FromAabb(Aabb{Vec3(0, -1, 0.5), Vec3(6, 2, 2.5)}).normalized();
  for (double speed : {1.0, 3.0, 5.0}) {
    State branch;
    branch.t_s = 2.0;
    branch.p = Vec3(0.5, 0.2, 1.5);
    branch.v = Vec3(speed, 0.3 * speed, 0.0);
    const PiecewisePolynomial backup = BackupToRest(branch, poly, 5.0, 5.0, 120.0);
    ASSERT_FALSE(backup.empty()) << "speed " << speed;
    EXPECT_NEAR(backup.t_begin(), branch.t_s, 1e-12);
    EXPECT_EQ(backup.num_pieces(), 2);
    EXPECT_LT((backup.position(branch.t_s) - branch.p).norm(), 1e-6);
    EXPECT_LT((backup.velocity(branch.t_s) - branch.v).norm(), 1e-6);
    const double te = backup.t_end();
    EXPECT_LT(backup.evaluate(te - 1e-9, 1).norm(), 1e-5);
    EXPECT_LT(backup.evaluate(te - 1e-9, 2).norm(), 1e-4);
    for (int k = 0; k <= 400; ++k) {
      const Vec3 p = backup.position(branch.t_s + (te - branch.t_s) * k / 400.0);
      EXPECT_LE(poly.max_violation(p), 0.02) << "speed " << speed << " sample " << k;
    }
    EXPECT_TRUE(poly.contains(backup.position(te)));
    for (int k = 0; k <= 400; ++k)
      EXPECT_LE(backup.acceleration(branch.t_s + (te - branch.t_s) * k / 400.0).norm(), 1.1 * 5.0 + 1e-9);
  }
}

TEST(SuperBackup, TruncateThenConcatenateIsContinuousAtTheBranch) {
  State a, b;
  a.t_s = 0.0; a.p = Vec3(0, 0, 1); a.v = Vec3(1, 0, 0);
  b.t_s = 2.0; b.p = Vec3(2, 1, 1); b.v = Vec3(1, 0, 0);
  const PiecewisePolynomial q = PiecewisePolynomial::QuinticBetween(a, b);
  const PiecewisePolynomial head = TruncateAt(q, 0.8);
  EXPECT_NEAR(head.t_end(), 0.8, 1e-12);
  State mid = q.state(0.8);
  mid.t_s = 0.8;
  State rest;
  rest.t_s = 1.8; rest.p = mid.p + Vec3(0.4, 0, 0);
  const PiecewisePolynomial joined = Concatenate(head, PiecewisePolynomial::QuinticBetween(mid, rest));
  for (int d = 0; d <= 2; ++d)
    EXPECT_LT((joined.evaluate(0.8 - 1e-9, d) - joined.evaluate(0.8 + 1e-9, d)).norm(), 1e-6) << d;
  EXPECT_NEAR(joined.t_end(), 1.8, 1e-12);
}

TEST(SuperPlanner, CommitsATrajectoryThatStaysClearAndStopsInKnownFreeSpace) {
  const std::vector<Cyl> cyls = {{3.0, 0.2, 0.4}, {4.5, -1.2, 0.3}, {5.5, 1.0, 0.5}, {2.0, -2.0, 0.35}};
  for (double vmax : {1.0, 5.0}) {
    SuperOptions opt = vmax > 2 ? Super5Options() : Super1Options();
    SuperPlanner planner(opt);
    planner.reset(1);
    PlanRequest req;
    req.t_now_s = 0.0;
    req.measured.p = Vec3(0, 0, 1.5);
    req.start = req.measured;
    req.start.t_s = 0.05;
    req.latency_s = 0.05;
    req.goal = Vec3(16, 0, 1.5);
    req.bounds = Aabb{Vec3(-2, -10, 0.8), Vec3(18, 10, 3.0)};
    req.cloud = Scan(req.measured.p + Vec3(0, 0, 0.4), cyls);
    const PlanResult r = planner.plan(req);
    ASSERT_EQ(r.status, PlanStatus::kNewTrajectory) << r.message;
    const PiecewisePolynomial& traj = r.trajectory;
    ASSERT_TRUE(planner.last_plan().has_value());
    const SuperPlan& plan = *planner.last_plan();
    EXPECT_NEAR(traj.t_begin(), req.start.t_s, 1e-9);
    EXPECT_LT((traj.position(traj.t_begin()) - req.start.p).norm(), 1e-6);
    // Ends at rest.
    EXPECT_LT(traj.evaluate(traj.t_end() - 1e-9, 1).norm(), 1e-4);
    const OccupancyMap& map = *planner.map();
    for (double t = traj.t_begin(); t <= traj.t_end(); t += 0.01) {
      const Vec3 p = traj.position(t);
      // Clear of every obstacle by the robot radius (small tolerance for the cell-centre model).
      EXPECT_GE(DistanceToCylinders(p, cyls), opt.robot_radius_m - 0.1) << "t " << t;
      // Never in unknown or occupied space: the committed trajectory is known-free.
      EXPECT_EQ(map.state_at(p), CellState::kFree) << "t " << t << " vmax " << vmax;
      EXPECT_LE(traj.velocity(t).norm(), 1.2 * vmax);
    }
    EXPECT_TRUE(plan.backup_polytope.contains(traj.position(traj.t_end()), 1e-6));
    // The exploratory part makes progress toward the goal.
    EXPECT_GT(plan.exploratory.position(plan.exploratory.t_end()).x(), 3.0);
  }
}

}  // namespace
}  // namespace spot::super
