// The closed loop: outcomes, metrics, the contact time, error handling, traces and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "test_worlds.hpp"
#include "spot/core/rng.hpp"
#include "spot/loop/closed_loop.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/straight/straight_planner.hpp"

namespace spot::loop {
namespace {

using bench::CollisionWith;
using bench::Outcome;

using test::EmptyPaperWorld;

bench::TrialConfig Config(const scenario::ScenarioSpec* spec, const WorldDef& w, const std::string& method = "straight") {
  bench::TrialConfig c;
  c.scenario = spec;
  c.method.name = method;
  c.world = w;
  c.seed = 42;
  return c;
}

TEST(RunTrial, StraightReachesTheGoalInAnEmptyWorld) {
  const scenario::ScenarioSpec spec;
  const bench::TrialRecord r = bench::RunTrial(Config(&spec, EmptyPaperWorld()));
  ASSERT_EQ(r.outcome, Outcome::kSuccess) << r.message;
  EXPECT_EQ(r.collision_with, CollisionWith::kNone);
  // 15 m of the 16 m line flown (success within 1 m), on a line: path length close to 15 m.
  EXPECT_NEAR(r.path_length_m, 15.0, 0.1);
  // The minimum-jerk profile reaches s = 15/16 of the line at tau ~ 0.81 of T = 30 s.
  EXPECT_GT(r.flight_time_s, 20.0);
  EXPECT_LT(r.flight_time_s, 30.0);
  EXPECT_EQ(r.replans, 0);
  EXPECT_EQ(r.backups, 0);
  EXPECT_GT(r.plan_calls, 50);
  EXPECT_TRUE(std::isinf(r.min_clearance_m));
}

TEST(RunTrial, TimeLimitGivesTimeout) {
  scenario::ScenarioSpec spec;
  spec.time_limit_s = 3.0;
  const bench::TrialRecord r = bench::RunTrial(Config(&spec, EmptyPaperWorld()));
  EXPECT_EQ(r.outcome, Outcome::kTimeout);
  EXPECT_NEAR(r.flight_time_s, 3.0, 1e-9);
}

// Horizontal distance from the obstacle axis to the (tilted) vehicle cylinder, minus the obstacle
// radius: a dense sampling of the cylinder's rims and side lines (its horizontal shadow's boundary).
double ExactTiltedGap(const Vec3& p, const Quat& q, double r, double h, const Vec2& c, double R) {
  const Mat3 Rm = q.toRotationMatrix();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 2000; ++i) {
    const double th = 2 * M_PI * i / 2000;
    for (int k = 0; k <= 10; ++k) {
      const Vec3 b(r * std::cos(th), r * std::sin(th), -0.5 * h + h * k / 10.0);
      const Vec3 w = p + Rm * b;
      best = std::min(best, (w.head<2>() - c).norm() - R);
    }
  }
  return best;
}

TEST(RunTrial, StraightIntoACylinderReportsItWithinOnePhysicsStepOfTheContactTime) {
  const scenario::ScenarioSpec spec;
  WorldDef w = EmptyPaperWorld();
  CylinderDef cyl;
  cyl.center_xy = Vec2(8.0, 0.1);
  cyl.radius_m = 0.45;
  w.cylinders = {cyl};
  struct Pose {
    double t;
    Vec3 p;
    Quat q;
  };
  std::vector<Pose> poses;
  LoopHooks hooks;
  hooks.on_physics_step = [&](const sim::World& world, const PiecewisePolynomial&) {
    poses.push_back({world.time_s(), world.vehicle().p, world.vehicle().q});
  };
  const bench::TrialRecord rec = RunTrialWithHooks(Config(&spec, w), hooks);
  ASSERT_EQ(rec.outcome, Outcome::kCollision) << rec.message;
  EXPECT_EQ(rec.collision_with, CollisionWith::kStatic);
  EXPECT_NE(rec.message.find("obstacle 0"), std::string::npos);
  // Geometric contact: first pose with a non-positive exact gap, then bisection on the segment
  // from the previous pose (positions interpolated linearly, attitude of the later pose).
  const double r = spec.vehicle.collision_radius_m, h = spec.vehicle.collision_height_m;
  std::size_t k = 0;
  for (; k < poses.size(); ++k) {
    const double upright = (poses[k].p.head<2>() - cyl.center_xy).norm() - r - cyl.radius_m;
    if (upright > 0.02) continue;
    if (ExactTiltedGap(poses[k].p, poses[k].q, r, h, cyl.center_xy, cyl.radius_m) <= 0.0) break;
  }
  ASSERT_LT(k, poses.size());
  ASSERT_GT(k, 0u);
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    const Vec3 p = (1 - mid) * poses[k - 1].p + mid * poses[k].p;
    (ExactTiltedGap(p, poses[k].q, r, h, cyl.center_xy, cyl.radius_m) <= 0.0 ? hi : lo) = mid;
  }
  const double t_geo = poses[k - 1].t + hi * (poses[k].t - poses[k - 1].t);
  const double dt = 1.0 / spec.vehicle.physics_hz;
  EXPECT_NEAR(rec.flight_time_s, t_geo, dt + 1e-9) << "geometric contact at " << t_geo;
  // The clearance metric saw the penetration (closed form, upright cylinder).
  EXPECT_LE(rec.min_clearance_m, 0.0);
  EXPECT_GT(rec.min_clearance_m, -0.01);
}

