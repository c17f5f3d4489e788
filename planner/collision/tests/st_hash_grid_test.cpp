#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "spot/collision/st_hash_grid.hpp"
#include "test_clouds.hpp"

namespace spot {
namespace {

// Oracle for Alg. 2: the exact distance to the points propagated to the nearest (clamped) bin.
double OracleDistance(const std::vector<Vec3>& p, const std::vector<Vec3>& v, double t0,
                      const StHashGridOptions& o, const Vec3& q, double t) {
  const int last = static_cast<int>(std::lround(o.horizon_s / o.time_bin_s));
  int k = static_cast<int>(std::lround((t - t0) / o.time_bin_s));
  k = std::clamp(k, 0, last);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    best = std::min(best, (p[i] + v[i] * (k * o.time_bin_s) - q).norm());
  }
  return best;
}

void CheckAgainstBruteForce(std::int64_t max_dense_cells, std::uint64_t seed) {
  Rng rng(seed);
  StHashGridOptions opt;
  opt.max_dense_cells_per_bin = max_dense_cells;
  for (int world = 0; world < 6; ++world) {
    std::vector<Vec3> pts, vel;
    // Straddle the origin so that negative coordinates and the floor/truncation boundary are hit.
    test::MovingClusters(rng, 4 + world * 5, 25, Vec3(-7, -7, -3), Vec3(5, 5, 3), 1.0, &pts, &vel);
    const double t0 = rng.uniform(-3.0, 20.0);
    StHashGrid grid;
    grid.build(pts, vel, t0, opt);
    ASSERT_EQ(grid.num_bins(), 81);
    if (max_dense_cells == 0) {
      ASSERT_EQ(grid.num_sparse_bins(), grid.num_bins());
    }
    if (max_dense_cells > 1000) {
      ASSERT_EQ(grid.num_sparse_bins(), 0);
    }
    int exact = 0, far = 0;
    for (int i = 0; i < 1500; ++i) {
      Vec3 q;
      if (i % 3 == 0) {
        // Near a point (exact regime), including points that moved to negative coordinates.
        const std::size_t j = rng.uniform_int(pts.size());
        const double dt = rng.uniform(0, 8);
        q = pts[j] + vel[j] * dt + Vec3{rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1)};
      } else {
        for (int a = 0; a < 3; ++a) q[a] = rng.uniform(-12, 10);
      }
      // Times before t0 and beyond the horizon exercise the clamping of NearestBin.
      const double t = t0 + rng.uniform(-2.0, 11.0);
      const double oracle = OracleDistance(pts, vel, t0, opt, q, t);
      const StGridHit hit = grid.query(q, t);
      if (oracle < opt.cell_size_m) {
        ++exact;
        ASSERT_TRUE(hit.exact);
        ASSERT_NEAR(hit.distance_m, oracle, 1e-12) << "q=" << q.transpose() << " t=" << t;
        ASSERT_NEAR((hit.point - q).norm(), hit.distance_m, 1e-12);
      } else {
        ++far;
        ASSERT_FALSE(hit.exact);
        ASSERT_GE(hit.distance_m, opt.cell_size_m);
        ASSERT_LE(hit.distance_m, oracle);  // a lower bound, never an overestimate
      }
      ASSERT_EQ(grid.distance(q, t), hit.distance_m);
    }
    EXPECT_GT(exact, 100);
    EXPECT_GT(far, 100);
  }
}

TEST(StHashGrid, DenseGridMatchesBruteForceBelowCellSizeAndSaturatesAbove) {
  CheckAgainstBruteForce(StHashGridOptions{}.max_dense_cells_per_bin, 11);
}

TEST(StHashGrid, SparseFallbackMatchesBruteForceBelowCellSizeAndSaturatesAbove) {
  CheckAgainstBruteForce(0, 12);
}

TEST(StHashGrid, QueriesAcrossTheOriginAndAtNegativeCoordinatesAreExact) {
  // Cells are floor(x / c): cell -1 is [-2, 0), cell 0 is [0, 2); points and queries on both sides.
  StHashGrid grid;
  grid.build({Vec3(-0.1, -0.1, -0.1)}, {Vec3::Zero()}, 0.0);
  EXPECT_NEAR(grid.distance(Vec3(-1.9, -0.1, -0.1), 0.0), 1.8, 1e-12);
  EXPECT_NEAR(grid.distance(Vec3(-0.1, -2.05, -0.1), 0.0), 1.95, 1e-12);
  EXPECT_NEAR(grid.distance(Vec3(1.5, -0.1, -0.1), 0.0), 1.6, 1e-12);
  StHashGrid far;
  far.build({Vec3(-4.2, 0.5, 0.5)}, {Vec3::Zero()}, 0.0);
  EXPECT_NEAR(far.distance(Vec3(-2.3, 0.5, 0.5), 0.0), 1.9, 1e-12);
}

