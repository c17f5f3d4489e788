// The comparison's rules, enforced by the loop for every method: the arena is the planners' bounds
// and leaving it is out_of_bounds; no method hands over a trajectory above 1.05x its declared caps;
// the flown maxima are measured; SUPER with the depth camera does not fly into the ground.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "test_worlds.hpp"
#include "spot/core/dynamic_limits.hpp"
#include "spot/loop/closed_loop.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"
#include "spot/sim/controller.hpp"

namespace spot::loop {
namespace {

using bench::CollisionWith;
using bench::Outcome;

using test::EmptyPaperWorld;

scenario::MethodSpec Named(const std::string& name) {
  scenario::MethodSpec m;
  m.name = name;
  return m;
}

// Flies one quintic from the start to a fixed point (which may lie outside the arena), at rest.
class ScriptedPlanner final : public Planner {
 public:
  explicit ScriptedPlanner(Vec3 target) : target_(target) {}
  std::string_view name() const override { return "scripted"; }
  double period_s() const override { return 0.2; }
  void reset(std::uint64_t) override { planned_ = false; }
  PlanResult plan(const PlanRequest& req) override {
    PlanResult r;
    r.mode = PlannerMode::kIncremental;
    if (planned_) {
      r.status = PlanStatus::kKeepTrajectory;
      return r;
    }
    planned_ = true;
    State a = req.start;
    a.v.setZero();
    a.a.setZero();
    State b;
    b.p = target_;
    b.t_s = a.t_s + 1.875 * (b.p - a.p).norm() / 1.0;
    r.trajectory = PiecewisePolynomial::QuinticBetween(a, b);
    r.status = PlanStatus::kNewTrajectory;
    return r;
  }

 private:
  Vec3 target_;
  bool planned_ = false;
};

// Forwards to a real planner and records every request's bounds and every handed-over trajectory.
struct Recorded {
  std::vector<Aabb> bounds;
  std::vector<PiecewisePolynomial> handed_over;
};
class RecordingPlanner final : public Planner {
 public:
  RecordingPlanner(std::unique_ptr<Planner> inner, Recorded* out) : inner_(std::move(inner)), out_(out) {}
  std::string_view name() const override { return inner_->name(); }
  double period_s() const override { return inner_->period_s(); }
  void set_context(const PlannerContext& context) override { inner_->set_context(context); }
  void reset(std::uint64_t seed) override { inner_->reset(seed); }
  PlanResult plan(const PlanRequest& req) override {
    out_->bounds.push_back(req.bounds);
    PlanResult r = inner_->plan(req);
    if (r.status == PlanStatus::kNewTrajectory) out_->handed_over.push_back(r.trajectory);
    return r;
  }

