#include <gtest/gtest.h>

#include "spot/straight/straight_planner.hpp"

namespace spot::straight {
namespace {

TEST(StraightLinePlanner, PeakSpeedIsVmaxAndEndpointsAreAtRest) {
  StraightLinePlanner p(StraightOptions{2.0, 0.2});
  p.reset(1);
  PlanRequest req;
  req.start.p = Vec3(0, 0, 1.5);
  req.start.t_s = 0.05;
  req.goal = Vec3(16, 0, 1.5);
  const PlanResult r = p.plan(req);
  ASSERT_EQ(r.status, PlanStatus::kNewTrajectory);
  const PiecewisePolynomial& t = r.trajectory;
  EXPECT_DOUBLE_EQ(t.t_begin(), 0.05);
  EXPECT_NEAR(t.duration(), 1.875 * 16.0 / 2.0, 1e-12);
  double vmax = 0.0;
  for (int i = 0; i <= 1000; ++i) vmax = std::max(vmax, t.velocity(t.t_begin() + t.duration() * i / 1000.0).norm());
  EXPECT_NEAR(vmax, 2.0, 1e-6);
  EXPECT_LT((t.position(t.t_end()) - req.goal).norm(), 1e-9);
  EXPECT_LT(t.velocity(t.t_end()).norm(), 1e-9);
  EXPECT_LT(t.velocity(t.t_begin()).norm(), 1e-12);
  // The line stays on the segment (no lateral excursion).
  EXPECT_NEAR(t.position(t.t_begin() + 3.0).y(), 0.0, 1e-12);
}

TEST(StraightLinePlanner, PlansOnceThenKeepsItsTrajectory) {
  StraightLinePlanner p;
  p.reset(1);
  PlanRequest req;
  req.goal = Vec3(5, 0, 0);
  EXPECT_EQ(p.plan(req).status, PlanStatus::kNewTrajectory);
  EXPECT_EQ(p.plan(req).status, PlanStatus::kKeepTrajectory);
  p.reset(2);
  EXPECT_EQ(p.plan(req).status, PlanStatus::kNewTrajectory);
}

}  // namespace
}  // namespace spot::straight
