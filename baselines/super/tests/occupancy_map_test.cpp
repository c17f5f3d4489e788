// Occupancy map of the SUPER baseline against brute force: a supersampled ray march is the oracle
// of the DDA traversal and of the cell states after a scripted scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "spot/core/rng.hpp"
#include "spot/super/occupancy_map.hpp"

namespace spot::super {
namespace {

Index3 CellOf(const Vec3& p, const Vec3& origin, double res) {
  return {static_cast<int>(std::floor((p.x() - origin.x()) / res)),
          static_cast<int>(std::floor((p.y() - origin.y()) / res)),
          static_cast<int>(std::floor((p.z() - origin.z()) / res))};
}

// Cells of segment a-b by dense sampling (step 1e-5 m), in order, without repeats.
std::vector<Index3> MarchCells(const Vec3& a, const Vec3& b, const Vec3& origin, double res) {
  std::vector<Index3> out;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 1e-5)));
  for (int i = 0; i <= n; ++i) {
    const Index3 c = CellOf(a + (b - a) * (double(i) / n), origin, res);
    if (out.empty() || out.back() != c) out.push_back(c);
  }
  return out;
}

TEST(OccupancyMap, TraverseSegmentMatchesSupersampledMarch) {
  Rng rng(7);
  const Vec3 origin(-1.0, -2.0, 0.0);
  for (int trial = 0; trial < 30; ++trial) {
    const Vec3 a{rng.uniform(-1, 3), rng.uniform(-2, 2), rng.uniform(0, 2)};
    const Vec3 b{rng.uniform(-1, 3), rng.uniform(-2, 2), rng.uniform(0, 2)};
    std::vector<Index3> dda;
    TraverseSegment(a, b, origin, 0.1, [&](const Index3& c) { dda.push_back(c); return true; });
    // Every sampled cell is visited, in the same order...
    const std::vector<Index3> march = MarchCells(a, b, origin, 0.1);
    std::size_t k = 0;
    for (const Index3& c : dda)
      if (k < march.size() && c == march[k]) ++k;
    EXPECT_EQ(k, march.size()) << "segment " << trial;
    // ...and any extra cell is one the segment really touches (a corner crossed within the
    // sampling step), reached through a shared face.
    for (std::size_t i = 0; i < dda.size(); ++i) {
      if (i > 0) {
        const int steps = std::abs(dda[i][0] - dda[i - 1][0]) + std::abs(dda[i][1] - dda[i - 1][1]) +
                          std::abs(dda[i][2] - dda[i - 1][2]);
        EXPECT_EQ(steps, 1);
      }
      double lo = 0.0, hi = 1.0;
      for (int ax = 0; ax < 3; ++ax) {
        const double c0 = origin[ax] + 0.1 * dda[i][ax] - 1e-9, c1 = c0 + 0.1 + 2e-9;
        const double d = b[ax] - a[ax];
        if (std::abs(d) < 1e-15) {
          if (a[ax] < c0 || a[ax] > c1) hi = -1.0;
          continue;
        }
        double t0 = (c0 - a[ax]) / d, t1 = (c1 - a[ax]) / d;
        if (t0 > t1) std::swap(t0, t1);
        lo = std::max(lo, t0);
        hi = std::min(hi, t1);
      }
      EXPECT_LE(lo, hi) << "cell " << i << " of segment " << trial << " is not touched";
    }
    EXPECT_LE(dda.size(), march.size() + 3);
  }
}