TEST(StHashGrid, AQueryBuildsOnlyItsBinAndLazyBinsEqualPreparedOnes) {
  Rng rng(11);
  std::vector<Vec3> pts, vel;
  test::MovingClusters(rng, 12, 25, Vec3(-7, -7, -3), Vec3(5, 5, 3), 1.0, &pts, &vel);
  StHashGrid lazy, eager;
  lazy.build(pts, vel, 1.0);
  eager.build(pts, vel, 1.0);
  EXPECT_EQ(lazy.num_built_bins(), 0);
  eager.prepare_all_bins();
  EXPECT_EQ(eager.num_built_bins(), eager.num_bins());
  const Vec3 q0(0.3, -0.2, 0.1);
  lazy.query(q0, 1.0 + 2.0);  // bin 20
  EXPECT_EQ(lazy.num_built_bins(), 1);
  for (int i = 0; i < 400; ++i) {
    const Vec3 q(rng.uniform(-8, 6), rng.uniform(-8, 6), rng.uniform(-4, 4));
    const double t = rng.uniform(0.0, 10.0);
    const StGridHit a = lazy.query(q, t), b = eager.query(q, t);
    ASSERT_EQ(a.distance_m, b.distance_m);
    ASSERT_EQ(a.bin, b.bin);
    ASSERT_EQ(a.exact, b.exact);
  }
}

// Cold bins answered by a full scan give the grid's distances bit for bit (and the oracle's).
TEST(StHashGrid, ColdBinScansEqualTheBuiltGridAndTheOracle) {
  Rng rng(17);
  std::vector<Vec3> pts, vel;
  test::MovingClusters(rng, 12, 25, Vec3(-7, -7, -3), Vec3(5, 5, 3), 1.0, &pts, &vel);
  StHashGridOptions scan_opt;
  scan_opt.scan_queries_before_build = 24;
  StHashGrid scanned, built;
  scanned.build(pts, vel, 1.0, scan_opt);
  built.build(pts, vel, 1.0);
  for (int i = 0; i < 4000; ++i) {
    const Vec3 q(rng.uniform(-8, 6), rng.uniform(-8, 6), rng.uniform(-4, 4));
    const double t = rng.uniform(0.0, 10.0);
    const double cap = i % 3 == 0 ? rng.uniform(0.2, 3.0) : std::numeric_limits<double>::infinity();
    const StGridHit a = scanned.query(q, t, cap), b = built.query(q, t, cap);
    ASSERT_EQ(a.distance_m, b.distance_m) << i;
    ASSERT_EQ(a.bin, b.bin);
    ASSERT_EQ(a.exact, b.exact);
    if (a.exact) {
      ASSERT_EQ(a.point, b.point);
    }
    if (cap > 2.0) {
      const double d = OracleDistance(pts, vel, 1.0, scan_opt, q, t);
      ASSERT_NEAR(a.distance_m, std::min(d, scan_opt.cell_size_m), 1e-12);
    }
  }
  // About 50 queries per bin: the bins passed their 24 scans and were built.
  EXPECT_GT(scanned.num_built_bins(), 0);
  StHashGrid cold;
  cold.build(pts, vel, 1.0, scan_opt);
  for (int i = 0; i < 24; ++i) cold.query(Vec3(0.1 * i, 0, 0), 2.0);
  EXPECT_EQ(cold.num_built_bins(), 0);
  cold.query(Vec3(0, 0, 0), 2.0);
  EXPECT_EQ(cold.num_built_bins(), 1);
}