 private:
  std::unique_ptr<Planner> inner_;
  Recorded* out_;
};

// The builtin registry with every method wrapped by a RecordingPlanner writing to *rec.
MethodRegistry RecordingRegistry(Recorded* rec) {
  MethodRegistry wrapped;
  const MethodRegistry builtin = BuiltinMethods();
  for (const std::string& name : builtin.names()) {
    MethodDescriptor e = *builtin.find(name);
    auto inner = e.factory;
    e.factory = [inner, rec](const OptionValues& v) -> std::unique_ptr<Planner> {
      return std::make_unique<RecordingPlanner>(inner(v), rec);
    };
    wrapped.add(std::move(e));
  }
  return wrapped;
}

bench::TrialConfig Config(const scenario::ScenarioSpec* spec, const WorldDef& w, const std::string& method,
                          const MethodRegistry* methods) {
  bench::TrialConfig c;
  c.scenario = spec;
  c.method.name = method;
  c.world = w;
  c.seed = 42;
  c.methods = methods;
  return c;
}

TEST(Rules, ScriptedFlightOutOfTheArenaEndsOutOfBounds) {
  scenario::ScenarioSpec spec;
  MethodRegistry m;
  m.add(PlainMethod("scripted", [] {
    return std::unique_ptr<Planner>(new ScriptedPlanner(Vec3(0, -10, 1.5)));  // 2 m beyond y = -8
  }));
  const bench::TrialRecord r = bench::RunTrial(Config(&spec, EmptyPaperWorld(), "scripted", &m));
  ASSERT_EQ(r.outcome, Outcome::kOutOfBounds) << r.message;
  EXPECT_EQ(r.collision_with, CollisionWith::kNone);
  EXPECT_STREQ(bench::to_string(r.outcome), "out_of_bounds");
  // It ended when the vehicle passed y = -8 - radius: the path flown is a little over 8.3 m.
  EXPECT_GT(r.path_length_m, 8.0 + spec.vehicle.collision_radius_m - 0.05);
  EXPECT_LT(r.path_length_m, 8.0 + spec.vehicle.collision_radius_m + 0.2);
  // The same flight to a point inside the arena's radius band is not out of bounds.
  MethodRegistry inside;
  inside.add(PlainMethod("scripted", [] { return std::unique_ptr<Planner>(new ScriptedPlanner(Vec3(0, -8.2, 1.5))); }));
  spec.time_limit_s = 25.0;
  const bench::TrialRecord in = bench::RunTrial(Config(&spec, EmptyPaperWorld(), "scripted", &inside));
  EXPECT_EQ(in.outcome, Outcome::kTimeout) << in.message;
}

TEST(Rules, FlownMaximaAreTheBodysPeaksAndMatchTheStraightLine) {
  // Straight at 1 m/s over 16 m: reference peaks 1 m/s and 5.7735 d / T^2 = 0.103 m/s^2.
  const scenario::ScenarioSpec spec;
  std::vector<Vec3> vs = {Vec3::Zero()};
  LoopHooks hooks;
  hooks.on_physics_step = [&](const sim::World& w, const PiecewisePolynomial&) { vs.push_back(w.vehicle().v); };
  const bench::TrialRecord r = RunTrialWithHooks(Config(&spec, EmptyPaperWorld(), "straight", nullptr), hooks);
  ASSERT_EQ(r.outcome, Outcome::kSuccess) << r.message;
  // Independent oracle from the hook's 240 Hz velocities: max |v| and max |v(t) - v(t - 0.1 s)| / 0.1 s.
  const int window = 24;
  double vmax = 0.0, amax = 0.0;
  for (std::size_t i = 1; i < vs.size(); ++i) {
    vmax = std::max(vmax, vs[i].norm());
    if (i >= static_cast<std::size_t>(window)) amax = std::max(amax, (vs[i] - vs[i - window]).norm() / 0.1);
  }
  EXPECT_NEAR(r.max_speed_mps, vmax, 1e-9);
  EXPECT_NEAR(r.max_accel_mps2, amax, 1e-9);
  EXPECT_NEAR(r.max_speed_mps, 1.0, 0.05);
  const double T = 1.875 * 16.0;
  const double a_ref = 10.0 / std::sqrt(3.0) * 16.0 / (T * T);
  // At least the reference's peak; above it only by the tracking controller's ripple (~2 cm/s).
  EXPECT_GT(r.max_accel_mps2, 0.9 * a_ref);
  EXPECT_LT(r.max_accel_mps2, a_ref + 0.5);
  EXPECT_EQ(r.limit_violations, 0);
}

TEST(Rules, EveryMethodDeclaresCapsAndIsGivenTheArenaAsBounds) {
  scenario::ScenarioSpec spec;
  spec.time_limit_s = 1.0;
  ASSERT_EQ(spec.planning.xy_margin_m, 0.0);
  const MethodRegistry builtin = BuiltinMethods();
  for (const std::string& name : builtin.names()) {
    DynamicLimits caps;
    EXPECT_TRUE(builtin.caps(Named(name), &caps)) << name;
    EXPECT_GT(caps.max_speed_mps, 0.0) << name;
    EXPECT_GT(caps.max_accel_mps2, 0.0) << name;
    Recorded rec;
    const MethodRegistry wrapped = RecordingRegistry(&rec);
    const bench::TrialRecord r = bench::RunTrial(Config(&spec, EmptyPaperWorld(), name, &wrapped));
    EXPECT_NE(r.outcome, Outcome::kError) << name << ": " << r.message;
    ASSERT_FALSE(rec.bounds.empty()) << name;
    for (const Aabb& b : rec.bounds) {
      EXPECT_DOUBLE_EQ(b.lo.x(), spec.arena.lo.x()) << name;
      EXPECT_DOUBLE_EQ(b.lo.y(), spec.arena.lo.y()) << name;
      EXPECT_DOUBLE_EQ(b.hi.x(), spec.arena.hi.x()) << name;
      EXPECT_DOUBLE_EQ(b.hi.y(), spec.arena.hi.y()) << name;
      EXPECT_DOUBLE_EQ(b.lo.z(), spec.planning.z_min_m) << name;
      EXPECT_DOUBLE_EQ(b.hi.z(), spec.planning.z_max_m) << name;
    }
  }
  // The declared caps of the comparison.
  DynamicLimits c;
  ASSERT_TRUE(builtin.caps(Named("spot"), &c));
  EXPECT_EQ(c.max_speed_mps, 1.0);
  EXPECT_EQ(c.max_accel_mps2, 2.0);
  ASSERT_TRUE(builtin.caps(Named("super-5"), &c));
  EXPECT_EQ(c.max_speed_mps, 5.0);
  EXPECT_EQ(c.max_accel_mps2, 5.0);
  ASSERT_TRUE(builtin.caps(Named("super-1"), &c));
  EXPECT_EQ(c.max_speed_mps, 1.0);
  // An option changes the declared cap with the planner.
  scenario::MethodSpec fast{"sogm", {}, {}};
  fast.options["max_speed_mps"] = scenario::OptionValue{2.0, {}};
  ASSERT_TRUE(builtin.caps(fast, &c));
  EXPECT_EQ(c.max_speed_mps, 2.0);
}

// Five fixed paper worlds at 30 obstacles, every registered method, the first seconds of flight
// (take-off from rest and the first encounters, where optimisers overshoot): every handed-over
// trajectory, sampled every 10 ms, stays within 1.05x the method's caps.
TEST(Rules, NoMethodHandsOverATrajectoryAboveItsCaps) {
  const scenario::LoadResult lr = scenario::LoadScenarioFile(std::string(SPOT_SOURCE_DIR) + "/scenarios/paper.yaml");
  ASSERT_TRUE(lr.ok());
  scenario::ScenarioSpec spec = lr.spec;
  spec.time_limit_s = 4.0;
  const MethodRegistry builtin = BuiltinMethods();
  for (const std::string& name : builtin.names()) {
    DynamicLimits caps;
    ASSERT_TRUE(builtin.caps(Named(name), &caps));
    for (int t = 0; t < 5; ++t) {
      const std::uint64_t seed = scenario::TrialSeed(1, spec.name, 30, t);
      Recorded rec;
      const MethodRegistry wrapped = RecordingRegistry(&rec);
      bench::TrialConfig c = Config(&spec, scenario::GenerateWorld(spec, 30, seed), name, &wrapped);
      c.seed = seed;
      const bench::TrialRecord r = bench::RunTrial(c);
      EXPECT_NE(r.outcome, Outcome::kError) << name << " world " << t << ": " << r.message;
      int above = 0;
      for (const PiecewisePolynomial& traj : rec.handed_over) {
        TrajectoryPeaks peaks;
        if (!WithinLimits(traj, caps, kHandOverTolerance, &peaks)) {
          ++above;
          ADD_FAILURE() << name << " world " << t << ": trajectory from t = " << traj.t_begin() << " peaks "
                        << peaks.speed_mps << " m/s at " << peaks.t_speed_s << ", " << peaks.accel_mps2
                        << " m/s^2 at " << peaks.t_accel_s << " (caps " << caps.max_speed_mps << ", "
                        << caps.max_accel_mps2 << ")";
          break;
        }
      }
      // The loop's own count agrees with the independent check.
      EXPECT_EQ(r.limit_violations > 0, above > 0) << name << " world " << t;
    }
  }
}

}  // namespace
}  // namespace spot::loop

