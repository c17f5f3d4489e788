// The request recordings and their replay: the file format round-trips bit-exact and refuses a
// damaged file; every checked-in recording (a real 30-obstacle paper trial per method) replays
// through a fresh planner of the current build into valid trajectories: finite, starting at the
// request's start time and state, within the method's declared caps.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "request_replay.hpp"
#include "spot/core/dynamic_limits.hpp"

namespace spot::bench_micro {
namespace {

using trace::RecordedCall;
using trace::RequestRecording;

RequestRecording SyntheticRecording() {
  RequestRecording rec;
  rec.scenario = "paper";
  rec.method = "spot";
  rec.obstacles = 3;
  rec.trial = 7;
  rec.trial_seed = 0x123456789abcdefULL;
  rec.planner_seed = 42;
  rec.context.sensor = PlannerContext::Sensor::kDepth;
  rec.context.lidar_horizontal_rays = 90;
  rec.context.bounds = Aabb{Vec3(0, -8, 0.8), Vec3(16, 8, 3)};
  rec.context.has_caps = true;
  rec.context.max_speed_mps = 1.5;
  rec.truncated = true;
  PointCloud cloud;
  cloud.stamp_s = 0.2;
  for (int i = 0; i < 50; ++i)
    cloud.push_back(Vec3(0.1 * i, std::sqrt(2.0) * i, -1.0 / (i + 1)), i % 3 ? Vec3::Zero() : Vec3(0.3, -0.1, 0), i % 5 - 2);
  const PiecewisePolynomial active = PiecewisePolynomial::QuinticBetween(
      State{0.0, Vec3(0, 0, 1.5), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 0.0},
      State{2.0, Vec3(1, 0.5, 1.5), Vec3(0.2, 0, 0), Vec3::Zero(), Vec3::Zero(), 0.0});
  for (int k = 0; k < 4; ++k) {
    RecordedCall call;
    PlanRequest& q = call.request;
    q.t_now_s = 0.1 * k + 1e-17;
    q.measured.p = Vec3(0.01 * k, M_PI, 1.5);
    q.start = active.state(q.t_now_s + 0.05);
    q.latency_s = 0.05;
    q.goal = Vec3(16, 0, 1.5);
    q.cloud = cloud;
    if (k >= 2) q.cloud.points[3].x() += 1e-12;  // a second, distinct cloud
    q.obstacles.push_back(TrackedObstacle{k, Vec3(3, 1, 2.5), Vec3(1, 1, 5), Vec3(0.1 * k, 0, 0)});
    q.bounds = rec.context.bounds;
    if (k > 0) q.active = active;
    call.status = k == 3 ? PlanStatus::kKeepTrajectory : PlanStatus::kNewTrajectory;
    call.mode_after = PlannerMode::kIncremental;
    call.work = 1000 + k;
    call.wall_ms = 1.25 * k;
    rec.calls.push_back(call);
  }
  return rec;
}

void ExpectSameState(const State& a, const State& b) {
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_EQ(a.p, b.p);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.a, b.a);
  EXPECT_EQ(a.j, b.j);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
}

TEST(RequestRecordingTest, RoundTripsBitExact) {
  const RequestRecording rec = SyntheticRecording();
  RequestRecording back;
  std::string error;
  ASSERT_TRUE(trace::DecodeRequestRecording(trace::EncodeRequestRecording(rec), &back, &error)) << error;
  EXPECT_EQ(back.scenario, rec.scenario);
  EXPECT_EQ(back.method, rec.method);
  EXPECT_EQ(back.obstacles, rec.obstacles);
  EXPECT_EQ(back.trial, rec.trial);
  EXPECT_EQ(back.trial_seed, rec.trial_seed);
  EXPECT_EQ(back.planner_seed, rec.planner_seed);
  EXPECT_TRUE(back.truncated);
  EXPECT_EQ(back.context.sensor, PlannerContext::Sensor::kDepth);
  EXPECT_EQ(back.context.lidar_horizontal_rays, 90);
  EXPECT_EQ(back.context.bounds.lo, rec.context.bounds.lo);
  EXPECT_EQ(back.context.max_speed_mps, 1.5);
  EXPECT_TRUE(back.context.has_caps);
  ASSERT_EQ(back.calls.size(), rec.calls.size());
  for (std::size_t k = 0; k < rec.calls.size(); ++k) {
    const PlanRequest& a = rec.calls[k].request;
    const PlanRequest& b = back.calls[k].request;
    EXPECT_EQ(a.t_now_s, b.t_now_s);
    ExpectSameState(a.measured, b.measured);
    ExpectSameState(a.start, b.start);
    EXPECT_EQ(a.latency_s, b.latency_s);
    EXPECT_EQ(a.goal, b.goal);
    EXPECT_EQ(a.cloud.stamp_s, b.cloud.stamp_s);
    EXPECT_EQ(a.cloud.points, b.cloud.points);
    EXPECT_EQ(a.cloud.velocities, b.cloud.velocities);
    EXPECT_EQ(a.cloud.labels, b.cloud.labels);
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    EXPECT_EQ(a.obstacles[0].id, b.obstacles[0].id);
    EXPECT_EQ(a.obstacles[0].velocity, b.obstacles[0].velocity);
    EXPECT_EQ(a.bounds.hi, b.bounds.hi);
    EXPECT_EQ(a.active.breaks(), b.active.breaks());
    ASSERT_EQ(a.active.coeffs().size(), b.active.coeffs().size());
    for (std::size_t p = 0; p < a.active.coeffs().size(); ++p) EXPECT_EQ(a.active.coeffs()[p], b.active.coeffs()[p]);
    EXPECT_EQ(rec.calls[k].status, back.calls[k].status);
    EXPECT_EQ(rec.calls[k].mode_after, back.calls[k].mode_after);
    EXPECT_EQ(rec.calls[k].work, back.calls[k].work);
    EXPECT_EQ(rec.calls[k].wall_ms, back.calls[k].wall_ms);
  }
}

TEST(RequestRecordingTest, RefusesDamagedFiles) {
  const std::string bytes = trace::EncodeRequestRecording(SyntheticRecording());
  RequestRecording back;
  std::string error;
  // Every cut-short file is refused (the deflate stream or the payload ends early).
  for (std::size_t n = 0; n < bytes.size(); n += 7) {
    EXPECT_FALSE(trace::DecodeRequestRecording(bytes.substr(0, n), &back, &error)) << n;
    EXPECT_FALSE(error.empty());
  }
  std::string wrong_magic = bytes;
  wrong_magic[7] = 2;
  EXPECT_FALSE(trace::DecodeRequestRecording(wrong_magic, &back, &error));
  EXPECT_NE(error.find("magic"), std::string::npos);
  // A payload size that does not match what the stream inflates to.
  std::string wrong_size = bytes;
  wrong_size[8] = static_cast<char>(wrong_size[8] + 1);
  EXPECT_FALSE(trace::DecodeRequestRecording(wrong_size, &back, &error));
  EXPECT_FALSE(trace::ReadRequestRecording("/nonexistent/x.spotreq", &back, &error));
}

// The checked-in recordings through the current build's planners.
class ReplayTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ReplayTest, OutputsAreValidTrajectoriesWithinCaps) {
  const std::string method = GetParam();
  RequestRecording rec;
  std::string error;
  ASSERT_TRUE(trace::ReadRequestRecording(ReplayRecordingPath(SPOT_SOURCE_DIR, method), &rec, &error)) << error;
  EXPECT_EQ(rec.method, method);
  EXPECT_EQ(rec.scenario, "paper");
  EXPECT_EQ(rec.obstacles, 30);
  ASSERT_GE(rec.calls.size(), 20u);
  const loop::MethodRegistry methods = loop::BuiltinMethods();
  DynamicLimits caps;
  ASSERT_TRUE(methods.caps(scenario::MethodSpec(method), &caps));
  std::unique_ptr<Planner> planner = FreshPlanner(rec, methods, &error);
  ASSERT_TRUE(planner) << error;
  const std::vector<ReplayedCall> replayed = Replay(rec, planner.get(), true);
  ASSERT_EQ(replayed.size(), rec.calls.size());
  int new_trajectories = 0;
  for (std::size_t k = 0; k < replayed.size(); ++k) {
    const PlanRequest& q = rec.calls[k].request;
    const PlanResult& r = replayed[k].result;
    ASSERT_NE(r.status, PlanStatus::kError) << "call " << k << ": " << r.message;
    if (r.status != PlanStatus::kNewTrajectory) continue;
    ++new_trajectories;
    const PiecewisePolynomial& traj = r.trajectory;
    ASSERT_FALSE(traj.empty()) << "call " << k;
    ASSERT_TRUE(traj.all_finite()) << "call " << k;
    EXPECT_NEAR(traj.t_begin(), q.start.t_s, 1e-9) << "call " << k;
    EXPECT_GT(traj.t_end(), traj.t_begin()) << "call " << k;
    // Continuous with the start state the loop asked for (position, velocity, acceleration).
    EXPECT_LT((traj.position(q.start.t_s) - q.start.p).norm(), 1e-6) << "call " << k;
    EXPECT_LT((traj.velocity(q.start.t_s) - q.start.v).norm(), 1e-6) << "call " << k;
    EXPECT_LT((traj.evaluate(q.start.t_s, 2) - q.start.a).norm(), 1e-6) << "call " << k;
    TrajectoryPeaks peaks;
    EXPECT_TRUE(WithinLimits(traj, caps, kHandOverTolerance, &peaks))
        << "call " << k << ": speed " << peaks.speed_mps << " (cap " << caps.max_speed_mps << "), accel "
        << peaks.accel_mps2 << " (cap " << caps.max_accel_mps2 << ")";
  }
  EXPECT_GT(new_trajectories, 0);
  RecordProperty("new_trajectories", new_trajectories);
}

INSTANTIATE_TEST_SUITE_P(CheckedIn, ReplayTest, ::testing::ValuesIn(ReplayMethods()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param;
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace spot::bench_micro
