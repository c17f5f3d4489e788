// SUPER's exploratory optimiser: its gradient against central differences of its cost, its
// attractors against the closed form of two boxes' intersection, its guide stamps against the
// trapezoid durations, and its optimum against the invariants of an exploratory trajectory (starts
// at the start state, ends at rest at the goal, stays in its corridor, keeps the caps and SUPER's
// node test, and, time-weighted as SUPER's, flies a long straight corridor near the speed limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "central_difference.hpp"
#include "spot/core/rng.hpp"
#include "spot/super/exploratory_optimizer.hpp"
#include "spot/super/super_planner.hpp"

namespace spot::super {
namespace {

// A corridor of overlapping boxes along x (each `length` long, 2 m wide and high, overlapping by
// 0.6 m), the path through their centres, the guide from GuideSamples.
ExploratoryProblem Problem(int boxes, double length, const State& start, double vmax, double amax) {
  ExploratoryProblem pr;
  pr.start = start;
  std::vector<Vec3> path = {start.p};
  for (int i = 0; i < boxes; ++i) {
    const double x0 = i * (length - 0.6) - 0.5;
    pr.corridor.push_back(HPolytope::FromAabb(Aabb{Vec3(x0, -1, 0.5), Vec3(x0 + length, 1, 2.5)}));
    path.push_back(Vec3(x0 + length - 0.8, 0.0, 1.5));
  }
  pr.goal = path.back();
  GuideSamples(path, start.v.norm(), vmax, amax, 0.1, &pr.guide_path, &pr.guide_stamps_s);
  return pr;
}

State StartAt(const Vec3& p, const Vec3& v) {
  State s;
  s.p = p;
  s.v = v;
  s.t_s = 2.0;
  return s;
}

TEST(SuperExploratory, CostGradientMatchesCentralDifferences) {
  Rng rng(17);
  ExploratoryOptions o;
  // Penalties of unit scale and a wide smoothing, so that differences resolve the kinks' blends.
  o.penalties.weight_corridor = o.penalties.weight_speed = o.penalties.weight_accel = o.penalties.weight_attract =
      o.penalties.weight_body_rate = o.penalties.weight_thrust = 10.0;
  o.penalties.smoothing = 0.5;
  o.weight_time = 3.0;
  int active = 0;
  for (int trial = 0; trial < 10; ++trial) {
    State start = StartAt(Vec3(0, rng.uniform(-0.3, 0.3), 1.5), Vec3(rng.uniform(0, 3), rng.uniform(-1, 1), 0.2));
    start.a = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1));
    start.j = Vec3(rng.uniform(-5, 5), rng.uniform(-5, 5), 0.0);
    const ExploratoryProblem pr = Problem(3, 2.5, start, 5.0, 5.0);
    std::vector<double> x = ExploratoryInitialPoint(pr, o);
    ASSERT_EQ(x.size(), 3u + 3u * 2u);
    for (double& v : x) v += rng.uniform(-0.3, 0.3);
    std::vector<double> g;
    const double f = ExploratoryCost(pr, o, x, &g);
    ASSERT_TRUE(std::isfinite(f));
    // The penalties' share: the cost without them (weights 0) must be smaller.
    ExploratoryOptions bare = o;
    bare.penalties.weight_corridor = bare.penalties.weight_speed = bare.penalties.weight_accel =
        bare.penalties.weight_attract = bare.penalties.weight_body_rate = bare.penalties.weight_thrust = 0.0;
    if (f > ExploratoryCost(pr, bare, x, nullptr) + 1e-3) ++active;
    const auto cost = [&](const std::vector<double>& at) { return ExploratoryCost(pr, o, at, nullptr); };
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double fd = CentralDifference(cost, x, i);
      EXPECT_NEAR(g[i], fd, 2e-5 * std::max(1.0, std::abs(fd))) << "trial " << trial << " variable " << i;
    }
  }
  EXPECT_GE(active, 8);
}

