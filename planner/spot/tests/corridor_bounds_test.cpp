// SPOT's corridors lie inside the request's planning bounds (the comparison's rules: planners get
// the arena as bounds): with the goal on the arena's edge, every polytope SPOT returns, checked on
// its vertices, is inside PlanRequest::bounds, so the trajectory that stays in it stays in the arena.
#include <gtest/gtest.h>

#include "scripted_world.hpp"
#include "spot/core/polytope_vertices.hpp"
#include "spot/spot/spot_planner.hpp"

namespace spot {
namespace {

bool Inside(const Aabb& box, const Vec3& p) {
  return (p.array() >= box.lo.array() - 1e-9).all() && (p.array() <= box.hi.array() + 1e-9).all();
}

TEST(SpotCorridorBounds, GoalOnTheArenaEdgeKeepsEveryCorridorPolytopeInsideTheBounds) {
  const Vec3 start(0, 8.5, 1.5);
  const Vec3 goal(14, 10, 1.5);  // on the +y edge of MakeRequest's bounds [-2, 18] x [-10, 10] x [0.8, 3]
  const std::vector<test::MovingCylinder> cyl{{Vec2(7, 8.8), 0.4, Vec2(0, -0.1)}};
  SpotPlanner planner;
  planner.reset(3);
  PiecewisePolynomial active;
  int polytopes = 0;
  for (double t = 0.0; t < 12.0; t += planner.period_s()) {
    const PlanRequest req = test::MakeRequest(t, active, start, cyl, goal);
    const PlanResult r = planner.plan(req);
    ASSERT_NE(r.status, PlanStatus::kError) << r.message;
    if (r.mode != PlannerMode::kBackup) {  // the backup's own polytopes are built by the backup planner
      for (const HPolytope& p : r.corridor) {
        const std::vector<Vec3> verts = EnumerateVertices(p);
        ASSERT_GE(verts.size(), 4u);
        ++polytopes;
        for (const Vec3& v : verts) EXPECT_TRUE(Inside(req.bounds, v)) << "t " << t << ": " << v.transpose();
      }
    }
    test::Apply(r, &active);
    if (r.mode == PlannerMode::kGoalReached) break;
  }
  EXPECT_GT(polytopes, 0);
}

}  // namespace
}  // namespace spot
