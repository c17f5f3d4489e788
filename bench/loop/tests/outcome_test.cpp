// Failure causes and flight counters through the real loop (issue 23): one scripted world per
// cause, each asserting the cause the loop attributes; a backup that does not move is not counted,
// a flown one is, once per backup flight.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "test_worlds.hpp"
#include "spot/loop/closed_loop.hpp"
#include "spot/loop/failure_cause.hpp"
#include "spot/loop/method_registry.hpp"

namespace spot::loop {
namespace {

using bench::FailureCause;
using bench::Outcome;

// A planner whose every call is a script: f(request, call index) -> result.
class Scripted final : public Planner {
 public:
  using Script = std::function<PlanResult(const PlanRequest&, int)>;
  Scripted(Script f, double period_s) : f_(std::move(f)), period_s_(period_s) {}
  std::string_view name() const override { return "scripted"; }
  double period_s() const override { return period_s_; }
  void reset(std::uint64_t) override { call_ = 0; }
  PlanResult plan(const PlanRequest& req) override { return f_(req, call_++); }

 private:
  Script f_;
  double period_s_;
  int call_ = 0;
};

// Rest at p over [t, t + 1] (the reference holds p from t on).
PiecewisePolynomial Hold(const Vec3& p, double t) {
  State a, b;
  a.p = b.p = p;
  a.t_s = t;
  b.t_s = t + 1.0;
  return PiecewisePolynomial::QuinticBetween(a, b);
}

// Rest to rest from a to b over [t, t + T].
PiecewisePolynomial Line(const Vec3& a, const Vec3& b, double t, double T) {
  State s, e;
  s.p = a;
  s.t_s = t;
  e.p = b;
  e.t_s = t + T;
  return PiecewisePolynomial::QuinticBetween(s, e);
}

PlanResult NewTrajectory(PiecewisePolynomial traj, PlannerMode mode, std::vector<PlannerMode> switches = {}) {
  PlanResult r;
  r.status = PlanStatus::kNewTrajectory;
  r.trajectory = std::move(traj);
  r.mode = mode;
  r.mode_switches = std::move(switches);
  return r;
}

PlanResult Keep(PlannerMode mode) {
  PlanResult r;
  r.status = PlanStatus::kKeepTrajectory;
  r.mode = mode;
  return r;
}

bench::TrialRecord Fly(const scenario::ScenarioSpec& spec, const WorldDef& world, Scripted::Script script,
                       double period_s = 0.2, const std::vector<LoopObserver*>& observers = {}) {
  MethodRegistry m;
  m.add(PlainMethod("scripted", [script, period_s] { return std::unique_ptr<Planner>(new Scripted(script, period_s)); }));
  bench::TrialConfig c;
  c.scenario = &spec;
  c.method.name = "scripted";
  c.world = world;
  c.seed = 7;
  c.methods = &m;
  return observers.empty() ? bench::RunTrial(c) : RunTrialObserved(c, observers);
}

CylinderDef Cylinder(Vec2 c, double r, Vec2 v = Vec2::Zero()) {
  CylinderDef d;
  d.center_xy = c;
  d.radius_m = r;
  d.velocity_xy = v;
  return d;
}

TEST(FailureCause, ReferenceThroughAStaticPillarIsPlanner) {
  scenario::ScenarioSpec spec;
  WorldDef w = test::EmptyPaperWorld();
  w.cylinders.push_back(Cylinder(Vec2(8, 0), 0.4));
  const bench::TrialRecord r = Fly(spec, w, [&](const PlanRequest& q, int k) {
    return k == 0 ? NewTrajectory(Line(q.start.p, w.goal, q.start.t_s, 30.0), PlannerMode::kIncremental, {PlannerMode::kInitial})
                  : Keep(PlannerMode::kIncremental);
  });
  ASSERT_EQ(r.outcome, Outcome::kCollision) << r.message;
  EXPECT_EQ(r.failure_cause, FailureCause::kPlanner) << r.message;
  EXPECT_NE(r.message.find("cause planner"), std::string::npos) << r.message;
  // The body followed the slow line closely: the tracking errors are small and measured.
  EXPECT_GT(r.max_tracking_error_m, 0.0);
  EXPECT_LT(r.max_tracking_error_m, 0.1);
  EXPECT_LE(r.rms_tracking_error_m, r.max_tracking_error_m);
}

TEST(FailureCause, ClearReferenceButASluggishBodyIsTracking) {
  // The reference rushes toward a pillar and, at x = 5.5, stops dead 0.4 m before its surface
  // (clear by 0.1 m beyond the vehicle radius); a vehicle with little thrust margin cannot stop in
  // time and touches the pillar.
  scenario::ScenarioSpec spec;
  spec.vehicle.thrust_to_weight = 1.3;
  WorldDef w = test::EmptyPaperWorld();
  w.cylinders.push_back(Cylinder(Vec2(8, 0), 0.4));
  const Vec3 stop(8.0 - 0.4 - 0.4, 0, 1.5);
  bool stopped = false;
  const bench::TrialRecord r = Fly(spec, w, [&](const PlanRequest& q, int k) {
    if (k == 0) return NewTrajectory(Line(q.start.p, Vec3(14, 0, 1.5), q.start.t_s, 6.0), PlannerMode::kIncremental);
    if (!stopped && q.measured.p.x() > 5.5) {
      stopped = true;
      return NewTrajectory(Hold(stop, q.t_now_s), PlannerMode::kIncremental);
    }
    return Keep(PlannerMode::kIncremental);
  });
  ASSERT_TRUE(stopped);
  ASSERT_EQ(r.outcome, Outcome::kCollision) << r.message;
  EXPECT_EQ(r.failure_cause, FailureCause::kTracking) << r.message;
  // The body overshot the reference by more than the 0.1 m of clearance it had.
  EXPECT_GT(r.max_tracking_error_m, 0.1);
}

TEST(FailureCause, ObstacleReflectedAtTheWallIntoAReferenceClearOfItsPredictionIsPrediction) {
  // One plan at t = 0 (period 100 s): hover at P. The obstacle heads diagonally for the wall
  // y = 8, reflects there and comes back onto P; its straight-line prediction (as tracked at
  // t = 0) would have passed 0.9 m from P.
  scenario::ScenarioSpec spec;
  WorldDef w = test::EmptyPaperWorld();
  w.start = Vec3(8.5, 7.3, 1.5);
  w.cylinders.push_back(Cylinder(Vec2(6, 6), 0.4, Vec2(0.5, 0.5)));
  const bench::TrialRecord r = Fly(
      spec, w, [&](const PlanRequest& q, int) { return NewTrajectory(Hold(w.start, q.start.t_s), PlannerMode::kIncremental); },
      100.0);
  ASSERT_EQ(r.outcome, Outcome::kCollision) << r.message;
  EXPECT_GT(r.flight_time_s, 4.0);  // after the reflection at t = 4 s
  EXPECT_EQ(r.failure_cause, FailureCause::kPrediction) << r.message;
}

// The tracked box is the last scan's, not the plan's: moved on from its scan time it is the true
// obstacle (ground-truth tracker), so a reference 6 mm inside the true cylinder is the planner's
// fault. Moved on from the plan time (0.07 s later) it would trail by 3.5 cm and call the same
// reference clear of the prediction.
TEST(FailureCause, TheTrackedMotionRunsFromTheScanItWasMeasuredAt) {
  WorldDef w = test::EmptyPaperWorld();
  w.cylinders.push_back(Cylinder(Vec2(4, 0), 0.4, Vec2(0.5, 0)));
  const CylinderDef& cyl = w.cylinders.front();
  const double t_scan = 8.80, t_plan = 8.87, t_hit = 8.9125, vehicle_r = 0.3;
  TrackedObstacle box;
  box.id = 0;
  const Vec2 c_scan = CylinderCenterAt(cyl, w.arena, t_scan);
  box.center = Vec3(c_scan.x(), c_scan.y(), 2.5);
  box.size = Vec3(1.3, 1.3, 5.0);
  box.velocity = Vec3(0.5, 0.0, 0.0);
  const TrackedObstacles boxes{box};
  const PointCloud cloud;
  CollisionEvidence e;
  e.obstacle = 0;
  e.t_s = t_hit;
  e.have_reference = true;
  const Vec2 c_hit = CylinderCenterAt(cyl, w.arena, t_hit);
  e.reference_p = Vec3(c_hit.x() + 0.4 + vehicle_r - 0.006, c_hit.y(), 1.5);
  e.world = &w;
  e.vehicle_radius_m = vehicle_r;
  e.t_plan_s = t_plan;
  e.t_scan_s = t_scan;
  e.boxes = &boxes;
  e.cloud = &cloud;
  const Attribution a = AttributeCollision(e);
  EXPECT_EQ(a.cause, FailureCause::kPlanner) << a.evidence;
  // The same box stamped at the plan (as if measured then) trails the truth: prediction.
  e.t_scan_s = t_plan;
  const Attribution stale = AttributeCollision(e);
  EXPECT_EQ(stale.cause, FailureCause::kPrediction) << stale.evidence;
  EXPECT_NE(stale.evidence.find("scan of t=8.87"), std::string::npos) << stale.evidence;
}

TEST(FailureCause, ObstacleTheTrackerNeverReportedIsPerception) {
  // The same hover with an obstacle coming straight at it, which the tracker never reports (every
  // report drops it, as if it stayed hidden until impact): the reference was not clear of it, but
  // the planner was never told.
  scenario::ScenarioSpec spec;
  spec.tracker.dropout_probability = 1.0;
  WorldDef w = test::EmptyPaperWorld();
  w.start = Vec3(8, 0, 1.5);
  w.cylinders.push_back(Cylinder(Vec2(5, 0), 0.4, Vec2(0.5, 0)));
  const bench::TrialRecord r = Fly(
      spec, w, [&](const PlanRequest& q, int) { return NewTrajectory(Hold(w.start, q.start.t_s), PlannerMode::kIncremental); },
      100.0);
  ASSERT_EQ(r.outcome, Outcome::kCollision) << r.message;
  EXPECT_EQ(r.failure_cause, FailureCause::kPerception) << r.message;
  // Tracked, the same collision is the planner's (its prediction was exact).
  spec.tracker.dropout_probability = 0.0;
  const bench::TrialRecord tracked = Fly(
      spec, w, [&](const PlanRequest& q, int) { return NewTrajectory(Hold(w.start, q.start.t_s), PlannerMode::kIncremental); },
      100.0);
  ASSERT_EQ(tracked.outcome, Outcome::kCollision) << tracked.message;
  EXPECT_EQ(tracked.failure_cause, FailureCause::kPlanner) << tracked.message;
}

// Every mode entry is reported, also one a planner makes without listing it in mode_switches
// (the `straight` method: Initial, then Incremental from its second call on).
TEST(ModeRecord, AnUnlistedModeChangeIsStillReported) {
  struct Modes final : LoopObserver {
    std::vector<std::pair<PlannerMode, PlannerMode>> seen;
    void on_mode(double, PlannerMode from, PlannerMode to) override { seen.emplace_back(from, to); }
  } modes;
  scenario::ScenarioSpec spec;
  spec.time_limit_s = 1.0;
  WorldDef w = test::EmptyPaperWorld();
  w.start = Vec3(8, 0, 1.5);
  Fly(
      spec, w,
      [&w](const PlanRequest& q, int call) {
        return call == 0 ? NewTrajectory(Hold(w.start, q.start.t_s), PlannerMode::kInitial, {PlannerMode::kInitial})
                         : Keep(PlannerMode::kIncremental);  // no switch listed
      },
      0.2, {&modes});
  ASSERT_EQ(modes.seen.size(), 2u);
  EXPECT_EQ(modes.seen[0].second, PlannerMode::kInitial);
  EXPECT_EQ(modes.seen[1].first, PlannerMode::kInitial);
  EXPECT_EQ(modes.seen[1].second, PlannerMode::kIncremental);
}

TEST(FailureCause, GoalWalledInIsDeadlockForSpot) {
  // Eight pillars in a ring of 1.3 m around the goal leave gaps of 0.12 m: SPOT finds no path,
  // holds (the goal region is occupied) and times out.
  scenario::ScenarioSpec spec;
  spec.time_limit_s = 15.0;
  WorldDef w = test::EmptyPaperWorld();
  w.goal = Vec3(10, 0, 1.5);
  for (int k = 0; k < 8; ++k) {
    const double a = k * 3.14159265358979323846 / 4.0;
    w.cylinders.push_back(Cylinder(Vec2(10 + 1.3 * std::cos(a), 1.3 * std::sin(a)), 0.45));
  }
  bench::TrialConfig c;
  c.scenario = &spec;
  c.method.name = "spot";
  c.world = w;
  c.seed = 7;
  const bench::TrialRecord r = bench::RunTrial(c);
  ASSERT_EQ(r.outcome, Outcome::kTimeout) << r.message;
  EXPECT_EQ(r.failure_cause, FailureCause::kDeadlock);
}

TEST(FlightCounters, ABackupThatDoesNotMoveIsNotCountedAFlownOneIsOncePerFlight) {
  scenario::ScenarioSpec spec;
  spec.time_limit_s = 12.0;
  const WorldDef w = test::EmptyPaperWorld();
  // Calls: 0 plan; 5 a backup that holds in place (no flight); 10, 11 two backups that move (one
  // flight: Backup -> Backup replans continue it); 20 back to the goal (an Initial plan: 1 replan);
  // 30 a backup entered and left within the call (its trajectory is the Initial plan's).
  const bench::TrialRecord r = Fly(spec, w, [&](const PlanRequest& q, int k) {
    const Vec3 p = q.start.p;
    switch (k) {
      case 0: return NewTrajectory(Line(p, p + Vec3(2, 0, 0), q.start.t_s, 8.0), PlannerMode::kIncremental, {PlannerMode::kInitial, PlannerMode::kIncremental});
      case 5: return NewTrajectory(Hold(p, q.start.t_s), PlannerMode::kBackup, {PlannerMode::kBackup});
      case 10: return NewTrajectory(Line(p, p + Vec3(0, 1, 0), q.start.t_s, 3.0), PlannerMode::kBackup, {PlannerMode::kBackup});
      case 11: return NewTrajectory(Line(p, p + Vec3(0, 1.5, 0), q.start.t_s, 3.0), PlannerMode::kBackup, {PlannerMode::kBackup});
      case 20: return NewTrajectory(Line(p, p + Vec3(2, 0, 0), q.start.t_s, 4.0), PlannerMode::kIncremental, {PlannerMode::kInitial, PlannerMode::kIncremental});
      case 30:
        return NewTrajectory(Line(p, p + Vec3(2, 0, 0), q.start.t_s, 4.0), PlannerMode::kIncremental,
                             {PlannerMode::kBackup, PlannerMode::kInitial, PlannerMode::kIncremental});
      default: return Keep(k < 5 ? PlannerMode::kIncremental : k < 10 ? PlannerMode::kBackup : k < 20 ? PlannerMode::kBackup : PlannerMode::kIncremental);
    }
  });
  ASSERT_EQ(r.outcome, Outcome::kTimeout) << r.message;
  EXPECT_EQ(r.backups, 1);
  // Initial plans flown: calls 0, 20 and 30; replans = 2 (the first is the plan).
  EXPECT_EQ(r.replans, 2);
}

TEST(FlightCounters, HoverBrakeIsNotABackupAndTwoSeparateBackupFlightsCountTwice) {
  scenario::ScenarioSpec spec;
  spec.time_limit_s = 10.0;
  const WorldDef w = test::EmptyPaperWorld();
  const bench::TrialRecord r = Fly(spec, w, [&](const PlanRequest& q, int k) {
    const Vec3 p = q.start.p;
    if (k == 0) return NewTrajectory(Line(p, p + Vec3(1, 0, 0), q.start.t_s, 4.0), PlannerMode::kIncremental, {PlannerMode::kInitial, PlannerMode::kIncremental});
    if (k == 5 || k == 25) return NewTrajectory(Line(p, p + Vec3(0, 1, 0), q.start.t_s, 2.0), PlannerMode::kBackup, {PlannerMode::kBackup});
    if (k == 15) return NewTrajectory(Hold(p, q.start.t_s), PlannerMode::kHover, {PlannerMode::kHover});
    return Keep(k < 5 ? PlannerMode::kIncremental : k < 15 ? PlannerMode::kBackup : k < 25 ? PlannerMode::kHover : PlannerMode::kBackup);
  });
  EXPECT_EQ(r.backups, 2) << r.message;
  EXPECT_EQ(r.replans, 0);
}

}  // namespace
}  // namespace spot::loop