class ThrowingPlanner final : public Planner {
 public:
  std::string_view name() const override { return "thrower"; }
  double period_s() const override { return 0.2; }
  void reset(std::uint64_t) override { calls_ = 0; }
  PlanResult plan(const PlanRequest&) override {
    if (++calls_ == 3) throw std::runtime_error("boom at call 3");
    return PlanResult{};
  }

 private:
  int calls_ = 0;
};

class NanPlanner final : public Planner {
 public:
  std::string_view name() const override { return "nan"; }
  double period_s() const override { return 0.2; }
  void reset(std::uint64_t) override {}
  PlanResult plan(const PlanRequest& req) override {
    PlanResult r;
    r.status = PlanStatus::kNewTrajectory;
    State b = req.start;
    b.p.x() = std::numeric_limits<double>::quiet_NaN();
    b.t_s += 5.0;
    r.trajectory = PiecewisePolynomial::QuinticBetween(req.start, b);
    return r;
  }
};

MethodRegistry TestMethods() {
  MethodRegistry m = BuiltinMethods();
  m.add(PlainMethod("thrower", [] { return std::unique_ptr<Planner>(std::make_unique<ThrowingPlanner>()); }));
  m.add(PlainMethod("nan", [] { return std::unique_ptr<Planner>(std::make_unique<NanPlanner>()); }));
  return m;
}

TEST(RunTrial, ThrowingPlannerIsRecordedAsErrorWithItsMessage) {
  const scenario::ScenarioSpec spec;
  const MethodRegistry methods = TestMethods();
  bench::TrialConfig c = Config(&spec, EmptyPaperWorld(), "thrower");
  c.methods = &methods;
  const bench::TrialRecord r = bench::RunTrial(c);
  EXPECT_EQ(r.outcome, Outcome::kError);
  EXPECT_NE(r.message.find("boom at call 3"), std::string::npos) << r.message;
  EXPECT_EQ(r.plan_calls, 3);
}

TEST(RunTrial, NanTrajectoryIsRecordedAsErrorWithAMessage) {
  const scenario::ScenarioSpec spec;
  const MethodRegistry methods = TestMethods();
  bench::TrialConfig c = Config(&spec, EmptyPaperWorld(), "nan");
  c.methods = &methods;
  const bench::TrialRecord r = bench::RunTrial(c);
  EXPECT_EQ(r.outcome, Outcome::kError);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
  EXPECT_EQ(r.plan_calls, 1);
}

TEST(RunTrial, UnknownMethodIsAnErrorRecordNotACrash) {
  const scenario::ScenarioSpec spec;
  const bench::TrialRecord r = bench::RunTrial(Config(&spec, EmptyPaperWorld(), "nope"));
  EXPECT_EQ(r.outcome, Outcome::kError);
  EXPECT_NE(r.message.find("unknown method"), std::string::npos);
}

TEST(RunTrial, WallClockWatchdogEndsTheTrialAsError) {
  const scenario::ScenarioSpec spec;
  bench::TrialConfig c = Config(&spec, EmptyPaperWorld());
  c.wall_limit_s = 1e-12;  // any real elapsed time exceeds it
  const bench::TrialRecord r = bench::RunTrial(c);
  EXPECT_EQ(r.outcome, Outcome::kError);
  EXPECT_NE(r.message.find("watchdog"), std::string::npos);
}

