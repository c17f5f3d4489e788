#include <gtest/gtest.h>

#include "spot/core/hpolytope.hpp"

namespace spot {
namespace {

TEST(HPolytope, BoxContainsItsInsideOnly) {
  Aabb box;
  box.lo = Vec3(-1, -2, 0);
  box.hi = Vec3(1, 2, 3);
  const HPolytope h = HPolytope::FromAabb(box);
  EXPECT_EQ(h.num_faces(), 6);
  EXPECT_TRUE(h.contains(Vec3(0, 0, 1)));
  EXPECT_TRUE(h.contains(Vec3(1, 2, 3)));
  EXPECT_FALSE(h.contains(Vec3(1.01, 0, 1)));
  EXPECT_TRUE(h.contains(Vec3(1.01, 0, 1), 0.02));
  EXPECT_NEAR(h.max_violation(Vec3(0, 0, 1)), -1.0, 1e-12);
  EXPECT_NEAR(h.max_violation(Vec3(3, 0, 1)), 2.0, 1e-12);
}

TEST(HPolytope, NormalizedKeepsTheSameSet) {
  HPolytope h;
  h.add_halfspace(Vec3(2, 0, 0), 4);      // x <= 2
  h.add_halfspace(Vec3(0, 0, 0), 1);      // degenerate, dropped
  h.add_halfspace(Vec3(0, -3, 0), 3);     // y >= -1
  const HPolytope n = h.normalized();
  EXPECT_EQ(n.num_faces(), 2);
  EXPECT_NEAR(n.b(0), 2.0, 1e-12);
  EXPECT_NEAR(n.b(1), 1.0, 1e-12);
  EXPECT_TRUE(n.contains(Vec3(1.9, -0.9, 100)));
  EXPECT_FALSE(n.contains(Vec3(2.1, 0, 0)));
}

}  // namespace
}  // namespace spot