// The scan's own walk (OccupancyMap::cast) against the reference walk (TraverseSegment): every
// cell's value after one scan equals what counting the reference walk's cells gives, hits winning
// (n * l_hit) over pass-throughs (m * l_miss), a hit ray stopping at its return's cell as index_of
// rounds it. Rays start inside and outside the map and leave it on every side; a third of the
// returns lie within a few ulps of cell boundaries, where (p - o) / res and (p - o) * (1 / res) may round apart.
TEST(OccupancyMap, CastCountsTheCellsOfTheReferenceWalk) {
  Rng rng(11);
  const double range = 6.0;
  int compared = 0, rays = 0;
  for (int scan = 0; scan < 16; ++scan) {
    const Aabb extent{Vec3(-1.0, -0.5, 0.0), Vec3(2.0, 1.5, 1.2)};
    OccupancyMap map(extent);
    const Vec3 o = map.origin();
    const double res = map.resolution();
    const Index3 dims = map.dims();
    const Vec3 origin = scan % 4 == 3 ? Vec3(rng.uniform(-3, 4), rng.uniform(-2, 3), rng.uniform(-1, 2.5))
                                      : Vec3(rng.uniform(-0.9, 1.9), rng.uniform(-0.4, 1.4), rng.uniform(0.1, 1.1));
    std::vector<Vec3> hits, free_rays;
    for (int i = 0; i < 120; ++i) {
      Vec3 p{rng.uniform(-2, 3), rng.uniform(-1.5, 2.5), rng.uniform(-1, 2.2)};
      if (i % 3 == 0)
        for (int k = 0; k < 3; ++k) {
          // On a boundary, then a few ulps to either side.
          p[k] = o[k] + res * std::round((p[k] - o[k]) / res);
          const int ulps = static_cast<int>(std::floor(rng.uniform(-3.0, 4.0)));
          for (int u = 0; u < std::abs(ulps); ++u) p[k] = std::nextafter(p[k], ulps > 0 ? 10.0 : -10.0);
        }
      (i % 5 == 4 ? free_rays : hits).push_back(p);
    }
    map.integrate_scan(origin, hits, free_rays);
    const std::size_t n = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    std::vector<int> hit_n(n, 0), miss_n(n, 0);
    auto flat = [&](const Index3& c) { return (static_cast<std::size_t>(c[2]) * dims[1] + c[1]) * dims[0] + c[0]; };
    auto walk = [&](const Vec3& a, const Vec3& b, bool stop_at_b) {
      ++rays;
      const Index3 end = map.index_of(b);
      TraverseSegment(a, b, o, res, [&](const Index3& c) {
        if (stop_at_b && c == end) return false;
        if (map.in_map(c)) ++miss_n[flat(c)];
        return true;
      });
    };
    for (const Vec3& h : hits) {
      const Vec3 d = h - origin;
      if (d.norm() <= range) {
        if (map.in_map(map.index_of(h))) ++hit_n[flat(map.index_of(h))];
        walk(origin, h, true);
      } else {
        walk(origin, origin + d * (range / d.norm()), false);
      }
    }
    for (const Vec3& e : free_rays) {
      const Vec3 d = e - origin;
      walk(origin, d.norm() > range ? Vec3(origin + d * (range / d.norm())) : e, false);
    }
    const OccupancyMapOptions& mo = map.options();
    auto logit = [](double p) { return std::log(p / (1.0 - p)); };
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x) {
          const Index3 c{x, y, z};
          const std::size_t i = flat(c);
          if (hit_n[i] == 0 && miss_n[i] == 0) {
            ASSERT_EQ(map.state(c), CellState::kUnknown) << x << " " << y << " " << z;
            continue;
          }
          const double delta = hit_n[i] > 0 ? logit(mo.p_hit) * hit_n[i] : logit(mo.p_miss) * miss_n[i];
          const float expected = static_cast<float>(std::clamp(delta, logit(mo.p_min), logit(mo.p_max)));
          ASSERT_EQ(map.log_odds(c), expected) << "scan " << scan << " cell " << x << " " << y << " " << z;
          ++compared;
        }
  }
  EXPECT_GT(compared, 2000);
  EXPECT_EQ(rays, 16 * 120);
}

