// Vertex enumeration (edge walk) against brute force over all plane triples, and known shapes.
#include <gtest/gtest.h>

#include "spot/corridor/ellipsoid.hpp"
#include "spot/corridor/vertices.hpp"
#include "test_util.hpp"
#include "vertex_oracle.hpp"

namespace spot {
namespace {

using test::EnumerateVerticesBruteForce;

// True when both sets hold the same points (each matched within tol).
bool SameSet(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double tol) {
  if (a.size() != b.size()) return false;
  for (const Vec3& p : a) {
    bool found = false;
    for (const Vec3& q : b) found = found || (p - q).norm() <= tol;
    if (!found) return false;
  }
  return true;
}

TEST(Vertices, EdgeWalkMatchesBruteForceOnRandomPolytopes) {
  Rng rng(42);
  for (int trial = 0; trial < 300; ++trial) {
    const HPolytope p = test::RandomPolytope(rng, 3 + static_cast<int>(rng.uniform_int(25)));
    const std::vector<Vec3> walk = EnumerateVertices(p);
    const std::vector<Vec3> brute = EnumerateVerticesBruteForce(p);
    ASSERT_FALSE(brute.empty());
    EXPECT_TRUE(SameSet(walk, brute, 1e-7)) << "trial " << trial << ": " << walk.size() << " vs " << brute.size();
  }
}

TEST(Vertices, CubeHasItsEightCorners) {
  const auto v = EnumerateVertices(HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(1, 2, 3)}));
  ASSERT_EQ(v.size(), 8u);
  for (const Vec3& p : v)
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(p[k] == 0.0 || std::abs(p[k] - (k + 1.0)) < 1e-12);
}

TEST(Vertices, DegenerateApexOfSquarePyramidIsFoundOnce) {
  // Base z >= 0, four sides meeting at the apex (0, 0, 1): the apex has four active planes.
  HPolytope p;
  p.add_halfspace(Vec3(0, 0, -1), 0.0);
  p.add_halfspace(Vec3(1, 0, 1), 1.0);
  p.add_halfspace(Vec3(-1, 0, 1), 1.0);
  p.add_halfspace(Vec3(0, 1, 1), 1.0);
  p.add_halfspace(Vec3(0, -1, 1), 1.0);
  p.add_halfspace(Vec3(0, -1, 1), 1.0);  // duplicate face
  const auto v = EnumerateVertices(p);
  EXPECT_EQ(v.size(), 5u);
  EXPECT_TRUE(SameSet(v, EnumerateVerticesBruteForce(p), 1e-9));
}

TEST(Vertices, IntersectionOfShiftedCubesIsTheirOverlapBox) {
  const HPolytope a = HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(2, 2, 2)});
  const HPolytope b = HPolytope::FromAabb(Aabb{Vec3(1, 1.5, -1), Vec3(3, 3, 1)});
  const auto v = EnumerateVertices(Intersect(a, b));
  ASSERT_EQ(v.size(), 8u);
  for (const Vec3& p : v) {
    EXPECT_TRUE(std::abs(p.x() - 1) < 1e-9 || std::abs(p.x() - 2) < 1e-9);
    EXPECT_TRUE(std::abs(p.y() - 1.5) < 1e-9 || std::abs(p.y() - 2) < 1e-9);
    EXPECT_TRUE(std::abs(p.z() - 0) < 1e-9 || std::abs(p.z() - 1) < 1e-9);
  }
}

TEST(Vertices, EmptyIntersectionHasNoVertices) {
  const HPolytope a = HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  const HPolytope b = HPolytope::FromAabb(Aabb{Vec3(2, 0, 0), Vec3(3, 1, 1)});
  EXPECT_TRUE(EnumerateVertices(Intersect(a, b)).empty());
  EXPECT_TRUE(EnumerateVerticesBruteForce(Intersect(a, b)).empty());
}

TEST(Vertices, FlatIntersectionOfTouchingBoxesIsTheirCommonFace) {
  // Two boxes sharing the face x = 1: the intersection is the square [0, 1]^2 at x = 1.
  const HPolytope a = HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  const HPolytope b = HPolytope::FromAabb(Aabb{Vec3(1, 0, 0), Vec3(2, 1, 1)});
  const auto v = EnumerateVertices(Intersect(a, b));
  ASSERT_EQ(v.size(), 4u);
  EXPECT_TRUE(SameSet(v, EnumerateVerticesBruteForce(Intersect(a, b)), 1e-9));
  for (const Vec3& p : v) EXPECT_NEAR(p.x(), 1.0, 1e-12);
}

TEST(Vertices, UnboundedPolytopeHasNoVertices) {
  HPolytope p = HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  p.A.conservativeResize(5, 3);  // drop the face z <= 1
  p.b.conservativeResize(5);
  EXPECT_TRUE(EnumerateVertices(p).empty());
}

// The exact LP of the walk's start point against the corridor's interior-point solver.
TEST(Vertices, LargestInscribedBallMatchesTheInteriorPointChebyshevCentre) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const HPolytope p = test::RandomPolytope(rng, 3 + static_cast<int>(rng.uniform_int(25)));
    const ChebyshevBall ball = LargestInscribedBall(p);
    const ChebyshevResult ipm = ChebyshevCenter(p);
    ASSERT_TRUE(ball.bounded);
    ASSERT_EQ(ipm.status, MvieStatus::kSuccess);
    EXPECT_NEAR(ball.radius_m, ipm.radius_m, 1e-5) << "trial " << trial;
    // The ball is inside: every face at least the radius from the centre.
    const HPolytope u = p.normalized();
    EXPECT_GE((u.b - u.A * ball.center).minCoeff(), ball.radius_m - 1e-12);
  }
  // A box: radius half the shortest side (the optimum is a whole segment of centres).
  const ChebyshevBall box = LargestInscribedBall(HPolytope::FromAabb(Aabb{Vec3(1, 2, 3), Vec3(3, 7, 4)}));
  EXPECT_NEAR(box.radius_m, 0.5, 1e-12);
  EXPECT_NEAR(box.center.z(), 3.5, 1e-12);
  // Disjoint boxes: negative radius (no interior).
  const HPolytope a = HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  const HPolytope b = HPolytope::FromAabb(Aabb{Vec3(2, 0, 0), Vec3(3, 1, 1)});
  EXPECT_LT(LargestInscribedBall(Intersect(a, b)).radius_m, 0.0);
}

}  // namespace
}  // namespace spot