// A cold scan skips runs of input points by their swept boxes; a run holding a non-finite position
// or velocity has no box and is always scanned, and its finite points still count. Against the
// oracle over the finite points, with the non-finite ones placed inside runs of near points.
TEST(StHashGrid, ColdScanWithNonFinitePointsEqualsTheOracleOfTheFiniteOnes) {
  Rng rng(29);
  std::vector<Vec3> pts, vel;
  test::MovingClusters(rng, 6, 25, Vec3(-5, -5, -2), Vec3(5, 5, 2), 1.0, &pts, &vel);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  pts[3] = Vec3(nan, 0, 0);    // run 0
  vel[40] = Vec3(0, inf, 0);   // run 2
  pts[77] = Vec3(0, 0, -inf);  // run 4
  std::vector<Vec3> finite_p, finite_v;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].allFinite() && vel[i].allFinite()) {
      finite_p.push_back(pts[i]);
      finite_v.push_back(vel[i]);
    }
  }
  StHashGridOptions opt;
  opt.scan_queries_before_build = 1 << 30;  // never build: every query is a cold scan
  StHashGrid grid;
  grid.build(pts, vel, 0.5, opt);
  for (int i = 0; i < 3000; ++i) {
    const Vec3 q(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-3, 3));
    const double t = rng.uniform(0.0, 9.0);
    const double d = OracleDistance(finite_p, finite_v, 0.5, opt, q, t);
    const StGridHit hit = grid.query(q, t);
    ASSERT_NEAR(hit.distance_m, std::min(d, opt.cell_size_m), 1e-12) << i;
  }
  EXPECT_EQ(grid.num_built_bins(), 0);
}

// With a cap the search radius is min(c, cap): exact below it, that value otherwise, in dense and
// sparse bins, at negative coordinates and for times outside the horizon.
TEST(StHashGrid, CappedQueriesAreExactBelowTheCapAndSaturateAtIt) {
  Rng rng(23);
  for (const std::int64_t max_dense : {StHashGridOptions{}.max_dense_cells_per_bin, std::int64_t{0}}) {
    StHashGridOptions opt;
    opt.max_dense_cells_per_bin = max_dense;
    std::vector<Vec3> pts, vel;
    test::MovingClusters(rng, 15, 25, Vec3(-9, -9, -3), Vec3(4, 4, 3), 1.0, &pts, &vel);
    const double t0 = rng.uniform(-3.0, 3.0);
    StHashGrid grid;
    grid.build(pts, vel, t0, opt);
    int exact = 0, capped = 0;
    for (int i = 0; i < 3000; ++i) {
      const std::size_t j = rng.uniform_int(pts.size());
      const Vec3 q = pts[j] + vel[j] * rng.uniform(0, 8) +
                     Vec3{rng.normal(0, 0.7), rng.normal(0, 0.7), rng.normal(0, 0.7)};
      const double t = t0 + rng.uniform(-2.0, 11.0);
      const double cap = rng.uniform(0.05, 2.5);
      const double radius = std::min(opt.cell_size_m, cap);
      const double oracle = OracleDistance(pts, vel, t0, opt, q, t);
      const StGridHit hit = grid.query(q, t, cap);
      if (oracle < radius - 1e-12) {
        ++exact;
        ASSERT_TRUE(hit.exact);
        ASSERT_NEAR(hit.distance_m, oracle, 1e-12);
      } else if (oracle > radius + 1e-12) {
        ++capped;
        ASSERT_FALSE(hit.exact);
        ASSERT_EQ(hit.distance_m, radius);
      }
      ASSERT_EQ(grid.distance_capped(q, t, cap), std::min(hit.distance_m, cap));
    }
    EXPECT_GT(exact, 300);
    EXPECT_GT(capped, 300);
  }
}

// The squared distance as the grid computes it: ((p + v dt) - q) per axis, then (dx^2 + dy^2) + dz^2.
double ExactDistance2(const Vec3& p, const Vec3& v, double dt, const Vec3& q) {
  const double dx = (p.x() + v.x() * dt) - q.x();
  const double dy = (p.y() + v.y() * dt) - q.y();
  const double dz = (p.z() + v.z() * dt) - q.z();
  return dx * dx + dy * dy + dz * dz;
}

// Checks a query against an exact scan of every point: the same distance bit for bit (the square
// root of the smallest squared distance below the radius, or the radius), and a nearest point
// that holds it.
void ExpectExactScan(const StHashGrid& grid, const std::vector<Vec3>& p, const std::vector<Vec3>& v,
                     const Vec3& q, double t, double cap) {
  const int k = grid.nearest_bin(t);
  const double dt = k * grid.options().time_bin_s;
  const double radius = std::min(grid.options().cell_size_m, cap);
  double best2 = radius * radius;
  for (std::size_t i = 0; i < p.size(); ++i) best2 = std::min(best2, ExactDistance2(p[i], v[i], dt, q));
  const StGridHit hit = grid.query(q, t, cap);
  if (best2 < radius * radius) {
    ASSERT_TRUE(hit.exact) << "q=" << q.transpose();
    ASSERT_EQ(hit.distance_m, std::sqrt(best2)) << "q=" << q.transpose();
    bool holds = false;
    for (std::size_t i = 0; i < p.size() && !holds; ++i) {
      holds = hit.point == p[i] + v[i] * dt && ExactDistance2(p[i], v[i], dt, q) == best2;
    }
    ASSERT_TRUE(holds) << "q=" << q.transpose();
  } else {
    ASSERT_FALSE(hit.exact) << "q=" << q.transpose();
    ASSERT_EQ(hit.distance_m, radius);
  }
}

