// SPOT's state machine driven directly with hand-made requests (no simulator): a perfect-tracking
// vehicle flies whatever the planner returns; obstacles are moving cylinders seen within 6 m.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>

#include "scripted_world.hpp"
#include "spot/spot/spot_planner.hpp"

namespace spot {
namespace {

using test::Apply;
using test::Count;
using test::MakeRequest;
using test::MovingCylinder;

const Vec3 kStart(0, 0, 1.5);
const Vec3 kGoal(16, 0, 1.5);

// A fly-through: runs the planner at its period until the goal, a time limit or `stop` returns
// true; collects every mode switch.
struct Flight {
  PiecewisePolynomial active;
  std::vector<PlannerMode> switches;
  double t = 0.0;
  std::uint64_t hash = 1469598103934665603ull;

  template <class Stop>
  void fly(SpotPlanner& planner, const std::vector<MovingCylinder>& cyl, double t_end, Stop stop) {
    for (; t < t_end; t += planner.period_s()) {
      const PlanRequest req = MakeRequest(t, active, kStart, cyl, kGoal);
      const PlanResult r = planner.plan(req);
      ASSERT_NE(r.status, PlanStatus::kError) << r.message;
      for (PlannerMode m : r.mode_switches) switches.push_back(m);
      Apply(r, &active);
      if (r.status == PlanStatus::kNewTrajectory) {
        ASSERT_TRUE(r.trajectory.all_finite());
        // A new trajectory starts at the requested start state.
        ASSERT_NEAR(r.trajectory.t_begin(), req.start.t_s, 1e-9);
        ASSERT_LT((r.trajectory.position(req.start.t_s) - req.start.p).norm(), 1e-6);
        for (const auto& c : r.trajectory.coeffs()) mix(c.data(), c.size());
      }
      if (stop(req, r)) return;
    }
  }
  void mix(const double* d, long n) {
    for (long i = 0; i < n; ++i) {
      std::uint64_t b;
      std::memcpy(&b, &d[i], sizeof b);
      hash = (hash ^ b) * 1099511628211ull;
    }
  }
};

// Obstacles well off the straight line, drifting parallel to it.
std::vector<MovingCylinder> ClearWorld() {
  return {{Vec2(5, 5), 0.4, Vec2(0.2, 0)}, {Vec2(10, -5), 0.3, Vec2(-0.2, 0)},
          {Vec2(13, 6), 0.5, Vec2(0, 0.1)}};
}

TEST(SpotPlanner, ClearCorridorReachesTheGoalWithoutBackupAndAtMostOneReplan) {
  SpotPlanner planner;
  planner.reset(11);
  Flight f;
  f.fly(planner, ClearWorld(), 60.0, [](const PlanRequest&, const PlanResult& r) {
    return r.mode == PlannerMode::kGoalReached;
  });
  EXPECT_EQ(planner.mode(), PlannerMode::kGoalReached);
  EXPECT_EQ(Count(f.switches, PlannerMode::kBackup), 0);
  EXPECT_GE(Count(f.switches, PlannerMode::kInitial), 1);
  EXPECT_LE(Count(f.switches, PlannerMode::kInitial) - 1, 1);
  // 16 m at a tree speed of 0.75 m/s: well under a minute.
  EXPECT_LT(f.t, 40.0);
  std::printf("clear flight: %.1f s, %d initial entries\n", f.t,
              Count(f.switches, PlannerMode::kInitial));
}

// Fly the clear world until Incremental mode, then put an obstacle on a collision course with the
// committed trajectory: it reaches the trajectory's position at t + 1.5 s at that very time.
struct CollisionCourse {
  std::vector<MovingCylinder> world = ClearWorld();
  double t_hit = 0.0;
  Vec3 p_hit = Vec3::Zero();
};

CollisionCourse SetUpCollisionCourse(SpotPlanner& planner, Flight& f) {
  f.fly(planner, ClearWorld(), 10.0, [](const PlanRequest& req, const PlanResult& r) {
    return r.mode == PlannerMode::kIncremental && req.t_now_s > 2.0;
  });
  f.t += planner.period_s();
  CollisionCourse cc;
  cc.t_hit = f.t + 1.5;
  cc.p_hit = f.active.position(cc.t_hit);
  // Coming from the left (+y) at 0.5 m/s, radius 0.4 m, centred on the trajectory at t_hit.
  MovingCylinder c;
  c.r = 0.4;
  c.v = Vec2(0, -0.5);
  c.c = Vec2(cc.p_hit.x(), cc.p_hit.y()) - c.v * cc.t_hit;
  cc.world.push_back(c);
  return cc;
}

TEST(SpotPlanner, ObstacleOnCollisionCourseTriggersBackupWithinOneCycle) {
  SpotPlanner planner;
  planner.reset(5);
  Flight f;
  CollisionCourse cc = SetUpCollisionCourse(planner, f);
  ASSERT_EQ(planner.mode(), PlannerMode::kIncremental);
  const PlanRequest req = MakeRequest(f.t, f.active, kStart, cc.world, kGoal);
  const PlanResult r = planner.plan(req);
  EXPECT_EQ(Count(r.mode_switches, PlannerMode::kBackup), 1) << r.message;
  // Backup first tries a goal-directed plan (paper Fig. 1 d): either it passed the monitor and the
  // FSM is back in Incremental via Initial, or a backup trajectory is flown.
  if (r.mode == PlannerMode::kIncremental)
    EXPECT_EQ(Count(r.mode_switches, PlannerMode::kInitial), 1) << r.message;
  else
    EXPECT_EQ(r.mode, PlannerMode::kBackup) << r.message;
  ASSERT_EQ(r.status, PlanStatus::kNewTrajectory);
  // The backup trajectory no longer meets the obstacle at t_hit.
  const Vec2 obstacle = cc.world.back().at(cc.t_hit);
  const Vec3 p = r.trajectory.position(cc.t_hit);
  EXPECT_GT((p.head<2>() - obstacle).norm() - 0.4, 0.3);
}

TEST(SpotPlanner, WithoutBackupTheSameThreatReplansInstead) {
  SpotOptions o;
  o.name = "spot-nobackup";
  o.enable_backup = false;
  SpotPlanner planner(o);
  planner.reset(5);
  Flight f;
  CollisionCourse cc = SetUpCollisionCourse(planner, f);
  const PlanResult r = planner.plan(MakeRequest(f.t, f.active, kStart, cc.world, kGoal));
  EXPECT_EQ(Count(r.mode_switches, PlannerMode::kBackup), 0);
  EXPECT_EQ(Count(r.mode_switches, PlannerMode::kInitial), 1) << r.message;
  EXPECT_NE(r.mode, PlannerMode::kBackup);
}

TEST(SpotPlanner, BackupIsLeftForInitialOnlyForAGoalPathOrAtTheBackupGoal) {
  SpotPlanner planner;
  planner.reset(5);
  Flight f;
  CollisionCourse cc = SetUpCollisionCourse(planner, f);
  Flight g = f;
  g.switches.clear();
  bool was_in_backup = false;
  bool left_properly = true;
  int left = 0;
  double backup_end_s = 0.0;
  g.fly(planner, cc.world, f.t + 30.0, [&](const PlanRequest& req, const PlanResult& r) {
    const bool entered = Count(r.mode_switches, PlannerMode::kBackup) > 0;
    const bool was = was_in_backup || planner.mode() == PlannerMode::kBackup;
    if (r.mode == PlannerMode::kBackup && r.status == PlanStatus::kNewTrajectory)
      backup_end_s = r.trajectory.t_end();
    if ((was || entered) && Count(r.mode_switches, PlannerMode::kInitial) > 0) {
      // Leaving Backup: a goal path that passed the monitor (now Incremental), or at the backup
      // goal / end of the backup trajectory (then Initial, which may hover).
      const bool goal_path = r.mode == PlannerMode::kIncremental &&
                             r.message.find("goal path safe") != std::string::npos;
      const bool at_goal = (req.measured.p - planner.backup_goal()).norm() < 1.0 ||
                           req.t_now_s >= backup_end_s;
      left_properly = left_properly && (goal_path || at_goal);
      ++left;
    }
    was_in_backup = r.mode == PlannerMode::kBackup;
    return left > 0 && r.mode == PlannerMode::kIncremental;
  });
  EXPECT_TRUE(left_properly);
  EXPECT_GE(Count(g.switches, PlannerMode::kBackup), 1);
  EXPECT_GE(left, 1);
  EXPECT_GE(Count(g.switches, PlannerMode::kInitial), 1);
}

TEST(SpotPlanner, SameSeedGivesTheSameFlight) {
  std::uint64_t hashes[2];
  for (int run = 0; run < 2; ++run) {
    SpotPlanner planner;
    planner.reset(77);
    Flight f;
    CollisionCourse cc = SetUpCollisionCourse(planner, f);
    f.fly(planner, cc.world, f.t + 15.0, [](const PlanRequest&, const PlanResult&) {
      return false;
    });
    hashes[run] = f.hash;
  }
  EXPECT_EQ(hashes[0], hashes[1]);
}

}  // namespace
}  // namespace spot

