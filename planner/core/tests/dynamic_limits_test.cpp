#include "spot/core/dynamic_limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace spot {
namespace {

// p(t) = 0.5 a t^2 along x over [0, T]: peak speed a T at the end, constant acceleration a.
PiecewisePolynomial ConstantAccel(double a, double T) {
  PiecewisePolynomial::Coeffs c = PiecewisePolynomial::Coeffs::Zero(3, 3);
  c(0, 2) = 0.5 * a;
  return PiecewisePolynomial({0.0, T}, {c});
}

TEST(DynamicLimits, PeaksMatchClosedForm) {
  const TrajectoryPeaks pk = SampledPeaks(ConstantAccel(2.0, 0.5));
  EXPECT_NEAR(pk.speed_mps, 1.0, 1e-12);
  EXPECT_NEAR(pk.t_speed_s, 0.5, 1e-12);
  EXPECT_NEAR(pk.accel_mps2, 2.0, 1e-12);
}

TEST(DynamicLimits, InteriorPeakOfAQuinticIsFoundWithinSamplingError) {
  // Rest-to-rest minimum-jerk move of d over T: peak speed 1.875 d / T at T/2.
  State a, b;
  a.p = Vec3(0, 0, 1);
  a.t_s = 0.0;
  b.p = Vec3(3, 0, 1);
  b.t_s = 3.7;
  const PiecewisePolynomial q = PiecewisePolynomial::QuinticBetween(a, b);
  const TrajectoryPeaks pk = SampledPeaks(q);
  EXPECT_NEAR(pk.speed_mps, 1.875 * 3.0 / 3.7, 1e-4);
  EXPECT_NEAR(pk.t_speed_s, 3.7 / 2, 0.011);
}

TEST(DynamicLimits, ToleranceIsTheHandOverRule) {
  const PiecewisePolynomial t = ConstantAccel(2.0, 0.52);  // peak speed 1.04
  EXPECT_TRUE(WithinLimits(t, DynamicLimits{1.0, 2.0}));
  EXPECT_FALSE(WithinLimits(ConstantAccel(2.0, 0.53), DynamicLimits{1.0, 2.0}));  // 1.06 m/s
  EXPECT_FALSE(WithinLimits(ConstantAccel(2.2, 0.1), DynamicLimits{1.0, 2.0}));   // 2.2 m/s^2
  TrajectoryPeaks pk;
  EXPECT_FALSE(WithinLimits(t, DynamicLimits{1.0, 2.0}, 1.0, &pk));
  EXPECT_NEAR(pk.speed_mps, 1.04, 1e-12);
}

TEST(DynamicLimits, JumpAtABreakIsSeen) {
  // Piece 0 at rest, piece 1 at constant 3 m/s^2 for 1 ms: a coarse grid alone could miss it.
  PiecewisePolynomial::Coeffs c0 = PiecewisePolynomial::Coeffs::Zero(3, 3);
  PiecewisePolynomial::Coeffs c1 = PiecewisePolynomial::Coeffs::Zero(3, 3);
  c1(1, 2) = 1.5;
  const PiecewisePolynomial t({0.0, 0.005, 0.006}, {c0, c1});
  EXPECT_NEAR(SampledPeaks(t, 0.1).accel_mps2, 3.0, 1e-12);
}

TEST(DynamicLimits, NonFiniteIsNeverWithinLimits) {
  PiecewisePolynomial::Coeffs c = PiecewisePolynomial::Coeffs::Zero(3, 3);
  c(0, 1) = std::numeric_limits<double>::quiet_NaN();
  const PiecewisePolynomial t({0.0, 1.0}, {c});
  EXPECT_FALSE(WithinLimits(t, DynamicLimits{1.0, 2.0}));
  EXPECT_TRUE(WithinLimits(PiecewisePolynomial(), DynamicLimits{1.0, 2.0}));
}


// The one flyability check: each rule refuses on its own, in order, and the caps are the
// hand-over rule (closed-form peaks of ConstantAccel: speed a T, acceleration a).
TEST(DynamicLimits, FlyabilityCheckRefusesOnEachRuleInOrder) {
  FlyabilityRules rules;
  rules.caps = DynamicLimits{1.0, 2.0};
  rules.max_corridor_violation_m = 0.05;
  const PiecewisePolynomial good = ConstantAccel(2.0, 0.5);  // 1.0 m/s, 2.0 m/s^2
  const FlyabilityCheck ok = CheckFlyable(good, rules, true, 0.05);
  EXPECT_TRUE(ok.ok());
  EXPECT_NEAR(ok.peaks.speed_mps, 1.0, 1e-12);
  EXPECT_EQ(CheckFlyable(PiecewisePolynomial(), rules).verdict, Flyability::kEmpty);
  PiecewisePolynomial::Coeffs c = PiecewisePolynomial::Coeffs::Zero(3, 3);
  c(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(CheckFlyable(PiecewisePolynomial({0.0, 1.0}, {c}), rules, false, 1.0).verdict, Flyability::kNotFinite);
  EXPECT_EQ(CheckFlyable(good, rules, false, 1.0).verdict, Flyability::kSolverFailed);
  EXPECT_EQ(CheckFlyable(good, rules, true, 0.0501).verdict, Flyability::kLeavesCorridor);
  EXPECT_EQ(CheckFlyable(good, rules, true, std::numeric_limits<double>::quiet_NaN()).verdict,
            Flyability::kLeavesCorridor);
  // Above 1.05 x the speed cap: refused with the measured peaks; no slack beyond the tolerance.
  const FlyabilityCheck fast = CheckFlyable(ConstantAccel(2.0, 0.53), rules);
  EXPECT_EQ(fast.verdict, Flyability::kAboveCaps);
  EXPECT_NEAR(fast.peaks.speed_mps, 1.06, 1e-12);
  EXPECT_TRUE(CheckFlyable(ConstantAccel(2.0, 0.52), rules).ok());
  // The verdict agrees with WithinLimits wherever the other rules pass.
  for (double a : {1.0, 2.0, 2.09, 2.11, 3.0})
    for (double T : {0.2, 0.5, 0.52, 0.53, 1.0})
      EXPECT_EQ(CheckFlyable(ConstantAccel(a, T), rules).ok(), WithinLimits(ConstantAccel(a, T), rules.caps)) << a << " " << T;
}

}  // namespace
}  // namespace spot