TEST(SuperExploratory, AttractorsAreTheCentresOfTheIntersectionsWithHalfTheirInradius) {
  // Two boxes overlapping in [1.5, 2.0] x [-1, 1] x [0.5, 2.5]: the largest ball there has radius
  // 0.25 and its centre's x is 1.75 (y, z are not unique: any centre has |y| <= 0.75, |z - 1.5| <= 0.75).
  const Corridor c = {HPolytope::FromAabb(Aabb{Vec3(-0.5, -1, 0.5), Vec3(2.0, 1, 2.5)}),
                      HPolytope::FromAabb(Aabb{Vec3(1.5, -1, 0.5), Vec3(4.0, 1, 2.5)})};
  Attractors a;
  ASSERT_TRUE(ExploratoryAttractors(c, &a));
  ASSERT_EQ(a.centers.cols(), 1);
  EXPECT_NEAR(a.centers(0, 0), 1.75, 1e-4);
  EXPECT_LE(std::abs(a.centers(1, 0)), 0.75 + 1e-4);
  EXPECT_LE(std::abs(a.centers(2, 0) - 1.5), 0.75 + 1e-4);
  EXPECT_NEAR(a.dead_m(0), 0.125, 1e-4);
  // Boxes that do not overlap have no attractor: the problem is refused.
  const Corridor apart = {HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)}),
                          HPolytope::FromAabb(Aabb{Vec3(2, 0, 0), Vec3(3, 1, 1)})};
  EXPECT_FALSE(ExploratoryAttractors(apart, &a));
  ExploratoryProblem pr = Problem(2, 2.5, StartAt(Vec3(0, 0, 1.5), Vec3::Zero()), 5.0, 5.0);
  pr.corridor = apart;
  EXPECT_TRUE(ExploratoryInitialPoint(pr, ExploratoryOptions{}).empty());
  EXPECT_FALSE(OptimizeExploratory(pr, ExploratoryOptions{}).ok);
  pr.corridor.clear();
  EXPECT_FALSE(ExploratoryWellPosed(pr));
  EXPECT_TRUE(std::isnan(ExploratoryCost(pr, ExploratoryOptions{}, {0.0}, nullptr)));
}

TEST(SuperExploratory, GuideStampsFollowTheTrapezoidProfile) {
  const std::vector<Vec3> path = {Vec3(0, 0, 1), Vec3(3, 0, 1), Vec3(3, 2.5, 1), Vec3(6, 4, 1.5)};
  std::vector<Vec3> pts;
  std::vector<double> stamps;
  GuideSamples(path, 1.0, 5.0, 5.0, 0.1, &pts, &stamps);
  ASSERT_EQ(pts.size(), stamps.size());
  EXPECT_EQ(pts.front(), path.front());
  EXPECT_EQ(pts.back(), path.back());
  // The closed form: 1 -> 5 m/s over 2.4 m (0.8 s), cruise, 5 -> 0 m/s over 2.5 m (1 s).
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  ASSERT_GT(length, 4.9);
  const double closed = 0.8 + (length - 4.9) / 5.0 + 1.0;
  // The midpoint rule loses a little where the speed falls as a square root at the end.
  EXPECT_NEAR(stamps.back(), closed, 0.005 * closed);
  // At 1.2 m (inside the acceleration phase) the closed form is (sqrt(1 + 10 s) - 1) / 5.
  for (std::size_t i = 1; i < pts.size(); ++i) {
    EXPECT_GT(stamps[i], stamps[i - 1]);
    EXPECT_LE((pts[i] - pts[i - 1]).norm(), 0.1 + 1e-9);
    if (std::abs(pts[i].x() - 1.2) < 1e-9 && pts[i].y() == 0.0) {
      EXPECT_NEAR(stamps[i], (std::sqrt(1.0 + 10.0 * 1.2) - 1.0) / 5.0, 1e-4);
    }
  }
}