namespace spot {
namespace {

// The situation of results/paper, 30 obstacles, trial 10 (issue 23): the goal lies on the arena's
// face x = 16, and a slow obstacle is parked beside it (surface 0.3 m from the goal, leaving at
// 0.06 m/s). Before, the state machine alternated Hover ("hover unsafe") and a braking Backup in
// place every 0.2 s for 20 s. Now: no more than 4 mode switches in any 2 s while the vehicle
// moves less than 0.5 m, and an arrival within the success ball.
// Flies the situation with `options`; returns the arrival time (negative: none within 60 s) and
// checks the livelock bound over every 2 s window.
double FlyParkedGoal(const SpotOptions& options, int* n_switches) {
  const Vec3 start(12.0, -1.85, 1.5);
  const std::vector<MovingCylinder> world = {{Vec2(15.7, 0.5), 0.3, Vec2(0, 0.06)}};
  SpotPlanner planner(options);
  planner.reset(10);
  PiecewisePolynomial active;
  struct Switch {
    double t;
    Vec3 p;
  };
  std::vector<Switch> switches;
  double t_arrive = -1.0;
  for (double t = 0.0; t < 60.0; t += planner.period_s()) {
    PlanRequest req = MakeRequest(t, active, start, world, kGoal);
    req.bounds = Aabb{Vec3(0, -8, 0.8), Vec3(16, 8, 3.0)};  // the arena: the goal is on its face
    const PlanResult r = planner.plan(req);
    EXPECT_NE(r.status, PlanStatus::kError) << r.message;
    for (std::size_t k = 0; k < r.mode_switches.size(); ++k) switches.push_back({t, req.measured.p});
    Apply(r, &active);
    if ((req.measured.p - kGoal).norm() <= 1.0) {
      t_arrive = t;
      break;
    }
  }
  for (std::size_t i = 0; i < switches.size(); ++i) {
    std::size_t j = i;
    double moved = 0.0;
    while (j + 1 < switches.size() && switches[j + 1].t < switches[i].t + 2.0) {
      ++j;
      moved = std::max(moved, (switches[j].p - switches[i].p).norm());
    }
    if (j - i + 1 > 4) {
      EXPECT_GE(moved, 0.5) << (j - i + 1) << " switches from t=" << switches[i].t;
    }
  }
  *n_switches = static_cast<int>(switches.size());
  return t_arrive;
}

TEST(SpotPlanner, GoalOnTheArenaFaceWithAParkedObstacleNeitherLivelocksNorFailsToArrive) {
  int n = 0;
  // A free point of the success ball is reachable at once.
  const double t_region = FlyParkedGoal(SpotOptions{}, &n);
  EXPECT_GT(t_region, 0.0) << "no arrival within 60 s; " << n << " mode switches";
  std::printf("parked obstacle, goal region: arrival at %.1f s, %d mode switches\n", t_region, n);
  // Only the goal itself (occupied until the obstacle has moved on, about 12 s): SPOT holds at a
  // standoff without cycling and arrives once the obstacle leaves.
  SpotOptions centre_only;
  centre_only.goal_region_m = 0.0;
  const double t_centre = FlyParkedGoal(centre_only, &n);
  EXPECT_GT(t_centre, 0.0) << "no arrival within 60 s; " << n << " mode switches";
  std::printf("parked obstacle, goal centre only: arrival at %.1f s, %d mode switches\n", t_centre, n);
}

// Issue 23: a re-timed trajectory no longer passes its corridor at the times the obstacle sweeps
// assumed, so it must be checked against the obstacle motion over its whole duration before it is
// handed over. With the caps (0.5 m/s) below the tree's speed (0.75 m/s) nearly every trajectory
// is re-timed. Invariant on every normal-mode hand-over, against brute force over the request's
// cloud (constant velocity from the cloud's stamp, at the criterion's own 0.1 s samples): no
// dynamic point within the criterion's 0.5 m (less the time bin's 0.05 s x speed) from the start
// to the trajectory's end plus its 3 s of rest, or to the prediction horizon when that comes first.
TEST(SpotPlanner, EveryReTimedHandOverIsClearOfTheObstacleMotionOverItsWholeDuration) {
  SpotOptions o;
  o.max_speed_mps = 0.5;
  SpotPlanner planner(o);
  planner.reset(7);
  const std::vector<MovingCylinder> world = {
      {Vec2(4, 4), 0.4, Vec2(0, -0.35)},  {Vec2(7, -5), 0.3, Vec2(0, 0.4)},  {Vec2(10, 5), 0.5, Vec2(-0.1, -0.3)},
      {Vec2(12, -4), 0.4, Vec2(0, 0.25)}, {Vec2(6, 0.5), 0.3, Vec2(0.2, 0)}, {Vec2(14, 3), 0.3, Vec2(0, -0.2)}};
  const double need = planner.options().monitor.criterion.min_distance_m - 0.05 * 0.45 - 1e-9;
  int retimed = 0, checked = 0;
  double longest_s = 0.0;
  Flight f;
  f.fly(planner, world, 90.0, [&](const PlanRequest& req, const PlanResult& r) {
    const bool normal = r.mode == PlannerMode::kIncremental && r.status == PlanStatus::kNewTrajectory &&
                        r.message.find("braking") == std::string::npos;
    if (!normal) return r.mode == PlannerMode::kGoalReached;
    ++checked;
    if (r.message.find("re-timed") != std::string::npos) ++retimed;
    const PiecewisePolynomial& traj = r.trajectory;
    const double t0 = req.start.t_s;
    const double t_w = std::min(traj.t_end() + 3.0, req.cloud.stamp_s + 8.0);
    longest_s = std::max(longest_s, t_w - t0);
    for (double t = t0; t <= t_w + 1e-9; t += 0.1) {
      const Vec3 p = traj.position(std::min(t, traj.t_end()));
      for (std::size_t i = 0; i < req.cloud.size(); ++i) {
        if (!req.cloud.is_dynamic(i)) continue;
        const Vec3 q = req.cloud.points[i] + (t - req.cloud.stamp_s) * req.cloud.velocities[i];
        EXPECT_GE((p - q).norm(), need) << "hand-over at t=" << req.t_now_s << " sample t=" << t << ": "
                                        << r.message;
      }
    }
    return false;
  });
  std::printf("%d hand-overs checked, %d re-timed, longest window %.1f s, flight %.1f s\n", checked, retimed,
              longest_s, f.t);
  EXPECT_GE(retimed, 3);
  // The windows reach past the monitor's old look-ahead, max(3 s, 0.5 T).
  EXPECT_GT(longest_s, 5.0);
}

}  // namespace
}  // namespace spot