namespace spot::loop {
namespace {

// super-5 and super-1 over five fixed pedestrians.yaml worlds (their first seconds: take-off,
// the first replans with the camera's narrow view): no ground contact, no dive below the
// planning floor.
TEST(Rules, SuperWithTheDepthCameraNeverHitsTheGround) {
  const scenario::LoadResult lr =
      scenario::LoadScenarioFile(std::string(SPOT_SOURCE_DIR) + "/scenarios/pedestrians.yaml");
  ASSERT_TRUE(lr.ok());
  scenario::ScenarioSpec spec = lr.spec;
  // The configuration the ground hits were traced in (planners' bounds 2 m beyond the arena, as
  // main had them): without the heading rate limit super-5 hit the ground in world 0 at 3.6 s,
  // after spinning on heading steps of up to 180 deg.
  spec.planning.xy_margin_m = 2.0;
  spec.time_limit_s = 4.5;
  for (const char* method : {"super-5", "super-1"}) {
    for (int t = 0; t < 5; ++t) {
      const std::uint64_t seed = scenario::TrialSeed(5, spec.name, 5, t);
      bench::TrialConfig c = Config(&spec, scenario::GenerateWorld(spec, 5, seed), method, nullptr);
      c.seed = seed;
      double min_z = 1e9;
      LoopHooks hooks;
      hooks.on_physics_step = [&](const sim::World& w, const PiecewisePolynomial&) {
        min_z = std::min(min_z, w.vehicle().p.z());
      };
      const bench::TrialRecord r = RunTrialWithHooks(c, hooks);
      EXPECT_NE(r.collision_with, CollisionWith::kGround) << method << " world " << t << ": " << r.message;
      EXPECT_NE(r.outcome, Outcome::kError) << method << " world " << t << ": " << r.message;
      EXPECT_GT(min_z, spec.planning.z_min_m - 0.3) << method << " world " << t;
    }
  }
}

}  // namespace
}  // namespace spot::loop
