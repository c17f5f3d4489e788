// Safety monitor: verdicts against closed-form crossings; the hover check is the monitor's criterion.
#include <gtest/gtest.h>

#include "spot/core/rng.hpp"
#include "spot/spot/safety_monitor.hpp"

namespace spot {
namespace {

// The vehicle flies x = t (from rest at t = 0 to 10 m at t = 10 s, roughly linearly).
PiecewisePolynomial Line() {
  State a, b;
  a.p = Vec3(0, 0, 1.5);
  b.p = Vec3(10, 0, 1.5);
  b.t_s = 10.0;
  return PiecewisePolynomial::QuinticBetween(a, b);
}

// A map with one dynamic point that sits at q0 + v t.
ClearanceMap OnePoint(const Vec3& q0, const Vec3& v) {
  return ClearanceMap({}, {q0}, {v}, 0.0, Vec3(0, 0, 1.5));
}

TEST(SafetyMonitor, PointCrossingTheTrajectorySoonIsUrgent) {
  const PiecewisePolynomial traj = Line();
  // The vehicle is at x(1.5) at t = 1.5; a point crossing y = 0 there at t = 1.5.
  const Vec3 x15 = traj.position(1.5);
  const ClearanceMap map = OnePoint(x15 + Vec3(0, -0.75, 0), Vec3(0, 0.5, 0));
  const SafetyReport r = CheckTrajectory(traj, 0.0, map);
  EXPECT_EQ(r.verdict, SafetyVerdict::kUrgent);
  EXPECT_LT(r.t_violation_s, 1.5 + 1e-9);
  EXPECT_GT(r.t_violation_s, 0.5);
}

TEST(SafetyMonitor, CrossingAfterThreeSecondsIsLaterAndBeyondTheHorizonIsSafe) {
  const PiecewisePolynomial traj = Line();  // T = 10 s: look-ahead 5 s
  const Vec3 x4 = traj.position(4.0);
  const SafetyReport later = CheckTrajectory(traj, 0.0, OnePoint(x4 + Vec3(0, -2, 0),
                                                                 Vec3(0, 0.5, 0)));
  EXPECT_EQ(later.verdict, SafetyVerdict::kLater);
  EXPECT_GE(later.t_violation_s, 3.0);
  const Vec3 x7 = traj.position(7.0);
  const SafetyReport beyond = CheckTrajectory(traj, 0.0, OnePoint(x7 + Vec3(0, -3.5, 0),
                                                                  Vec3(0, 0.5, 0)));
  EXPECT_EQ(beyond.verdict, SafetyVerdict::kSafe);
  // A point that stays 0.6 m off the line never triggers.
  EXPECT_EQ(CheckTrajectory(traj, 0.0, OnePoint(Vec3(0, 0.6, 1.5), Vec3(1.0, 0, 0))).verdict,
            SafetyVerdict::kSafe);
}

TEST(SafetyMonitor, ShortStubTrajectoryStillLooksThreeSecondsAhead) {
  // A 0.2 s stub that ends at rest at (0, 0, 1.5); a point arriving there at t = 2.6 s. With the
  // SPOT's code's max(1 s, 0.5 T) = 1 s look-ahead this is invisible; the monitor must see it.
  State a;
  a.p = Vec3(0, 0, 1.5);
  a.t_s = 0.0;
  State b = a;
  b.t_s = 0.2;
  const PiecewisePolynomial stub = PiecewisePolynomial::QuinticBetween(a, b);
  const ClearanceMap map = OnePoint(Vec3(-2.6, 0, 1.5), Vec3(1.0, 0, 0));
  const SafetyReport r = CheckTrajectory(stub, 0.0, map);
  EXPECT_EQ(r.verdict, SafetyVerdict::kUrgent);
  EXPECT_GT(r.t_violation_s, 1.9);
  EXPECT_LT(r.t_violation_s, 2.7);
  SafetyMonitorOptions old_horizon;  // SPOT's 1 s look-ahead, no hover check
  old_horizon.criterion.min_horizon_s = 1.0;
  old_horizon.criterion.rest_hold_s = 0.0;
  EXPECT_EQ(CheckTrajectory(stub, 0.0, map, old_horizon).verdict, SafetyVerdict::kSafe);
}

TEST(SafetyMonitor, HoverAtTheEndIsCheckedBeyondTheLookAhead) {
  // A 4 s trajectory from rest to rest at (4, 0, 1.5). From t_now = 2 the look-ahead is
  // max(3, 2) = 3 s, to t = 5; the trajectory ends at t = 4 inside it, so the hover at its end is
  // checked until t = 4 + 3 = 7. A point reaching the end at t = 6.5 (within 0.5 m after 5.5) is a
  // later violation; without the hover hold it is not seen.
  State a, b;
  a.p = Vec3(0, 0, 1.5);
  b.p = Vec3(4, 0, 1.5);
  b.t_s = 4.0;
  const PiecewisePolynomial traj = PiecewisePolynomial::QuinticBetween(a, b);
  const ClearanceMap map = OnePoint(b.p + Vec3(0, -3.25, 0), Vec3(0, 0.5, 0));
  const SafetyReport with_hold = CheckTrajectory(traj, 2.0, map);
  EXPECT_EQ(with_hold.verdict, SafetyVerdict::kLater);
  EXPECT_GT(with_hold.t_violation_s, 5.4);
  EXPECT_LT(with_hold.t_violation_s, 6.6);
  SafetyMonitorOptions no_hold;
  no_hold.criterion.rest_hold_s = 0.0;
  EXPECT_EQ(CheckTrajectory(traj, 2.0, map, no_hold).verdict, SafetyVerdict::kSafe);
}

TEST(SafetyMonitor, HoverIsTheMonitorsVerdictOnTheRestAtThatPoint) {
  // One criterion: holding at p is unsafe exactly when the monitor rejects a trajectory that
  // rests at p (random scenes around the point).
  Rng rng(3);
  int unsafe = 0;
  for (int k = 0; k < 200; ++k) {
    std::vector<Vec3> pts, vel;
    for (int i = 0; i < 6; ++i) {
      pts.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3), 1.5);
      vel.emplace_back(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0);
    }
    const ClearanceMap map({}, pts, vel, 0.0, Vec3(0, 0, 1.5));
    const Vec3 p(0, 0, 1.5);
    // At rest at p over [-1, 0]: from t = 0 on it holds p (window max(3, 0.5), 0 + 3 s of rest).
    State before, at;
    before.p = at.p = p;
    before.t_s = -1.0;
    const PiecewisePolynomial hold = PiecewisePolynomial::QuinticBetween(before, at);
    const bool monitor_rejects = CheckTrajectory(hold, 0.0, map).verdict != SafetyVerdict::kSafe;
    EXPECT_EQ(HoverIsUnsafe(p, 0.0, map), monitor_rejects) << k;
    unsafe += monitor_rejects ? 1 : 0;
  }
  // Both outcomes occur (the scenes are not all trivially safe or unsafe).
  EXPECT_GT(unsafe, 10);
  EXPECT_LT(unsafe, 190);
}

}  // namespace
}  // namespace spot