// The screen of the built bins never drops a point: random clouds far from the origin (where
// float resolution is centimetres), points at distances equal below float resolution (shells of one
// double radius around a query, duplicates), points exactly at the search radius and one ulp
// inside it, non-finite points, and queries on cell faces, in dense and sparse bins, against an
// exact scan.
TEST(StHashGrid, BuiltBinsEqualAnExactScanAtFloatResolutionAndFarFromTheOrigin) {
  Rng rng(31);
  for (const Vec3& offset : {Vec3(0, 0, 0), Vec3(1e5, -3e4, 7.0), Vec3(-3e6, 2e6, -1e6)}) {
    for (const std::int64_t max_dense : {StHashGridOptions{}.max_dense_cells_per_bin, std::int64_t{0}}) {
      StHashGridOptions opt;
      opt.max_dense_cells_per_bin = max_dense;
      std::vector<Vec3> pts, vel;
      test::MovingClusters(rng, 12, 30, offset + Vec3(-6, -6, -2), offset + Vec3(6, 6, 2), 1.0, &pts, &vel);
      std::vector<Vec3> anchors;
      for (int a = 0; a < 25; ++a) {
        const Vec3 q = offset + Vec3(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-2, 2));
        anchors.push_back(q);
        const double r = rng.uniform(0.05, 1.9);
        for (int s = 0; s < 8; ++s) {  // one radius, eight directions: distances a few ulps apart
          const Vec3 u = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
          pts.push_back(q + r * u);
          vel.push_back(Vec3::Zero());
        }
        pts.push_back(pts.back());  // a duplicate: an exact tie
        vel.push_back(Vec3::Zero());
        const double c = opt.cell_size_m;
        pts.push_back(q + Vec3(0, c, 0));  // at the radius (not a hit), and one ulp inside it
        vel.push_back(Vec3::Zero());
        pts.push_back(q - Vec3(0, 0, std::nextafter(c, 0.0)));
        vel.push_back(Vec3::Zero());
      }
      // Non-finite points never win (and turn the screen off for the bin).
      const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
      pts.push_back(anchors[0] + Vec3(nan, 0, 0));
      vel.push_back(Vec3::Zero());
      pts.push_back(anchors[1]);
      vel.push_back(Vec3(0, inf, 0));
      pts.push_back(anchors[2] + Vec3(0, 0, -inf));
      vel.push_back(Vec3::Zero());
      StHashGrid grid;
      grid.build(pts, vel, 0.0, opt);
      for (int i = 0; i < 1500; ++i) {
        Vec3 q;
        if (i % 3 == 0) {
          q = anchors[rng.uniform_int(anchors.size())];
        } else if (i % 3 == 1) {
          const std::size_t j = rng.uniform_int(pts.size());
          q = pts[j] + vel[j] * rng.uniform(0, 8) + Vec3{rng.normal(0, 0.5), rng.normal(0, 0.5), rng.normal(0, 0.5)};
        } else {
          for (int a = 0; a < 3; ++a) q[a] = offset[a] + rng.uniform(-7, 7);
        }
        if (i % 5 == 0) q.x() = opt.cell_size_m * std::round(q.x() / opt.cell_size_m);  // on a cell face
        const double t = i % 3 == 0 ? 0.0 : rng.uniform(-1.0, 9.0);
        const double cap = i % 4 == 0 ? rng.uniform(0.1, 2.5) : std::numeric_limits<double>::infinity();
        ExpectExactScan(grid, pts, vel, q, t, cap);
      }
    }
  }
}