TEST(OccupancyMap, ScanClearsCellsAlongRaysAndOccupiesHitCells) {
  const Aabb extent{Vec3(0, 0, 0), Vec3(4, 4, 2)};
  OccupancyMap map(extent);
  const Vec3 origin(2.03, 1.97, 1.01);
  Rng rng(3);
  std::vector<Vec3> hits;
  for (int i = 0; i < 60; ++i) hits.push_back(Vec3{rng.uniform(0.05, 3.95), rng.uniform(0.05, 3.95), rng.uniform(0.05, 1.95)});
  map.integrate_scan(origin, hits);
  // Brute force: hit cells are occupied; cells a ray passes before its own hit cell are free unless
  // some ray ends in them; every other cell is unknown.
  std::set<Index3> hit_cells, ray_cells;
  for (const Vec3& h : hits) hit_cells.insert(map.index_of(h));
  for (const Vec3& h : hits) {
    const std::vector<Index3> cells = MarchCells(origin, h, map.origin(), map.resolution());
    for (std::size_t k = 0; k + 1 < cells.size(); ++k) ray_cells.insert(cells[k]);
  }
  int free = 0, occupied = 0;
  for (int z = 0; z < map.dims()[2]; ++z)
    for (int y = 0; y < map.dims()[1]; ++y)
      for (int x = 0; x < map.dims()[0]; ++x) {
        const Index3 c = {x, y, z};
        CellState expected = CellState::kUnknown;
        if (hit_cells.count(c)) expected = CellState::kOccupied;
        else if (ray_cells.count(c)) expected = CellState::kFree;
        ASSERT_EQ(map.state(c), expected) << x << " " << y << " " << z;
        free += expected == CellState::kFree;
        occupied += expected == CellState::kOccupied;
      }
  EXPECT_GT(free, 500);
  EXPECT_EQ(occupied, static_cast<int>(hit_cells.size()));
}

TEST(OccupancyMap, InflationMatchesBruteForceOverOccupiedCells) {
  const Aabb extent{Vec3(0, 0, 0), Vec3(3, 3, 1.5)};
  OccupancyMapOptions opt;
  opt.inflation_radius_m = 0.25;
  OccupancyMap map(extent, opt);
  Rng rng(11);
  std::vector<Vec3> hits;
  for (int i = 0; i < 25; ++i) hits.push_back(Vec3{rng.uniform(0.1, 2.9), rng.uniform(0.1, 2.9), rng.uniform(0.1, 1.4)});
  map.integrate_scan(Vec3(1.5, 1.5, 0.75), hits);
  // A second scan from elsewhere clears some of them again (the counters must follow).
  std::vector<Vec3> far;
  for (std::size_t i = 0; i < hits.size(); i += 2) far.push_back(hits[i] + (hits[i] - Vec3(0.2, 0.2, 0.7)).normalized() * 2.0);
  map.integrate_scan(Vec3(0.2, 0.2, 0.7), far);
  std::vector<Index3> occ;
  for (int z = 0; z < map.dims()[2]; ++z)
    for (int y = 0; y < map.dims()[1]; ++y)
      for (int x = 0; x < map.dims()[0]; ++x)
        if (map.state({x, y, z}) == CellState::kOccupied) occ.push_back({x, y, z});
  ASSERT_FALSE(occ.empty());
  for (int z = 0; z < map.dims()[2]; ++z)
    for (int y = 0; y < map.dims()[1]; ++y)
      for (int x = 0; x < map.dims()[0]; ++x) {
        bool near = false;
        for (const Index3& o : occ)
          near = near || (map.center_of({x, y, z}) - map.center_of(o)).norm() <= opt.inflation_radius_m + 1e-9;
        ASSERT_EQ(map.inflated({x, y, z}), near) << x << " " << y << " " << z;
      }
}