WorldDef MovingWorld(std::uint64_t seed, int n) {
  WorldDef w = EmptyPaperWorld();
  Rng rng(seed);
  while (static_cast<int>(w.cylinders.size()) < n) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(0, 16), rng.uniform(-8, 8)};
    c.radius_m = rng.uniform(0.2, 0.5);
    const double sp = rng.uniform(0, 0.5), hd = rng.uniform(0, 2 * M_PI);
    c.velocity_xy = sp * Vec2(std::cos(hd), std::sin(hd));
    if ((c.center_xy - w.start.head<2>()).norm() < 2.5 + c.radius_m) continue;
    w.cylinders.push_back(c);
  }
  return w;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// FNV-1a of every trace line except the outcome line (which carries wall-clock fields).
std::uint64_t HashTrace(const std::string& text, int* lines, int* states) {
  std::uint64_t h = 1469598103934665603ull;
  std::istringstream in(text);
  std::string line;
  *lines = 0;
  *states = 0;
  while (std::getline(in, line)) {
    ++*lines;
    if (line.rfind("{\"type\":\"state\"", 0) == 0) ++*states;
    if (line.rfind("{\"type\":\"outcome\"", 0) == 0) continue;
    for (char ch : line) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  }
  return h;
}

TEST(RunTrial, TwoRunsOfOneSeedGiveIdenticalTracesAndRecords) {
  const scenario::ScenarioSpec spec;
  const WorldDef w = MovingWorld(5, 20);
  const std::string p1 = ::testing::TempDir() + "spot_loop_trace_a.jsonl";
  const std::string p2 = ::testing::TempDir() + "spot_loop_trace_b.jsonl";
  bench::TrialConfig c = Config(&spec, w);
  c.trace_path = p1;
  const bench::TrialRecord r1 = bench::RunTrial(c);
  c.trace_path = p2;
  const bench::TrialRecord r2 = bench::RunTrial(c);
  int lines1 = 0, states1 = 0, lines2 = 0, states2 = 0;
  const std::string t1 = ReadFile(p1), t2 = ReadFile(p2);
  EXPECT_EQ(HashTrace(t1, &lines1, &states1), HashTrace(t2, &lines2, &states2));
  EXPECT_GT(states1, 100);
  EXPECT_EQ(lines1, lines2);
  EXPECT_EQ(r1.outcome, r2.outcome);
  EXPECT_EQ(r1.path_length_m, r2.path_length_m);
  EXPECT_EQ(r1.flight_time_s, r2.flight_time_s);
  EXPECT_EQ(r1.min_clearance_m, r2.min_clearance_m);
  EXPECT_EQ(r1.plan_calls, r2.plan_calls);
  // Structure: header first, outcome last, every line one balanced JSON object with a type.
  std::istringstream in(t1);
  std::string line, first, last;
  while (std::getline(in, line)) {
    if (first.empty()) first = line;
    last = line;
    int depth = 0;
    bool in_str = false, esc = false;
    for (char ch : line) {
      if (in_str) {
        if (esc) esc = false;
        else if (ch == '\\') esc = true;
        else if (ch == '"') in_str = false;
        continue;
      }
      if (ch == '"') in_str = true;
      if (ch == '{' || ch == '[') ++depth;
      if (ch == '}' || ch == ']') --depth;
      ASSERT_GE(depth, 0);
    }
    ASSERT_EQ(depth, 0) << line.substr(0, 80);
    ASSERT_EQ(line.rfind("{\"type\":\"", 0), 0u);
    ASSERT_EQ(line.find("nan"), std::string::npos);
  }
  EXPECT_EQ(first.rfind("{\"type\":\"header\"", 0), 0u);
  EXPECT_EQ(last.rfind("{\"type\":\"outcome\"", 0), 0u);
  EXPECT_NE(t1.find("{\"type\":\"plan\""), std::string::npos);
  EXPECT_NE(t1.find("{\"type\":\"tracked\""), std::string::npos);
  EXPECT_NE(t1.find("{\"type\":\"cloud\""), std::string::npos);
  EXPECT_NE(t1.find("\"to\":\"initial\""), std::string::npos);
  std::remove(p1.c_str());
  std::remove(p2.c_str());
}

}  // namespace
}  // namespace spot::loop
