#include <gtest/gtest.h>

#include "spot/collision/static_index.hpp"
#include "test_clouds.hpp"

namespace spot {
namespace {

TEST(StaticIndex, NanoflannAndPclMatchBruteForceNearestDistance) {
  Rng rng(7);
  for (std::size_t n : {1u, 17u, 2000u, 20000u}) {
    const auto pts = test::UniformPoints(rng, n, Vec3(-12, -9, -1), Vec3(8, 11, 4));
    const auto brute = MakeStaticIndex(StaticIndexBackend::kBruteForce, pts);
    const auto nano = MakeStaticIndex(StaticIndexBackend::kNanoflann, pts);
    const auto pcl = MakeStaticIndex(StaticIndexBackend::kPcl, pts);
    ASSERT_EQ(nano->size(), n);
    ASSERT_EQ(pcl->size(), n);
    for (int i = 0; i < 400; ++i) {
      Vec3 q;
      for (int a = 0; a < 3; ++a) q[a] = rng.uniform(-15, 15);
      const double oracle = test::BruteDistance(pts, q);
      const NearestPoint b = brute->nearest(q);
      const NearestPoint k = nano->nearest(q);
      const NearestPoint f = pcl->nearest(q);
      ASSERT_TRUE(b.found && k.found && f.found);
      EXPECT_DOUBLE_EQ(b.distance_m, oracle);
      EXPECT_NEAR(k.distance_m, oracle, 1e-12) << "n=" << n;
      // The returned point is a stored point at the returned distance.
      EXPECT_NEAR((k.point - q).norm(), k.distance_m, 1e-12);
      // FLANN searches in float: near-ties may pick a neighbour up to float precision farther.
      EXPECT_NEAR(f.distance_m, oracle, 1e-5) << "n=" << n;
      EXPECT_NEAR((f.point - q).norm(), f.distance_m, 1e-12);
    }
  }
}

TEST(StaticIndex, EmptyIndexReportsInfinityAndNotFound) {
  for (auto backend : {StaticIndexBackend::kBruteForce, StaticIndexBackend::kNanoflann,
                       StaticIndexBackend::kPcl}) {
    const auto idx = MakeStaticIndex(backend, {});
    const NearestPoint r = idx->nearest(Vec3(1, 2, 3));
    EXPECT_FALSE(r.found) << to_string(backend);
    EXPECT_TRUE(std::isinf(r.distance_m)) << to_string(backend);
    EXPECT_EQ(idx->backend(), backend);
  }
}

TEST(StaticIndex, QueryOnAStoredPointHasZeroDistance) {
  Rng rng(3);
  const auto pts = test::UniformPoints(rng, 500, Vec3(-5, -5, -5), Vec3(5, 5, 5));
  const auto nano = MakeStaticIndex(StaticIndexBackend::kNanoflann, pts);
  for (const auto& p : pts) EXPECT_EQ(nano->distance(p), 0.0);
}

}  // namespace
}  // namespace spot