TEST(OccupancyMap, MovedObstacleIsClearedByALaterRayThroughIt) {
  OccupancyMap map(Aabb{Vec3(0, 0, 0), Vec3(5, 1, 1)});
  const Vec3 origin(0.05, 0.55, 0.55);
  const Vec3 first(2.05, 0.55, 0.55);
  map.integrate_scan(origin, {first});
  ASSERT_EQ(map.state_at(first), CellState::kOccupied);
  // The obstacle has moved on: the next ray passes through its old cell.
  map.integrate_scan(origin, {Vec3(4.05, 0.55, 0.55)});
  EXPECT_EQ(map.state_at(first), CellState::kFree);
  EXPECT_EQ(map.state_at(Vec3(4.05, 0.55, 0.55)), CellState::kOccupied);
  EXPECT_FALSE(map.inflated(map.index_of(first)));
}

TEST(OccupancyMap, RepeatedHitsNeedSeveralClearingScans) {
  OccupancyMap map(Aabb{Vec3(0, 0, 0), Vec3(5, 1, 1)});
  const Vec3 origin(0.05, 0.55, 0.55), obstacle(2.05, 0.55, 0.55), beyond(4.05, 0.55, 0.55);
  for (int i = 0; i < 10; ++i) map.integrate_scan(origin, {obstacle});
  // Saturated at logit(0.97): clearing scans subtract logit(0.35) each until below logit(0.70).
  const double l_max = std::log(0.97 / 0.03), l_miss = std::log(0.35 / 0.65), l_occ = std::log(0.7 / 0.3);
  const int expected = static_cast<int>(std::floor((l_max - l_occ) / -l_miss)) + 1;
  int scans = 0;
  while (map.state_at(obstacle) == CellState::kOccupied && scans < 20) {
    map.integrate_scan(origin, {beyond});
    ++scans;
  }
  EXPECT_EQ(scans, expected);
}

// ROG-Map's cache weights a scan's update by its ray count: n returns in a cell add n * l_hit, m
// rays through a cell (and no return) add m * l_miss. Without the weighting, known-free space
// (clamped at logit(0.12)) needs four scans of returns to turn occupied, so the leading face of a
// moving obstacle, which sits in a 0.1 m cell for about one scan, was never mapped.
TEST(OccupancyMap, ScanUpdateIsWeightedByTheNumberOfRaysPerCell) {
  const double l_hit = std::log(0.7 / 0.3), l_miss = std::log(0.35 / 0.65), l_min = std::log(0.12 / 0.88);
  const Aabb extent{Vec3(0, 0, 0), Vec3(5, 1, 1)};
  const Vec3 origin(0.05, 0.55, 0.55);
  // Three rays in one scan through the cells of x in [0.1, 2.0), ending in the cell at x = 2.05.
  const std::vector<Vec3> three = {Vec3(2.02, 0.55, 0.55), Vec3(2.05, 0.55, 0.55), Vec3(2.08, 0.55, 0.55)};
  const Vec3 crossed(1.05, 0.55, 0.55), face(3.05, 0.55, 0.55);
  OccupancyMap map(extent);
  map.integrate_scan(origin, three);
  EXPECT_NEAR(map.log_odds(map.index_of(crossed)), 3 * l_miss, 1e-5);
  EXPECT_NEAR(map.log_odds(map.index_of(Vec3(2.05, 0.55, 0.55))), 3 * l_hit, 1e-5);
  // The face cell is seen free for a few scans (clamped at l_min), then four returns of one scan
  // end in it: l_min + 4 l_hit >= logit(0.7), occupied at once.
  for (int i = 0; i < 4; ++i) map.integrate_scan(origin, {Vec3(4.55, 0.55, 0.55)});
  ASSERT_NEAR(map.log_odds(map.index_of(face)), l_min, 1e-5);
  const std::vector<Vec3> four = {Vec3(3.01, 0.55, 0.55), Vec3(3.04, 0.53, 0.55), Vec3(3.07, 0.57, 0.55),
                                  Vec3(3.09, 0.55, 0.56)};
  map.integrate_scan(origin, four);
  EXPECT_NEAR(map.log_odds(map.index_of(face)), l_min + 4 * l_hit, 1e-5);
  EXPECT_EQ(map.state_at(face), CellState::kOccupied);
  EXPECT_TRUE(map.inflated(map.index_of(face)));
  // The unweighted model (one l_hit per scan) leaves the same face free.
  OccupancyMapOptions unweighted;
  unweighted.weight_by_ray_count = false;
  OccupancyMap old_map(extent, unweighted);
  for (int i = 0; i < 4; ++i) old_map.integrate_scan(origin, {Vec3(4.55, 0.55, 0.55)});
  old_map.integrate_scan(origin, four);
  EXPECT_EQ(old_map.state_at(face), CellState::kFree);
}

