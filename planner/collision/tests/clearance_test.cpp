#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/collision/clearance.hpp"
#include "test_clouds.hpp"

namespace spot {
namespace {

struct World {
  std::vector<Vec3> stat, dyn, vel;
};

World RandomWorld(Rng& rng) {
  World w;
  w.stat = test::UniformPoints(rng, 600, Vec3(-6, -6, 0), Vec3(6, 6, 3));
  test::MovingClusters(rng, 8, 20, Vec3(-5, -5, 0), Vec3(5, 5, 3), 0.5, &w.dyn, &w.vel);
  return w;
}

// Brute-force clearance with the grid's time binning (t0 = 0, bins of 0.1 s, 8 s horizon; before
// t0 the first bin, after the horizon no dynamic term: the map's prediction ends there).
double OracleClearance(const World& w, const Vec3& q, double t) {
  const int k = std::clamp(static_cast<int>(std::lround(t / 0.1)), 0, 80);
  double d = test::BruteDistance(w.stat, q);
  if (t > 8.0) return d;
  for (std::size_t i = 0; i < w.dyn.size(); ++i) d = std::min(d, (w.dyn[i] + w.vel[i] * (0.1 * k) - q).norm());
  return d;
}

TEST(ClearanceMap, ClearanceIsMinOfStaticAndDynamicWithinTheCellSize) {
  Rng rng(5);
  const World w = RandomWorld(rng);
  ClearanceOptions opt;
  opt.free_beyond_range = false;
  const ClearanceMap map(w.stat, w.dyn, w.vel, 0.0, Vec3::Zero(), opt);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 q{rng.uniform(-7, 7), rng.uniform(-7, 7), rng.uniform(-0.5, 3.5)};
    const double t = rng.uniform(-1, 10);
    const double oracle = OracleClearance(w, q, t);
    const double c = map.clearance(q, t);
    if (oracle < 2.0) {
      ASSERT_NEAR(c, oracle, 1e-12);
    } else {
      ASSERT_GE(c, 2.0);
      ASSERT_LE(c, oracle + 1e-12);
    }
    const ClearanceSample s = map.query(q, t);
    ASSERT_EQ(s.clearance_m, c);
    ASSERT_EQ(s.beyond_horizon, t > 8.0);
    if (t > 8.0) {
      ASSERT_TRUE(std::isinf(s.dynamic_m));
    }
    ASSERT_NEAR(s.static_m, test::BruteDistance(w.stat, q), 1e-12);
  }
}

TEST(ClearanceMap, BeyondSensingRangePlusRmaxIsFree) {
  Rng rng(6);
  const World w = RandomWorld(rng);
  const Vec3 origin(1, -1, 1);
  const ClearanceMap map(w.stat, w.dyn, w.vel, 0.0, origin, ClearanceOptions{});
  // sensing 6 m + r_max 1.5 m.
  EXPECT_TRUE(std::isinf(map.clearance(origin + Vec3(7.51, 0, 0), 1.0)));
  EXPECT_TRUE(map.query(origin + Vec3(0, -7.6, 0), 1.0).beyond_range);
  EXPECT_FALSE(std::isinf(map.clearance(origin + Vec3(7.49, 0, 0), 1.0)));
  EXPECT_TRUE(std::isinf(map.static_distance(origin + Vec3(0, 0, 8))));
}

TEST(ClearanceMap, FromCloudSplitsStaticAndDynamicPointsByVelocity) {
  PointCloud cloud;
  cloud.stamp_s = 3.0;
  cloud.push_back(Vec3(0, 0, 0));
  cloud.push_back(Vec3(5, 0, 0), Vec3(1, 0, 0));
  ClearanceOptions opt;
  opt.free_beyond_range = false;
  const ClearanceMap map = ClearanceMap::FromCloud(cloud, Vec3::Zero(), opt);
  EXPECT_EQ(map.static_index().size(), 1u);
  EXPECT_EQ(map.grid().num_points(), 1u);
  // At t = 4 the moving point is at x = 6 (grid started at the cloud stamp).
  EXPECT_NEAR(map.dynamic_distance(Vec3(6, 0, 1), 4.0), 1.0, 1e-12);
  EXPECT_NEAR(map.static_distance(Vec3(0, 0, 1)), 1.0, 1e-12);
}

TEST(ClearanceMap, EdgeClearanceIsTheMinimumOverItsSamplesAndEdgeIsClearAgrees) {
  Rng rng(8);
  const World w = RandomWorld(rng);
  ClearanceOptions opt;
  opt.free_beyond_range = false;
  const ClearanceMap map(w.stat, w.dyn, w.vel, 0.0, Vec3::Zero(), opt);
  const EdgeCheckOptions edge;
  for (int i = 0; i < 300; ++i) {
    const Vec3 a{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0, 3)};
    const Vec3 b = a + Vec3{rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 0.3)};
    const double ta = rng.uniform(0, 6), tb = ta + rng.uniform(0.5, 2.0);
    const int n = EdgeSampleCount(a, ta, b, tb, edge);
    ASSERT_GE(n, std::ceil((b - a).norm() / edge.step_m) + 1);
    ASSERT_GE(n, std::ceil((tb - ta) / edge.step_s) + 1);
    double oracle = std::numeric_limits<double>::infinity();
    double oracle_dyn = oracle;
    for (int k = 0; k < n; ++k) {
      const double s = static_cast<double>(k) / (n - 1);
      oracle = std::min(oracle, map.clearance(a + s * (b - a), ta + s * (tb - ta)));
      oracle_dyn = std::min(oracle_dyn, map.dynamic_distance(a + s * (b - a), ta + s * (tb - ta)));
    }
    ASSERT_EQ(map.edge_clearance(a, ta, b, tb, edge), oracle);
    ASSERT_EQ(map.edge_clearance(a, ta, b, tb, edge, ClearanceTerms::kDynamicOnly), oracle_dyn);
    for (double thr : {0.2, 0.5, 1.0}) {
      ASSERT_EQ(map.edge_is_clear(a, ta, b, tb, thr, edge), oracle >= thr);
      ASSERT_EQ(map.edge_is_clear(a, ta, b, tb, thr, edge, ClearanceTerms::kDynamicOnly),
                oracle_dyn >= thr);
    }
  }
}

