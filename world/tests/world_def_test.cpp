#include <gtest/gtest.h>

#include "spot/core/rng.hpp"
#include "spot/world/world_def.hpp"

namespace spot {
namespace {

Aabb Arena() {
  Aabb a;
  a.lo = Vec3(0, -8, 0);
  a.hi = Vec3(16, 8, 5);
  return a;
}

TEST(WorldDef, ReflectionStaysInsideAndPreservesSpeed) {
  Rng rng(11);
  const Aabb arena = Arena();
  for (int i = 0; i < 200; ++i) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(0, 16), rng.uniform(-8, 8)};
    c.velocity_xy = Vec2{rng.uniform(-2, 2), rng.uniform(-2, 2)};
    for (double t = 0; t < 600; t += 0.37) {
      const Vec2 p = CylinderCenterAt(c, arena, t);
      ASSERT_GE(p.x(), 0.0);
      ASSERT_LE(p.x(), 16.0);
      ASSERT_GE(p.y(), -8.0);
      ASSERT_LE(p.y(), 8.0);
      ASSERT_NEAR(CylinderVelocityAt(c, arena, t).norm(), c.velocity_xy.norm(), 1e-12);
    }
  }
}

TEST(WorldDef, VelocityIsTheDerivativeOfPositionAwayFromBounces) {
  Rng rng(12);
  const Aabb arena = Arena();
  CylinderDef c;
  c.center_xy = Vec2(3, 2);
  c.velocity_xy = Vec2(0.7, -0.45);
  const double h = 1e-6;
  int checked = 0;
  for (double t = 0.05; t < 200; t += 0.31) {
    const Vec2 v0 = CylinderVelocityAt(c, arena, t - h), v1 = CylinderVelocityAt(c, arena, t + h);
    if ((v0 - v1).norm() > 0) continue;  // a bounce inside the stencil
    const Vec2 fd = (CylinderCenterAt(c, arena, t + h) - CylinderCenterAt(c, arena, t - h)) / (2 * h);
    EXPECT_LT((fd - v0).norm(), 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

TEST(WorldDef, ReflectionBouncesAtTheWall) {
  const Aabb arena = Arena();
  CylinderDef c;
  c.center_xy = Vec2(15, 0);
  c.velocity_xy = Vec2(1, 0);
  EXPECT_NEAR(CylinderCenterAt(c, arena, 0.5).x(), 15.5, 1e-12);
  EXPECT_NEAR(CylinderCenterAt(c, arena, 2.0).x(), 15.0, 1e-12);  // hit 16 at t=1, back by 1
  EXPECT_NEAR(CylinderVelocityAt(c, arena, 2.0).x(), -1.0, 1e-12);
  EXPECT_NEAR(CylinderCenterAt(c, arena, 18.0).x(), 1.0, 1e-12);   // 16 -> 0 takes 16 s, back 1
}

TEST(WorldDef, DistanceToCylinderClosedForms) {
  const Aabb arena = Arena();
  CylinderDef c;
  c.center_xy = Vec2(5, 0);
  c.radius_m = 0.5;
  c.height_m = 5.0;
  EXPECT_NEAR(DistanceToCylinder(Vec3(7, 0, 1), c, arena, 0), 1.5, 1e-12);
  EXPECT_NEAR(DistanceToCylinder(Vec3(5, 0, 8), c, arena, 0), 3.0, 1e-12);
  EXPECT_NEAR(DistanceToCylinder(Vec3(5 + 3.5, 0, 9), c, arena, 0), 5.0, 1e-12);  // corner: 3-4-5
  EXPECT_NEAR(DistanceToCylinder(Vec3(5.2, 0, 1), c, arena, 0), -0.3, 1e-12);
}

}  // namespace
}  // namespace spot