TEST(OccupancyMap, UnknownBoundaryPointsSeparateKnownFreeFromUnknown) {
  OccupancyMap map(Aabb{Vec3(0, 0, 0), Vec3(2, 2, 1)});
  // One ray along x at y = z = 0.55: a tube of free cells in an unknown grid.
  map.integrate_scan(Vec3(0.05, 0.55, 0.55), {}, {Vec3(1.95, 0.55, 0.55)});
  const std::vector<Vec3> pts = map.occupied_and_unknown_boundary_centers(Aabb{Vec3(0, 0, 0), Vec3(2, 2, 1)});
  // Every unknown cell 6-adjacent to the tube is there, and no unknown cell far from it.
  for (const Vec3& p : pts) {
    ASSERT_EQ(map.state_at(p), CellState::kUnknown);
    const Index3 c = map.index_of(p);
    const bool touches_tube = (std::abs(c[1] - 5) + std::abs(c[2] - 5) == 1);
    const bool at_edge = c[0] == 0 || c[1] == 0 || c[2] == 0 || c[0] == map.dims()[0] - 1 ||
                         c[1] == map.dims()[1] - 1 || c[2] == map.dims()[2] - 1;
    EXPECT_TRUE(touches_tube || at_edge);
  }
  EXPECT_GE(pts.size(), 4u * 19u);
}

// The boundary rule from the public cell states (the oracle): occupied cells, and unknown cells
// with a seen 6-neighbour or the map edge beside them, unless known-free cells lie within four
// cells both below and above (a gap between two lidar beams).
bool OracleBoundary(const OccupancyMap& m, const Index3& c) {
  const CellState s = m.state(c);
  if (s != CellState::kUnknown) return s == CellState::kOccupied;
  auto free_at = [&](int dz) {
    const Index3 n = {c[0], c[1], c[2] + dz};
    return m.in_map(n) && m.state(n) == CellState::kFree;
  };
  bool below = false, above = false;
  for (int dz = 1; dz <= 4; ++dz) {
    below = below || free_at(-dz);
    above = above || free_at(dz);
  }
  if (below && above) return false;
  const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& o : d) {
    const Index3 n = {c[0] + o[0], c[1] + o[1], c[2] + o[2]};
    if (!m.in_map(n) || m.state(n) != CellState::kUnknown) return true;
  }
  return false;
}

std::vector<Vec3> OracleBoundaryCenters(const OccupancyMap& m, const Aabb& box) {
  std::vector<Vec3> out;
  const Index3 lo = m.index_of(box.lo), hi = m.index_of(box.hi);
  for (int z = std::max(0, lo[2]); z <= std::min(m.dims()[2] - 1, hi[2]); ++z)
    for (int y = std::max(0, lo[1]); y <= std::min(m.dims()[1] - 1, hi[1]); ++y)
      for (int x = std::max(0, lo[0]); x <= std::min(m.dims()[0] - 1, hi[0]); ++x)
        if (OracleBoundary(m, {x, y, z})) out.push_back(m.center_of({x, y, z}));
  return out;
}