// The quantised screen never drops a point: per anchor, points whose distances from it differ by
// less than the quantisation unit (c / 8192) in random directions, so that their quantised order is
// often the reverse of the exact one (a margin that is too small drops the true nearest); a point
// just across a face of the anchor's cell with the nearest point of the other side a few units
// farther (a face gap that is too large drops it); points on the anchor's cell faces and on half
// units (where the quantisation rounds); anchors and
// queries on faces, on half units and one ulp off them; clouds near the cell clamp (|cell| close to
// 2^20, where the positions' rounding is largest) and across it (clamped cells turn the screen
// off); non-finite points and queries; dense and sparse bins, against an exact scan.
TEST(StHashGrid, QuantisedScreenKeepsPointsCloserThanItsResolution) {
  Rng rng(47);
  const double c = StHashGridOptions{}.cell_size_m, unit = c / 8192.0;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  // Moves x onto a feature of its cell: the lower face, one ulp below it, a half unit, one ulp
  // above a half unit, or leaves it.
  auto snap = [&](double x, int kind) {
    const double corner = c * std::floor(x / c), half = corner + (std::floor((x - corner) / unit) + 0.5) * unit;
    switch (kind % 5) {
      case 0: return corner;
      case 1: return std::nextafter(corner, -inf);
      case 2: return half;
      case 3: return std::nextafter(half, inf);
      default: return x;
    }
  };
  int exact = 0;
  const Vec3 offsets[] = {Vec3(0, 0, 0), Vec3(-37.0, 12.0, 3.0), Vec3(2.0e6, -2.09e6, 1.5e6), Vec3(2.09714e6, 0, 0)};
  for (int world = 0; world < 4; ++world) {
    const Vec3& offset = offsets[world];
    for (const std::int64_t max_dense : {StHashGridOptions{}.max_dense_cells_per_bin, std::int64_t{0}}) {
      StHashGridOptions opt;
      opt.max_dense_cells_per_bin = max_dense;
      std::vector<Vec3> pts, vel, anchors;
      for (int a = 0; a < 40; ++a) {
        Vec3 q = offset + Vec3(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-3, 3));
        for (int k = 0; k < 3; ++k) q[k] = snap(q[k], a + k);
        anchors.push_back(q);
        const double r = rng.uniform(0.01, 1.99);
        for (int s = 0; s < 6; ++s) {  // distances up to 1e-4 r apart: below the unit
          const Vec3 u = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
          pts.push_back(q + r * (1.0 + rng.uniform(0.0, 1e-4)) * u);
          vel.push_back(Vec3::Zero());
        }
        {  // just across the lower face along one axis, and a few units farther the other way
          const int k = a % 3;
          const double corner = c * std::floor(q[k] / c), gap = q[k] - corner;
          Vec3 p = q;
          p[k] = std::nextafter(corner, -inf);
          pts.push_back(p);
          p[k] = q[k] + gap + rng.uniform(0.0, 3.0) * unit;
          pts.push_back(p);
          vel.insert(vel.end(), 2, Vec3::Zero());
        }
        for (int s = 0; s < 3; ++s) {  // on faces and half units of the cells around the anchor
          Vec3 p = q + Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
          for (int k = 0; k < 3; ++k) p[k] = snap(p[k], s + k + a);
          pts.push_back(p);
          vel.push_back(Vec3(0, 0, s == 0 ? 0.25 : 0.0));  // one moving: other bins, other roundings
        }
      }
      if (world == 1) {  // non-finite points turn the screen off for every bin
        pts.push_back(anchors[0] + Vec3(nan, 0, 0));
        vel.push_back(Vec3::Zero());
        pts.push_back(anchors[1]);
        vel.push_back(Vec3(0, -inf, 0));
      }
      StHashGrid grid;
      grid.build(pts, vel, 0.0, opt);
      for (int i = 0; i < 1200; ++i) {
        Vec3 q = anchors[rng.uniform_int(anchors.size())];
        if (i % 4 == 1) {
          for (int k = 0; k < 3; ++k) q[k] = snap(q[k] + rng.normal(0, 0.7), i + k);
        } else if (i % 4 == 2) {
          const std::size_t j = rng.uniform_int(pts.size());
          q = pts[j] + Vec3{rng.normal(0, 0.01), rng.normal(0, 0.01), rng.normal(0, 0.01)};
        }
        if (i % 97 == 0) q[i % 3] = i % 2 ? nan : -inf;
        if (i % 89 == 0) q.x() += 3e6;  // a clamped query cell
        const double t = i % 3 == 0 ? 0.0 : rng.uniform(0.0, 8.0);
        const double cap = i % 5 == 0 ? rng.uniform(0.05, 2.5) : inf;
        ExpectExactScan(grid, pts, vel, q, t, cap);
        exact += grid.query(q, t, cap).exact ? 1 : 0;
      }
    }
  }
  EXPECT_GT(exact, 5000);
}