// The dynamic edge check skips samples that provably pass (clearance.cpp): its verdict must be the
// dense check's, sample by sample through ClearanceMap::dynamic_distance, on worlds with fast
// obstacles (up to 3 m/s per axis), the range cut on, edges crossing the prediction horizon, edges
// backward in time and thresholds from 0.1 m to beyond the cell size; many edges pass within a few
// centimetres of their threshold, so a wrong skip would show.
TEST(ClearanceMap, DynamicEdgeCheckThatSkipsSamplesGivesTheDenseVerdict) {
  Rng rng(21);
  int clear = 0, blocked = 0, near_threshold = 0;
  for (int world = 0; world < 12; ++world) {
    std::vector<Vec3> dyn, vel;
    const double speed = world % 3 == 0 ? 0.3 : (world % 3 == 1 ? 1.5 : 3.0);
    test::MovingClusters(rng, 4 + world, 12, Vec3(-8, -8, 0), Vec3(8, 8, 3), speed, &dyn, &vel);
    ClearanceOptions opt;
    opt.free_beyond_range = world % 2 == 0;
    const ClearanceMap map({}, dyn, vel, 0.0, Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), 1.0), opt);
    EdgeCheckOptions edge;
    if (world % 4 == 3) edge.step_m = 0.05;
    for (int i = 0; i < 400; ++i) {
      const Vec3 a{rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(0, 3)};
      const Vec3 b = a + Vec3{rng.normal(0, 1.5), rng.normal(0, 1.5), rng.normal(0, 0.5)};
      const double ta = rng.uniform(-1, 9);
      const double tb = ta + (i % 10 == 0 ? -1.0 : 1.0) * rng.uniform(0.05, 2.5);
      const int n = EdgeSampleCount(a, ta, b, tb, edge);
      double dense = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k) {
        const double s = static_cast<double>(k) / (n - 1);
        dense = std::min(dense, map.dynamic_distance(a + s * (b - a), ta + s * (tb - ta)));
      }
      for (double thr : {0.1, 0.5, 0.9, 1.7, 2.0, 2.5}) {
        const bool got = map.edge_is_clear(a, ta, b, tb, thr, edge, ClearanceTerms::kDynamicOnly);
        ASSERT_EQ(got, dense >= thr) << "world " << world << " edge " << i << " threshold " << thr;
        (got ? clear : blocked) += 1;
        near_threshold += std::abs(dense - thr) < 0.05 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(clear, 3000);
  EXPECT_GT(blocked, 3000);
  EXPECT_GT(near_threshold, 200);
}

TEST(ClearanceMap, DefaultMapIsFreeEverywhere) {
  const ClearanceMap map;
  EXPECT_TRUE(std::isinf(map.clearance(Vec3(1, 2, 3), 0.0)));
  EXPECT_TRUE(map.edge_is_clear(Vec3(0, 0, 0), 0, Vec3(1, 0, 0), 1, 1.0));
}

}  // namespace
}  // namespace spot

namespace spot {
namespace {

TEST(ClearanceMap, CappedQueriesAreExactBelowTheCapAndEqualToItAbove) {
  Rng rng(9);
  const World w = RandomWorld(rng);
  ClearanceOptions opt;
  opt.free_beyond_range = false;
  const ClearanceMap map(w.stat, w.dyn, w.vel, 0.0, Vec3::Zero(), opt);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 q{rng.uniform(-7, 7), rng.uniform(-7, 7), rng.uniform(-0.5, 3.5)};
    const double t = rng.uniform(-1, 10);
    const double cap = rng.uniform(0.05, 1.9);
    const double oracle = OracleClearance(w, q, t);
    ASSERT_EQ(map.clearance_capped(q, t, cap), std::min(oracle, cap));
    ASSERT_EQ(map.static_index().distance_within(q, cap), std::min(test::BruteDistance(w.stat, q), cap));
  }
}

}  // namespace
}  // namespace spot