// One scan of 400 random rays from origin: a return where a ray meets the ball of 0.5 m around
// obstacle within 2.5 m, else a free beam of 2.5 m.
void ScanPastBall(Rng& rng, const Vec3& origin, const Vec3& obstacle, OccupancyMap* map) {
  std::vector<Vec3> hits, free_rays;
  for (int k = 0; k < 400; ++k) {
    const Vec3 u = (Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.4, 0.4))).normalized();
    const Vec3 w = origin - obstacle;
    const double b = u.dot(w), disc = b * b - (w.squaredNorm() - 0.25);
    const double t = disc >= 0 ? -b - std::sqrt(disc) : -1.0;
    if (t > 0 && t < 2.5) hits.push_back(origin + t * u);
    else free_rays.push_back(origin + 2.5 * u);
  }
  map->integrate_scan(origin, hits, free_rays);
}

// The verdicts kept between calls (until the map changes) give the oracle's cells, in its order,
// for overlapping boxes asked again and again while an obstacle moves, scans fuse and the body
// volume is cleared: a kept verdict that outlived a change of the map would show here.
TEST(OccupancyMap, BoundaryCentersOfOverlappingBoxesEqualTheOracleAcrossScans) {
  const Aabb extent{Vec3(-3, -3, 0), Vec3(3, 3, 2)};
  OccupancyMap map(extent);
  Rng rng(77);
  int reported = 0;
  for (int scan = 0; scan < 12; ++scan) {
    const Vec3 origin(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.6, 1.4));
    const Vec3 obstacle(-2.0 + 0.35 * scan, rng.uniform(-1.5, 1.5), 1.0);
    ScanPastBall(rng, origin, obstacle, &map);
    if (scan % 3 == 1) map.clear_sphere(origin, 0.3);
    for (int q = 0; q < 6; ++q) {
      // Boxes from the origin toward a random point (as the line-of-sight test grows them), each
      // asked twice.
      const Vec3 to = origin + Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-0.8, 0.8));
      Aabb box;
      box.lo = origin.cwiseMin(to).array() - 0.4;
      box.hi = origin.cwiseMax(to).array() + 0.4;
      const std::vector<Vec3> expected = OracleBoundaryCenters(map, box);
      ASSERT_EQ(map.occupied_and_unknown_boundary_centers(box), expected) << "scan " << scan << " box " << q;
      ASSERT_EQ(map.occupied_and_unknown_boundary_centers(box), expected) << "scan " << scan << " box " << q;
      reported += static_cast<int>(expected.size());
    }
  }
  EXPECT_GT(reported, 1000);
}

// occupied_centers against a cell-by-cell oracle (state() in the box's z, y, x order) while a
// ball moves through the map (cells turn occupied and back, so the inflation counters that let the
// scan skip runs of eight cells go up and down), over boxes of every width, some past the map.
TEST(OccupancyMap, OccupiedCentersEqualTheOracleAcrossScans) {
  const Aabb extent{Vec3(-3, -3, 0), Vec3(3, 3, 2)};
  OccupancyMap map(extent);
  Rng rng(78);
  int reported = 0;
  for (int scan = 0; scan < 12; ++scan) {
    const Vec3 origin(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.6, 1.4));
    const Vec3 obstacle(-2.0 + 0.35 * scan, rng.uniform(-1.5, 1.5), 1.0);
    ScanPastBall(rng, origin, obstacle, &map);
    for (int q = 0; q < 16; ++q) {
      const Vec3 c(rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5), rng.uniform(-0.5, 2.5));
      const Vec3 half(q < 8 ? rng.uniform(0.0, 0.5) : rng.uniform(0.5, 3.0), rng.uniform(0.0, 2.0), rng.uniform(0.0, 1.0));
      const Aabb box{c - half, c + half};
      std::vector<Vec3> expected;
      const Index3 lo = map.index_of(box.lo), hi = map.index_of(box.hi);
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int x = lo[0]; x <= hi[0]; ++x)
            if (map.state({x, y, z}) == CellState::kOccupied) expected.push_back(map.center_of({x, y, z}));
      ASSERT_EQ(map.occupied_centers(box), expected) << "scan " << scan << " box " << q;
      reported += static_cast<int>(expected.size());
    }
  }
  EXPECT_GT(reported, 50);
}

}  // namespace
}  // namespace spot::super
