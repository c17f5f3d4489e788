// Scripted encounters in the real closed loop (bench RunTrial: simulated quadrotor, PID, lidar,
// tracker). The vehicle starts hovering at (8, 0, 1.5); its goal lies inside a static cylinder
// (5.8 m ahead-right), so no path exists and it waits. A cylinder at 1 m/s comes on a collision
// course from ahead (+x), the side (+y) or behind (-x), starting 4.5 m away. Oracles: spot-nobackup, hovering, is hit;
// spot moves at least 1 m within 2 s of the threat coming within 3.5 m (where the hover check
// triggers Backup) and is never hit. Every trajectory handed over (each one the loop tracks) is
// within 1.05 x SPOT's caps (1 m/s, 2 m/s^2), sampled every 10 ms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "spot/core/dynamic_limits.hpp"
#include "spot/loop/closed_loop.hpp"

namespace spot::loop {
namespace {

using bench::Outcome;

constexpr double kThreatSpeed = 1.0;
constexpr double kThreatStart = 4.5;

WorldDef EncounterWorld(const Vec2& from) {
  WorldDef w;
  w.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  w.start = Vec3(8, 0, 1.5);
  // The goal inside a static cylinder 5.8 m away ahead-right (-60 deg), off every threat's line
  // so that the threat never hides it from the lidar (a hidden blocker would be free space).
  const Vec2 g = w.start.head<2>() + 5.8 * Vec2(std::cos(-M_PI / 3), std::sin(-M_PI / 3));
  w.goal = Vec3(g.x(), g.y(), 1.5);
  CylinderDef blocker;
  blocker.center_xy = g;
  blocker.radius_m = 0.6;
  w.cylinders.push_back(blocker);
  CylinderDef threat;
  threat.center_xy = w.start.head<2>() + kThreatStart * from;
  threat.radius_m = 0.4;
  threat.velocity_xy = -kThreatSpeed * from;
  w.cylinders.push_back(threat);
  return w;
}

struct Flown {
  bench::TrialRecord record;
  double moved_m = 0.0;       // largest distance from the start by the deadline
  double deadline_s = 0.0;    // 2 s after the threat came within 3.5 m
  int trajectories = 0;
  int above_caps = 0;
  std::string worst;
};

Flown Fly(const std::string& method, const Vec2& from, const scenario::ScenarioSpec& spec) {
  bench::TrialConfig c;
  c.scenario = &spec;
  c.method.name = method;
  c.world = EncounterWorld(from);
  c.seed = 7;
  Flown f;
  // The threat's centre comes within 3.5 m of the start after (4.5 - 3.5) / 1 s.
  f.deadline_s = (kThreatStart - 3.5) / kThreatSpeed + 2.0;
  const DynamicLimits caps{1.0, 2.0};
  double last_begin = std::numeric_limits<double>::quiet_NaN();
  LoopHooks hooks;
  hooks.on_physics_step = [&](const sim::World& world, const PiecewisePolynomial& active) {
    if (world.time_s() <= f.deadline_s)
      f.moved_m = std::max(f.moved_m, (world.vehicle().p - c.world.start).norm());
    if (!active.empty() && active.t_begin() != last_begin) {
      last_begin = active.t_begin();
      ++f.trajectories;
      TrajectoryPeaks peaks;
      if (!WithinLimits(active, caps, kHandOverTolerance, &peaks)) {
        ++f.above_caps;
        f.worst = std::to_string(peaks.speed_mps) + " m/s, " + std::to_string(peaks.accel_mps2) +
                  " m/s^2 at t=" + std::to_string(world.time_s());
      }
    }
  };
  f.record = RunTrialWithHooks(c, hooks);
  return f;
}

void Check(const Vec2& from, const char* name) {
  scenario::ScenarioSpec spec;  // the paper scenario's vehicle, sensors and rates
  spec.time_limit_s = 9.0;      // the threat has passed by then; the goal is unreachable anyway
  const Flown with = Fly("spot", from, spec);
  EXPECT_NE(with.record.outcome, Outcome::kCollision) << name << ": " << with.record.message;
  EXPECT_GE(with.record.backups, 1) << name;
  EXPECT_GE(with.moved_m, 1.0) << name;
  EXPECT_EQ(with.above_caps, 0) << name << ": " << with.worst;
  EXPECT_GT(with.trajectories, 0);
  const Flown without = Fly("spot-nobackup", from, spec);
  EXPECT_EQ(without.record.outcome, Outcome::kCollision)
      << name << ": the oracle case must collide: " << without.record.message;
  EXPECT_EQ(without.record.backups, 0);
  EXPECT_EQ(without.above_caps, 0) << name << ": " << without.worst;
}

TEST(BackupEncounterLoop, HeadOn) { Check(Vec2(1, 0), "head-on"); }
TEST(BackupEncounterLoop, FromTheSide) { Check(Vec2(0, 1), "side"); }
TEST(BackupEncounterLoop, FromBehind) { Check(Vec2(-1, 0), "behind"); }

}  // namespace
}  // namespace spot::loop
