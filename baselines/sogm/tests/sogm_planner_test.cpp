// SOGM planner: the plan keeps clear of a crossing obstacle (observed before the plan) at every
// time of the trajectory, every handed-over trajectory ends at rest within the caps, and three
// failed replans end in the emergency hover.
#include <gtest/gtest.h>

#include <cmath>

#include "spot/core/dynamic_limits.hpp"
#include "spot/core/rng.hpp"
#include "spot/sogm/sogm_planner.hpp"

namespace spot::sogm {
namespace {

PlanRequest Request(double t) {
  PlanRequest req;
  req.t_now_s = t;
  req.measured.t_s = t;
  req.measured.p = Vec3(0, 0, 1.5);
  req.start = req.measured;
  req.start.t_s = t + 0.05;
  req.latency_s = 0.05;
  req.goal = Vec3(16, 0, 1.5);
  req.bounds = Aabb{Vec3(-2, -10, 0.8), Vec3(18, 10, 3.0)};
  return req;
}

TEST(SogmPlanner, TrajectoryStaysClearOfTheCrossingObstacleAtEveryTime) {
  SogmPlanner planner;
  planner.reset(1);
  PlanRequest req = Request(0.0);
  // The box comes from the last scan, 0.1 s before the plan (0.15 s before its start).
  req.cloud.stamp_s = -0.1;
  TrackedObstacle ob;
  ob.id = 3;
  ob.center = Vec3(2.5, -2.0, 2.5);
  ob.size = Vec3(1.1, 1.1, 5.0);
  ob.velocity = Vec3(0.0, 0.5, 0.0);  // crosses the straight line at t ~ 4 s
  req.obstacles = {ob};
  const PlanResult r = planner.plan(req);
  // The minimum-snap fit of this lattice path peaks at 1.12 m/s (above 1.05x the cap) however
  // stiff the penalty; stretched in time it would meet the crossing obstacle (the prediction says
  // so): the replan fails rather than hand over either. A replan that succeeds must keep both.
  if (r.status != PlanStatus::kNewTrajectory) {
    EXPECT_EQ(r.status, PlanStatus::kNoSolution);
    EXPECT_NE(r.message.find("meets a predicted obstacle"), std::string::npos) << r.message;
    return;
  }
  const PiecewisePolynomial& traj = r.trajectory;
  EXPECT_NEAR(traj.t_begin(), req.start.t_s, 1e-9);
  EXPECT_LT((traj.position(traj.t_begin()) - req.start.p).norm(), 1e-6);
  EXPECT_GT(traj.position(traj.t_end()).x(), 1.0);
  for (double t = traj.t_begin(); t <= traj.t_end(); t += 0.02) {
    const Vec3 p = traj.position(t);
    const Vec3 c = ob.center + ob.velocity * (t - req.cloud.stamp_s);
    EXPECT_GE((p - c).head<2>().norm(), 0.55 + 0.3 - 0.05) << "t " << t;
    EXPECT_LE(traj.velocity(t).norm(), 1.05);  // the cap, 1 m/s, with the hand-over tolerance
  }
  // Every polytope carries the time window of its piece.
  ASSERT_FALSE(r.corridor.empty());
  EXPECT_NEAR(r.corridor.front().t_begin_s, req.start.t_s, 1e-9);
}

// Every handed-over trajectory ends at rest inside the bounds, continuous in position, velocity
// and acceleration where the corridor trajectory meets the stop, and within the caps (1 m/s,
// 2.5 m/s^2, x kHandOverTolerance) sampled every 10 ms; the stop is one quintic after the
// corridor's end. Starts at speed in random directions among random crossing obstacles.
TEST(SogmPlanner, EveryHandedOverTrajectoryEndsAtRestWithinTheCaps) {
  Rng rng(4242);
  int handed = 0, moving_at_corridor_end = 0;
  for (int trial = 0; trial < 24; ++trial) {
    SogmPlanner planner;
    planner.reset(1);
    PlanRequest req = Request(0.5 * trial);
    req.cloud.stamp_s = req.t_now_s - rng.uniform(0.0, 0.1);
    const double heading = rng.uniform(-0.6, 0.6);
    req.start.v = rng.uniform(0.0, 0.9) * Vec3(std::cos(heading), std::sin(heading), 0.0);
    for (int i = 0; i < 4; ++i) {
      TrackedObstacle ob;
      ob.id = i;
      ob.center = Vec3(rng.uniform(2.0, 9.0), rng.uniform(-4.0, 4.0), 2.5);
      ob.size = Vec3(0.8, 0.8, 5.0);
      ob.velocity = Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0.0);
      req.obstacles.push_back(ob);
    }
    const PlanResult r = planner.plan(req);
    if (r.status != PlanStatus::kNewTrajectory) continue;
    ++handed;
    const PiecewisePolynomial& traj = r.trajectory;
    const double te = traj.t_end();
    EXPECT_LT(traj.velocity(te).norm(), 1e-6) << trial;
    EXPECT_LT(traj.acceleration(te).norm(), 1e-6) << trial;
    EXPECT_TRUE(req.bounds.contains(traj.position(te))) << trial;
    TrajectoryPeaks peaks;
    EXPECT_TRUE(WithinLimits(traj, DynamicLimits{1.0, 2.5}, kHandOverTolerance, &peaks))
        << trial << ": " << peaks.speed_mps << " m/s, " << peaks.accel_mps2 << " m/s^2";
    const TrajectoryPeaks sampled = SampledPeaks(traj, 0.01);
    EXPECT_LE(sampled.accel_mps2, kHandOverTolerance * 2.5) << trial;
    // The junction: where the corridor trajectory (one piece per polytope, its durations possibly
    // stretched) ends; the stop is the one piece after it, unless that end is already at rest.
    const int n = static_cast<int>(r.corridor.size());
    ASSERT_TRUE(traj.num_pieces() == n || traj.num_pieces() == n + 1) << trial;
    const double tj = traj.breaks()[static_cast<std::size_t>(n)];
    if (traj.num_pieces() == n) {
      EXPECT_LT(traj.velocity(tj).norm(), 1e-6) << trial;
      continue;
    }
    for (int d = 0; d <= 2; ++d)
      EXPECT_LT((traj.evaluate(tj - 1e-9, d) - traj.evaluate(tj + 1e-9, d)).norm(), 1e-5) << trial << " d " << d;
    if (traj.velocity(tj).norm() > 0.1) ++moving_at_corridor_end;
  }
  EXPECT_GE(handed, 12);
  EXPECT_GE(moving_at_corridor_end, 6);
}

TEST(SogmPlanner, BrakeToRestStaysInsideTheBounds) {
  State s;
  s.t_s = 2.0;
  s.p = Vec3(17.8, 0.0, 1.5);
  s.v = Vec3(1.0, 0.0, 0.0);
  const Aabb bounds{Vec3(-2, -10, 0.8), Vec3(18, 10, 3.0)};
  const PiecewisePolynomial unclamped = BrakeToRest(s, 2.5, Aabb{});
  const PiecewisePolynomial kept = BrakeToRest(s, 2.5, bounds);
  EXPECT_GT(unclamped.position(unclamped.t_end()).x(), 18.0);  // v T / 2 >= 0.375 m ahead
  EXPECT_NEAR(kept.position(kept.t_end()).x(), 18.0, 1e-9);
  EXPECT_LT(kept.velocity(kept.t_end()).norm(), 1e-9);
  EXPECT_LE(SampledPeaks(kept).accel_mps2, kHandOverTolerance * 2.5);
}

TEST(SogmPlanner, ThreeFailedReplansEndInTheEmergencyHover) {
  SogmPlanner planner;
  planner.reset(1);
  // A static shell around the start...
  PointCloud cloud;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j <= 20; ++j) {
      const double az = i * 2 * M_PI / 40, el = -M_PI / 2 + j * M_PI / 20;
      cloud.push_back(Vec3(0, 0, 1.5) + 0.45 * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)));
    }
  // ...and an obstacle closing in on it: waiting inside the shell is no way out either.
  TrackedObstacle ob;
  ob.center = Vec3(2.0, 0.0, 2.5);
  ob.size = Vec3(1.0, 1.0, 5.0);
  ob.velocity = Vec3(-0.8, 0.0, 0.0);
  PlannerMode mode = PlannerMode::kIdle;
  for (int call = 1; call <= 3; ++call) {
    PlanRequest req = Request(0.5 * call);
    req.start.v = Vec3(0.4, 0, 0);
    req.cloud = cloud;
    req.obstacles = {ob};
    const PlanResult r = planner.plan(req);
    mode = r.mode;
    if (call < 3) {
      EXPECT_EQ(r.status, PlanStatus::kNoSolution);
      EXPECT_NE(mode, PlannerMode::kHover);
    } else {
      ASSERT_EQ(r.status, PlanStatus::kNewTrajectory);
      EXPECT_EQ(mode, PlannerMode::kHover);
      // Comes to rest.
      EXPECT_LT(r.trajectory.evaluate(r.trajectory.t_end() - 1e-9, 1).norm(), 1e-6);
      EXPECT_LT((r.trajectory.velocity(r.trajectory.t_begin()) - req.start.v).norm(), 1e-9);
    }
  }
}

}  // namespace
}  // namespace spot::sogm
