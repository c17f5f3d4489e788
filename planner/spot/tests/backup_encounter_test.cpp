// Scripted encounters in a planner-level closed loop (an ideal point-mass vehicle that flies every
// trajectory SPOT hands over exactly; obstacles are cylinders at constant velocity, seen within
// 6 m; scripted_world.hpp). The vehicle hovers at (8, 0, 1.5) because its goal lies inside a static
// cylinder (no path exists); an obstacle at 1 m/s comes on a collision course from ahead (the goal
// side), the side or behind. Oracles: without the backup the same case collides (the backup is
// what saves it); with it the vehicle moves at least 1 m within 2 s of entering Backup and never
// collides. Every trajectory handed over is within 1.05 x the caps, sampled every 10 ms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "scripted_world.hpp"
#include "spot/core/dynamic_limits.hpp"
#include "spot/spot/spot_planner.hpp"

namespace spot {
namespace {

using test::Apply;
using test::Count;
using test::MakeRequest;
using test::MovingCylinder;

const Vec3 kHover(8, 0, 1.5);
const Vec3 kBlockedGoal(13, 0, 1.5);
constexpr double kVehicleRadius = 0.3;  // the paper scenario's collision radius
constexpr double kThreatRadius = 0.4;

// The static cylinder the goal sits in, and the threat starting 4.5 m from the vehicle on a
// head-on course along `from` (unit vector from the vehicle toward the threat's start).
std::vector<MovingCylinder> Encounter(const Vec2& from) {
  MovingCylinder blocker{Vec2(kBlockedGoal.x(), kBlockedGoal.y()), 0.6, Vec2::Zero()};
  MovingCylinder threat{kHover.head<2>() + 4.5 * from, kThreatRadius, -1.0 * from};
  return {blocker, threat};
}

struct EncounterResult {
  double min_surface_gap_m = std::numeric_limits<double>::infinity();  // to the threat's surface
  double t_backup_s = -1.0;           // first entry into Backup (-1: never)
  double moved_2s_after_backup_m = 0.0;
  int trajectories = 0;
  int above_caps = 0;
  std::string worst;
};

// Fly `seconds` of the encounter with an ideal vehicle; the threat is index 1.
EncounterResult Fly(SpotPlanner& planner, const std::vector<MovingCylinder>& world,
                    double seconds) {
  EncounterResult out;
  PiecewisePolynomial active;
  const DynamicLimits caps{planner.options().max_speed_mps, planner.options().max_accel_mps2};
  Vec3 p_at_backup = kHover;
  for (double t = 0.0; t < seconds; t += planner.period_s()) {
    const PlanRequest req = MakeRequest(t, active, kHover, world, kBlockedGoal);
    const PlanResult r = planner.plan(req);
    EXPECT_NE(r.status, PlanStatus::kError) << r.message;
    if (out.t_backup_s < 0.0 && Count(r.mode_switches, PlannerMode::kBackup) > 0) {
      out.t_backup_s = t;
      p_at_backup = req.measured.p;
    }
    if (r.status == PlanStatus::kNewTrajectory) {
      ++out.trajectories;
      TrajectoryPeaks peaks;
      if (!WithinLimits(r.trajectory, caps, kHandOverTolerance, &peaks)) {
        ++out.above_caps;
        out.worst = std::to_string(peaks.speed_mps) + " m/s, " + std::to_string(peaks.accel_mps2) +
                    " m/s^2: " + r.message;
      }
    }
    Apply(r, &active);
    // The vehicle between this cycle and the next, every 10 ms.
    for (double s = t; s < t + planner.period_s() - 1e-9; s += 0.01) {
      const Vec3 p = active.empty() ? kHover : active.position(s);
      const Vec2 c = world[1].at(s);
      out.min_surface_gap_m = std::min(out.min_surface_gap_m, (p.head<2>() - c).norm() - kThreatRadius);
      if (out.t_backup_s >= 0.0 && s <= out.t_backup_s + 2.0 + 1e-9)
        out.moved_2s_after_backup_m = std::max(out.moved_2s_after_backup_m, (p - p_at_backup).norm());
    }
  }
  return out;
}

void CheckEncounter(const Vec2& from, const char* name) {
  const std::vector<MovingCylinder> world = Encounter(from);
  SpotPlanner with(SpotOptions{});
  with.reset(3);
  const EncounterResult a = Fly(with, world, 9.0);
  EXPECT_GE(a.t_backup_s, 0.0) << name << ": never entered Backup";
  EXPECT_GE(a.moved_2s_after_backup_m, 1.0) << name;
  EXPECT_GT(a.min_surface_gap_m, kVehicleRadius) << name << ": the vehicle was hit";
  EXPECT_EQ(a.above_caps, 0) << name << ": " << a.worst;
  EXPECT_GT(a.trajectories, 0);

  SpotOptions o;
  o.name = "spot-nobackup";
  o.enable_backup = false;
  SpotPlanner without(o);
  without.reset(3);
  const EncounterResult b = Fly(without, world, 9.0);
  EXPECT_LT(b.t_backup_s, 0.0);
  EXPECT_LE(b.min_surface_gap_m, kVehicleRadius) << name << ": the oracle case must collide";
  EXPECT_EQ(b.above_caps, 0) << name << ": " << b.worst;
}

TEST(BackupEncounter, HeadOnObstacleIsEscapedAndCollidesWithoutBackup) {
  CheckEncounter(Vec2(1, 0), "head-on");
}

TEST(BackupEncounter, ObstacleFromTheSideIsEscapedAndCollidesWithoutBackup) {
  CheckEncounter(Vec2(0, 1), "side");
}

TEST(BackupEncounter, ObstacleFromBehindIsEscapedAndCollidesWithoutBackup) {
  CheckEncounter(Vec2(-1, 0), "behind");
}

TEST(BackupEncounter, BackupHandsBackToInitialWithinOneCycleOfASafeGoalPath) {
  // Head-on threat and a blocked goal until t_clear, two cycles after Backup was entered: then the
  // blocker is gone and the threat has left the sensing range, so a goal path is safe. The FSM
  // must be back in Incremental (via Initial) at the first cycle at or after t_clear, while the
  // vehicle is still far from its backup goal (SPOT's code's rule, "within 1 m of the backup
  // goal", would keep it in Backup).
  SpotPlanner planner;
  planner.reset(9);
  const std::vector<MovingCylinder> before = Encounter(Vec2(1, 0));
  const std::vector<MovingCylinder> after = {
      MovingCylinder{Vec2(100, 100), 0.6, Vec2::Zero()}, MovingCylinder{Vec2(-100, 100), 0.4, Vec2::Zero()}};
  PiecewisePolynomial active;
  double t_clear = -1.0;
  bool checked = false;
  const DynamicLimits caps{1.0, 2.0};
  for (double t = 0.0; t < 12.0 && !checked; t += planner.period_s()) {
    const bool cleared = t_clear >= 0.0 && t >= t_clear - 1e-9;
    const PlanRequest req = MakeRequest(t, active, kHover, cleared ? after : before, kBlockedGoal);
    const PlanResult r = planner.plan(req);
    ASSERT_NE(r.status, PlanStatus::kError) << r.message;
    if (r.status == PlanStatus::kNewTrajectory) {
      EXPECT_TRUE(WithinLimits(r.trajectory, caps)) << r.message;
    }
    if (t_clear < 0.0 && r.mode == PlannerMode::kBackup) t_clear = t + 2 * planner.period_s();
    if (cleared) {
      EXPECT_GT((req.measured.p - planner.backup_goal()).norm(), 1.0)
          << "the test needs the vehicle away from its backup goal";
      EXPECT_EQ(r.mode, PlannerMode::kIncremental) << r.message;
      EXPECT_EQ(Count(r.mode_switches, PlannerMode::kInitial), 1) << r.message;
      checked = true;
    }
    Apply(r, &active);
  }
  EXPECT_GE(t_clear, 0.0) << "never entered Backup";
  EXPECT_TRUE(checked);
}

}  // namespace
}  // namespace spot
