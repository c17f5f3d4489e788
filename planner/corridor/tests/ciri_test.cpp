// CIRI polytopes: seed containment, the exact clearance guarantee, failure statuses.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "spot/corridor/ciri.hpp"
#include "spot/corridor/ellipsoid.hpp"
#include "test_util.hpp"

namespace spot {
namespace {

double SegmentDistance(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  const double s = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// A random seed segment at least `clear` from every point (nullopt-like: false when none found).
bool RandomFreeSegment(Rng& rng, const std::vector<Vec3>& pts, double clear, Vec3* a, Vec3* b) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    *a = Vec3{rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1)};
    const double length = rng.uniform(0.0, 2.5);
    *b = *a + length * test::RandomUnit(rng);
    bool ok = true;
    for (const Vec3& p : pts) ok = ok && SegmentDistance(*a, *b, p) >= clear;
    if (ok) return true;
  }
  return false;
}

TEST(Ciri, PolytopeContainsSeedAndEveryPointIsARobotRadiusOutside) {
  Rng rng(2024);
  const Aabb world{Vec3(-4, -4, -2), Vec3(4, 4, 2)};
  int built = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const std::vector<Vec3> pts = test::RandomSphereCloud(rng, world, 8, 40);
    CorridorOptions opt;
    opt.robot_radius_m = rng.uniform(0.1, 0.5);
    opt.iterations = 1 + static_cast<int>(rng.uniform_int(4));
    Vec3 a, b;
    if (!RandomFreeSegment(rng, pts, opt.robot_radius_m, &a, &b)) continue;
    const PolytopeResult r = BuildPolytope(a, b, pts, SeedBox(a, b, opt), opt);
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    ++built;
    EXPECT_TRUE(r.polytope.contains(a, 1e-9));
    EXPECT_TRUE(r.polytope.contains(b, 1e-9));
    for (const Vec3& p : pts) ASSERT_GE(r.polytope.max_violation(p), opt.robot_radius_m - 1e-9) << "trial " << trial;
  }
  EXPECT_GT(built, 450);
}

// The planes of 40 random scenes (200 to 3 200 points, a cleared tube around the seed), hashed bit
// for bit: the hash was recorded with the earlier plane generation (every point sorted by its
// ellipsoid distance, then kept or dropped in that order), which the nearest-remaining-point pass
// must reproduce exactly (same planes, same order).
TEST(Ciri, PlanesOfRandomScenesMatchTheRecordedHashOfTheSortedPass) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes of the doubles
  auto mix = [&](double v) {
    unsigned char bytes[8];
    std::memcpy(bytes, &v, 8);
    for (unsigned char c : bytes) {
      h ^= c;
      h *= 1099511628211ull;
    }
  };
  Rng rng(2024);
  int ok = 0;
  for (int scene = 0; scene < 40; ++scene) {
    std::vector<Vec3> pts;
    const int n = 200 + static_cast<int>(rng.uniform_int(3000));
    for (int i = 0; i < n; ++i) pts.push_back(Vec3{rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-2, 2)});
    const Vec3 a{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0};
    const Vec3 b = a + Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.2, 0.2)};
    std::vector<Vec3> kept;
    for (const Vec3& p : pts) {
      if (SegmentDistance(a, b, p) > 0.8) kept.push_back(p);
    }
    CorridorOptions o;
    const PolytopeResult r = BuildPolytope(a, b, kept, SeedBox(a, b, o), o);
    mix(static_cast<double>(r.status));
    ok += r.status == CorridorStatus::kSuccess ? 1 : 0;
    for (int i = 0; i < r.polytope.A.size(); ++i) mix(r.polytope.A(i));
    for (int i = 0; i < r.polytope.b.size(); ++i) mix(r.polytope.b(i));
  }
  EXPECT_EQ(ok, 40);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  EXPECT_STREQ(text, "1b83dd34a621bb0c");
}

TEST(Ciri, PolytopeIsLargeInOpenSpace) {
  // No obstacles: the polytope is the seed box itself.
  CorridorOptions opt;
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  const PolytopeResult r = BuildPolytope(a, b, {}, SeedBox(a, b, opt), opt);
  ASSERT_EQ(r.status, CorridorStatus::kSuccess);
  EXPECT_TRUE(r.polytope.contains(Vec3(-0.99, 0.99, -0.99)));
  EXPECT_TRUE(r.polytope.contains(Vec3(2.99, -0.99, 0.99)));
  EXPECT_FALSE(r.polytope.contains(Vec3(3.01, 0, 0)));
}

TEST(Ciri, PointWithinRobotRadiusOfSeedFails) {
  CorridorOptions opt;
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  const PolytopeResult r = BuildPolytope(a, b, {Vec3(1.0, 0.4, 0.0)}, SeedBox(a, b, opt), opt);
  EXPECT_EQ(r.status, CorridorStatus::kSeedInCollision);
  EXPECT_STREQ(to_string(r.status), "seed_in_collision");
}

TEST(Ciri, NonFiniteInputIsReported) {
  CorridorOptions opt;
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(BuildPolytope(a, b, {Vec3(nan, 0, 0)}, SeedBox(a, b, opt), opt).status, CorridorStatus::kInvalidInput);
  EXPECT_EQ(BuildPolytope(Vec3(nan, 0, 0), b, {}, SeedBox(a, b, opt), opt).status, CorridorStatus::kInvalidInput);
}

TEST(Ciri, ConsecutivePolytopesOfAStaticCorridorIntersect) {
  Rng rng(5);
  const Aabb world{Vec3(-4, -4, -2), Vec3(4, 4, 2)};
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<Vec3> pts = test::RandomSphereCloud(rng, world, 6, 30);
    CorridorOptions opt;
    opt.robot_radius_m = 0.2;
    std::vector<Vec3> path;
    Vec3 a, b;
    if (!RandomFreeSegment(rng, pts, 0.2, &a, &b)) continue;
    path = {a, b};
    for (int k = 0; k < 3; ++k) {
      const double step = rng.uniform(0.3, 1.5);
      Vec3 c = path.back() + step * test::RandomUnit(rng);
      bool ok = true;
      for (const Vec3& p : pts) ok = ok && SegmentDistance(path.back(), c, p) >= 0.2;
      if (ok) path.push_back(c);
    }
    const CorridorResult r = BuildCorridor(path, pts, opt);
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    ASSERT_EQ(r.polytopes.size() + 1, path.size());
    for (size_t k = 0; k + 1 < r.polytopes.size(); ++k) {
      HPolytope both = r.polytopes[k];
      both.A.conservativeResize(both.A.rows() + r.polytopes[k + 1].A.rows(), 3);
      both.A.bottomRows(r.polytopes[k + 1].A.rows()) = r.polytopes[k + 1].A;
      both.b.conservativeResize(both.b.size() + r.polytopes[k + 1].b.size());
      both.b.tail(r.polytopes[k + 1].b.size()) = r.polytopes[k + 1].b;
      EXPECT_TRUE(both.contains(path[k + 1], 1e-9));  // the shared node is in both
    }
  }
}

}  // namespace
}  // namespace spot