TEST(SuperExploratory, TheOptimumStartsAtTheStateEndsAtRestAndKeepsItsCorridorAndLimits) {
  for (const double v0 : {0.0, 2.5}) {
    const State start = StartAt(Vec3(0, 0, 1.5), Vec3(v0, 0, 0));
    const ExploratoryProblem pr = Problem(6, 3.0, start, 5.0, 5.0);
    const ExploratoryOptions o;
    const ExploratoryResult r = OptimizeExploratory(pr, o);
    ASSERT_TRUE(r.ok) << r.message;
    const PiecewisePolynomial& t = r.trajectory;
    ASSERT_EQ(t.num_pieces(), 6);
    EXPECT_NEAR(t.t_begin(), start.t_s, 1e-12);
    EXPECT_LT((t.position(t.t_begin()) - start.p).norm(), 1e-9);
    EXPECT_LT((t.velocity(t.t_begin()) - start.v).norm(), 1e-9);
    EXPECT_LT((t.position(t.t_end()) - pr.goal).norm(), 1e-9);
    EXPECT_LT(t.velocity(t.t_end()).norm(), 1e-9);
    EXPECT_TRUE(SupersNodeTestFailure(r.peaks, o.penalties, true, false).empty());
    double vpeak = 0.0, apeak = 0.0, outside = -1.0;
    for (int i = 0; i < t.num_pieces(); ++i) {
      for (int k = 0; k <= 100; ++k) {
        const double tt = t.breaks()[i] + (t.breaks()[i + 1] - t.breaks()[i]) * k / 100.0;
        vpeak = std::max(vpeak, t.velocity(tt).norm());
        apeak = std::max(apeak, t.acceleration(tt).norm());
        outside = std::max(outside, pr.corridor[static_cast<std::size_t>(i)].max_violation(t.position(tt)));
      }
    }
    EXPECT_LE(vpeak, 1.05 * 5.0);
    EXPECT_LE(apeak, 1.05 * 5.0);
    EXPECT_LE(outside, 0.05);
    // rho = 12000 per second: a 14.4 m straight corridor is flown near the speed limit.
    EXPECT_GE(vpeak, 0.85 * 5.0) << "v0 " << v0;
  }
}

}  // namespace
}  // namespace spot::super

namespace spot::super {
namespace {

// SUPER's SimplifySFC on boxes along x whose overlaps are known: the kept polytopes run from the
// last holding the start to the first holding the goal, and a polytope is dropped exactly when its
// predecessor in the result overlaps the one after it.
TEST(SuperExploratory, SimplifiedCorridorKeepsTheBoxesAStraightRunNeeds) {
  auto box = [](double x0, double x1) { return HPolytope::FromAabb(Aabb{Vec3(x0, -1, 0.5), Vec3(x1, 1, 2.5)}); };
  // 0: [0, 2], 1: [1.5, 3.5], 2: [1.8, 5], 3: [4.5, 7], 4: [6.5, 9]. 0 overlaps 2 (in [1.8, 2]),
  // so 1 goes; 2 does not reach 4, so 3 stays; the goal at x 8.5 is in 4 only.
  const Corridor c = {box(0, 2), box(1.5, 3.5), box(1.8, 5), box(4.5, 7), box(6.5, 9)};
  Corridor s = c;
  ASSERT_TRUE(SimplifyCorridor(Vec3(0.5, 0, 1.5), Vec3(8.5, 0, 1.5), &s));
  ASSERT_EQ(s.size(), 4u);
  for (const auto& [got, want] : {std::pair<int, int>{0, 0}, {1, 2}, {2, 3}, {3, 4}})
    EXPECT_TRUE(s[static_cast<std::size_t>(got)].A == c[static_cast<std::size_t>(want)].A &&
                s[static_cast<std::size_t>(got)].b == c[static_cast<std::size_t>(want)].b)
        << got << " " << want;
  // A start in 0 and 1 starts at 1 (the last holding it); a goal in 3 and 4 ends at 3 (the first).
  s = c;
  ASSERT_TRUE(SimplifyCorridor(Vec3(1.7, 0, 1.5), Vec3(6.8, 0, 1.5), &s));
  // 1 does not reach 3, so 2 stays: 1, 2, 3.
  ASSERT_EQ(s.size(), 3u);
  EXPECT_TRUE(s[0].b == c[1].b && s[1].b == c[2].b && s[2].b == c[3].b);
  // No polytope holds the goal: refused, the corridor unchanged.
  s = c;
  EXPECT_FALSE(SimplifyCorridor(Vec3(0.5, 0, 1.5), Vec3(12, 0, 1.5), &s));
  EXPECT_EQ(s.size(), c.size());
  // Two polytopes are left as they are.
  Corridor two = {box(0, 2), box(1.5, 3.5)};
  ASSERT_TRUE(SimplifyCorridor(Vec3(5, 5, 5), Vec3(6, 6, 6), &two));
  EXPECT_EQ(two.size(), 2u);
}

}  // namespace
}  // namespace spot::super