// Hash of the hits of queries with many exact ties (equal distances to different points).
std::uint64_t TieHash(std::int64_t max_dense_cells) {

  // A lattice of static points at 0.25 m (exactly representable), with every point twice (equal
  // positions, different indices) and a moving copy; queries at lattice points, edge midpoints and
  // cell corners: many points at exactly equal distances in different cells and blocks.
  std::vector<Vec3> pts, vel;
  for (int x = -12; x <= 12; ++x) {
    for (int y = -12; y <= 12; ++y) {
      for (int z = -4; z <= 4; ++z) {
        if ((x * 7 + y * 3 + z * 5) % 4 == 0) continue;  // holes, so that ties are not everywhere
        const Vec3 p(0.25 * x, 0.25 * y, 0.25 * z);
        pts.push_back(p);
        vel.push_back(Vec3::Zero());
        if ((x + y + z) % 5 == 0) {
          pts.push_back(p);
          vel.push_back(Vec3::Zero());
        }
        pts.push_back(p + Vec3(0.125, 0.0, 0.0));
        vel.push_back(Vec3(0.25, 0.0, 0.0));  // exactly on the lattice at bins 5, 10, ...
      }
    }
  }
  StHashGridOptions opt;
  opt.max_dense_cells_per_bin = max_dense_cells;
  StHashGrid grid;
  grid.build(pts, vel, 0.0, opt);
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    h = (h ^ u) * 1099511628211ull;
  };
  for (int x = -14; x <= 14; ++x) {
    for (int y = -14; y <= 14; ++y) {
      for (int z = -5; z <= 5; ++z) {
        for (const double t : {0.0, 0.5, 1.0}) {
          const Vec3 q(0.125 * x, 0.125 * y, 0.125 * z);
          const StGridHit hit = grid.query(q, t, x % 3 == 0 ? 0.3 : 100.0);
          mix(hit.distance_m);
          mix(hit.point.x());
          mix(hit.point.y());
          mix(hit.point.z());
        }
      }
    }
  }
  return h;
}

// Exact ties go to the point the earlier layout's scan kept (cells by box bound, then table
// order, then stored order): the hash was recorded with it (a1b41da), for dense and sparse bins.
TEST(StHashGrid, ExactTiesKeepTheRecordedScanOrder) {
  EXPECT_EQ(TieHash(StHashGridOptions{}.max_dense_cells_per_bin), 13172573979857102963ull);
  EXPECT_EQ(TieHash(0), 13172573979857102963ull);
}

TEST(StHashGrid, NearestBinRoundsAndClampsToTheHorizon) {
  StHashGrid grid;
  grid.build({Vec3(0, 0, 0)}, {Vec3(1, 0, 0)}, 10.0);
  EXPECT_EQ(grid.nearest_bin(10.0), 0);
  EXPECT_EQ(grid.nearest_bin(10.04), 0);
  EXPECT_EQ(grid.nearest_bin(10.06), 1);
  EXPECT_EQ(grid.nearest_bin(5.0), 0);
  EXPECT_EQ(grid.nearest_bin(18.0), 80);
  EXPECT_EQ(grid.nearest_bin(100.0), 80);
  EXPECT_EQ(grid.nearest_bin(std::nan("")), 0);
  // The point moves at 1 m/s: at t = 11 it is at x = 1; past the horizon it stays at x = 8.
  EXPECT_NEAR(grid.distance(Vec3(1, 0, 0), 11.0), 0.0, 1e-12);
  EXPECT_NEAR(grid.distance(Vec3(8, 0, 0), 30.0), 0.0, 1e-12);
}

TEST(StHashGrid, EmptyGridIsInfinitelyFarAndFarQueriesAreAtLeastTheCellSize) {
  StHashGrid empty;
  empty.build({}, {}, 0.0);
  EXPECT_TRUE(std::isinf(empty.distance(Vec3(0, 0, 0), 1.0)));
  StHashGrid one;
  one.build({Vec3(0, 0, 0)}, {Vec3::Zero()}, 0.0);
  EXPECT_EQ(one.distance(Vec3(50, 0, 0), 0.0), 2.0);
  EXPECT_EQ(one.distance(Vec3(2.0, 0, 0), 0.0), 2.0);  // exactly c: "at least c"
  EXPECT_EQ(one.max_speed_mps(), 0.0);
}

}  // namespace
}  // namespace spot
