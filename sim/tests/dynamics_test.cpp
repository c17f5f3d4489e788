// Vehicle dynamics and controller against closed forms (flightmare style).
#include <gtest/gtest.h>

#include <cmath>

#include "spot/core/piecewise_polynomial.hpp"
#include "spot/sim/controller.hpp"
#include "spot/sim/world.hpp"

namespace spot::sim {
namespace {

WorldModel EmptyWorld() {
  WorldModel m;
  m.world.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  return m;
}

RigidBodyState AtRest(const Vec3& p) {
  RigidBodyState s;
  s.p = p;
  return s;
}

// Physics steps per control step (240 / 48).
constexpr int kStepsPerControl = 5;

TEST(Quadrotor, HoverRpmMatchesReferenceValue) {
  const QuadrotorParams p = MantisParams();
  EXPECT_NEAR(p.hover_rpm(), 14468.0, 1.0);
  EXPECT_NEAR(p.max_rpm(), 32352.0, 2.0);
  EXPECT_NEAR(4.0 * p.kf * p.max_rpm() * p.max_rpm(), 1.323, 1e-3);
}

TEST(Quadrotor, FreeFallWithMotorsOffMatchesClosedFormWithinOneMillimetre) {
  World world(EmptyWorld(), AtRest(Vec3(3, 0, 3.0)));
  const int steps = 120;  // 0.5 s at 240 Hz
  for (int i = 0; i < steps; ++i) world.step({0, 0, 0, 0});
  const double t = world.time_s();
  ASSERT_NEAR(t, 0.5, 1e-12);
  const double expected_z = 3.0 - 0.5 * kGravity_mps2 * t * t;
  EXPECT_NEAR(world.vehicle().p.z(), expected_z, 1e-3);
  EXPECT_NEAR(world.vehicle().v.z(), -kGravity_mps2 * t, 1e-9);
  EXPECT_NEAR(world.vehicle().p.x(), 3.0, 1e-12);
}

TEST(Quadrotor, EqualRotorsAtHoverRpmHoldStill) {
  World world(EmptyWorld(), AtRest(Vec3(3, 0, 1.5)));
  const double w = world.model().vehicle.hover_rpm();
  for (int i = 0; i < 240; ++i) world.step({w, w, w, w});
  EXPECT_LT((world.vehicle().p - Vec3(3, 0, 1.5)).norm(), 1e-9);
  EXPECT_LT(world.vehicle().w_body.norm(), 1e-12);
}

TEST(Quadrotor, DifferentialRotorsProduceTheClosedFormYawAcceleration) {
  QuadrotorParams p = MantisParams();
  RigidBodyState s = AtRest(Vec3(0, 0, 2));
  const double lo = 14000.0, hi = 15000.0;
  const BodyWrench wr = ComputeWrench(p, s, {lo, hi, lo, hi});
  EXPECT_NEAR(wr.torque_body.z(), p.km * 2.0 * (hi * hi - lo * lo), 1e-18);
  EXPECT_NEAR(wr.torque_body.x(), 0.0, 1e-15);
  EXPECT_NEAR(wr.torque_body.y(), 0.0, 1e-15);
  StepQuadrotor(p, {lo, hi, lo, hi}, 1.0 / 240.0, &s);
  EXPECT_NEAR(s.w_body.z(), wr.torque_body.z() / p.inertia_kgm2.z() / 240.0, 1e-9);
}

TEST(Quadrotor, RotorSpeedsAreClampedToTheThrustToWeightLimit) {
  const QuadrotorParams p = MantisParams();
  const Rpm4 r = ClampRpm(p, {1e6, -5.0, NAN, 100.0});
  EXPECT_DOUBLE_EQ(r[0], p.max_rpm());
  EXPECT_DOUBLE_EQ(r[1], 0.0);
  EXPECT_DOUBLE_EQ(r[2], 0.0);
  EXPECT_DOUBLE_EQ(r[3], 100.0);
}

TEST(Controller, HoverFromRestHoldsPositionAttitudeAndHoverRpm) {
  World world(EmptyWorld(), AtRest(Vec3(3, 0, 1.5)));
  DslPidController ctrl(world.model().vehicle);
  TrackingReference ref;
  ref.p = Vec3(3, 0, 1.5);
  Rpm4 rpm{};
  double max_err = 0.0, max_tilt = 0.0;
  const int steps = 2400;  // 10 s
  for (int i = 0; i < steps; ++i) {
    if (i % kStepsPerControl == 0) rpm = ctrl.compute(world.vehicle(), ref, kStepsPerControl * world.dt_s());
    world.step(rpm);
    max_err = std::max(max_err, (world.vehicle().p - ref.p).norm());
    max_tilt = std::max(max_tilt, TiltAngle(world.vehicle().q));
  }
  EXPECT_LT(max_err, 0.02);
  EXPECT_LT(max_tilt, 1.0 * M_PI / 180.0);
  const double hover = world.model().vehicle.hover_rpm();
  for (double w : world.vehicle().rpm) EXPECT_NEAR(w, hover, 0.01 * hover);
}

TEST(Controller, TracksATenMetreMinimumJerkLineAtOneMetrePerSecond) {
  const Vec3 a(1, 0, 1.5), b(11, 0, 1.5);
  State s0, s1;
  s0.p = a;
  s0.t_s = 0.0;
  s1.p = b;
  s1.t_s = 1.875 * 10.0 / 1.0;
  const PiecewisePolynomial traj = PiecewisePolynomial::QuinticBetween(s0, s1);
  ASSERT_NEAR(traj.velocity(0.5 * s1.t_s).norm(), 1.0, 1e-9);
  World world(EmptyWorld(), AtRest(a));
  DslPidController ctrl(world.model().vehicle);
  Rpm4 rpm{};
  double sum_sq = 0.0, max_err = 0.0;
  int n = 0;
  const int steps = static_cast<int>((s1.t_s + 2.0) * 240.0);
  for (int i = 0; i < steps; ++i) {
    if (i % kStepsPerControl == 0) {
      const double t = world.time_s();
      TrackingReference ref{traj.position(t), traj.velocity(t), traj.acceleration(t), 0.0};
      rpm = ctrl.compute(world.vehicle(), ref, kStepsPerControl * world.dt_s());
    }
    world.step(rpm);
    const double e = (world.vehicle().p - traj.position(world.time_s())).norm();
    sum_sq += e * e;
    max_err = std::max(max_err, e);
    ++n;
  }
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_LT(rms, 0.10);
  EXPECT_LT(max_err, 0.25);
  // Tracking is not perfect (the controller is a real one, nothing is teleported).
  EXPECT_GT(max_err, 1e-4);
}

}  // namespace
}  // namespace spot::sim
