// Spatio-temporal corridors: every polytope excludes static points and dynamic points at each of
// its window's sample times by the robot radius, contains its node pair, windows are short.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "spot/corridor/ellipsoid.hpp"
#include "spot/corridor/st_corridor.hpp"
#include "spot/corridor/vertices.hpp"
#include "test_util.hpp"

namespace spot {
namespace {

TEST(StCorridor, WindowPointsAreStaticOnceAndDynamicPerSample) {
  PointCloud cloud;
  cloud.stamp_s = 1.0;
  cloud.push_back(Vec3(1, 2, 3));
  cloud.push_back(Vec3(0, 0, 0), Vec3(1, 0, 0));
  const std::vector<Vec3> pts = WindowObstaclePoints(cloud, 2.0, 2.5, 0.2);
  ASSERT_EQ(pts.size(), 1u + 4u);  // t = 2.0, 2.2, 2.4, 2.5
  EXPECT_EQ(pts[0], Vec3(1, 2, 3));
  EXPECT_NEAR(pts[1].x(), 1.0, 1e-12);
  EXPECT_NEAR(pts[3].x(), 1.4, 1e-12);
  EXPECT_NEAR(pts[4].x(), 1.5, 1e-12);
}

// The window list cut to a box (st_corridor.cpp): the points BuildPolytope keeps ((p > lo - r) and
// (p < hi + r) on every axis) are those of the whole list, in the same order, and BuildPolytope's
// result is the same bit for bit; fast tracks that cross the box between its copies, tracks that
// touch it at one end only, static points on the grown box's faces, and a non-finite point.
TEST(StCorridor, WindowPointsCutToTheBoxKeepWhatBuildPolytopeKeeps) {
  Rng rng(31);
  int cut = 0;
  for (int scene = 0; scene < 200; ++scene) {
    PointCloud cloud;
    cloud.stamp_s = rng.uniform(-1, 1);
    const Vec3 a{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 2)};
    const Vec3 b = a + Vec3{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-0.3, 0.3)};
    CorridorOptions o;
    o.robot_radius_m = rng.uniform(0.2, 0.5);
    const Aabb box = SeedBox(a, b, o);
    for (int i = 0; i < 300; ++i) {
      const Vec3 p{rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-3, 5)};
      const int kind = i % 4;
      if (kind == 0) {
        cloud.push_back(p);
      } else if (kind == 1) {  // on a face of the grown box
        Vec3 q = p;
        q.x() = box.hi.x() + o.robot_radius_m;
        cloud.push_back(q);
      } else {
        cloud.push_back(p, rng.uniform(0.1, kind == 3 ? 8.0 : 1.5) * test::RandomUnit(rng));
      }
    }
    if (scene % 50 == 7) cloud.push_back(Vec3(std::nan(""), 0, 0));
    const double t0 = rng.uniform(0, 2), t1 = t0 + rng.uniform(0.1, 2.0);
    const std::vector<Vec3> all = WindowObstaclePoints(cloud, t0, t1, 0.1);
    const std::vector<Vec3> near = WindowObstaclePoints(cloud, t0, t1, 0.1, box, o.robot_radius_m);
    auto kept = [&](const std::vector<Vec3>& pts) {
      std::vector<Vec3> k;
      for (const Vec3& p : pts) {
        if (!p.allFinite() || ((p.array() > box.lo.array() - o.robot_radius_m).all() &&
                               (p.array() < box.hi.array() + o.robot_radius_m).all())) {
          k.push_back(p);
        }
      }
      return k;
    };
    const std::vector<Vec3> kn = kept(near), ka = kept(all);
    ASSERT_EQ(kn.size(), ka.size()) << "scene " << scene;
    // Bytes, so that NaN points compare too (memcmp of empty lists would take null pointers).
    if (!kn.empty()) {
      ASSERT_EQ(std::memcmp(kn.data(), ka.data(), kn.size() * sizeof(Vec3)), 0) << "scene " << scene;
    }
    cut += static_cast<int>(all.size() - near.size());
    const PolytopeResult want = BuildPolytope(a, b, all, box, o);
    const PolytopeResult got = BuildPolytope(a, b, near, box, o);
    ASSERT_EQ(got.status, want.status) << "scene " << scene;
    ASSERT_EQ(got.polytope.A, want.polytope.A) << "scene " << scene;
    ASSERT_EQ(got.polytope.b, want.polytope.b) << "scene " << scene;
  }
  EXPECT_GT(cut, 200 * 300);  // most of the list lies far from the box
}

// Moving spheres of points and a wandering path; returns false when the path is not clear.
struct Case {
  PointCloud cloud;
  std::vector<PathNode> path;
};

Case RandomCase(Rng& rng) {
  Case c;
  c.cloud.stamp_s = 0.0;
  for (int s = 0; s < 6; ++s) {
    const Vec3 centre{rng.uniform(0, 8), rng.uniform(-3, 3), rng.uniform(0, 3)};
    const Vec3 vel = s % 2 ? Vec3{rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0.0} : Vec3::Zero();
    const double r = rng.uniform(0.2, 0.5);
    for (int i = 0; i < 30; ++i) c.cloud.push_back(centre + r * test::RandomUnit(rng), vel);
  }
  PathNode n{Vec3(0, 0, 1.5), 0.0};
  c.path.push_back(n);
  for (int k = 0; k < 8; ++k) {
    n.p += Vec3{rng.uniform(0.5, 1.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2)};
    n.t_s += rng.uniform(0.5, 2.6);
    c.path.push_back(n);
  }
  return c;
}

void ExpectCorridorInvariants(const Case& c, const StCorridorOptions& opt, const StCorridorResult& r) {
  const StCorridor& cor = r.corridor;
  ASSERT_EQ(cor.nodes.size(), cor.polytopes.size() + 1);
  ASSERT_EQ(cor.source_segment.size(), cor.polytopes.size());
  const double rad = opt.ciri.robot_radius_m;
  for (size_t k = 0; k < cor.polytopes.size(); ++k) {
    const HPolytope& p = cor.polytopes[k];
    EXPECT_TRUE(p.contains(cor.nodes[k].p, 1e-9));
    EXPECT_TRUE(p.contains(cor.nodes[k + 1].p, 1e-9));
    EXPECT_LE(p.t_begin_s, cor.nodes[k].t_s + 1e-12);
    EXPECT_GE(p.t_end_s, cor.nodes[k + 1].t_s - 1e-12);
    EXPECT_LE(p.t_end_s - p.t_begin_s, opt.max_window_s + 1e-9);
    // Every obstacle point at every sample time of the window (and static ones) is outside by r.
    for (std::size_t i = 0; i < c.cloud.size(); ++i) {
      for (double t = p.t_begin_s;; t += opt.prediction_dt_s) {
        const double tt = std::min(t, p.t_end_s);
        const Vec3 q = c.cloud.points[i] + c.cloud.velocities[i] * (tt - c.cloud.stamp_s);
        ASSERT_GE(p.max_violation(q), rad - 1e-9) << "polytope " << k << " point " << i << " t " << tt;
        if (tt >= p.t_end_s || !c.cloud.is_dynamic(i)) break;
      }
    }
    if (k + 1 < cor.polytopes.size()) {
      EXPECT_GT(ChebyshevCenter(Intersect(p, cor.polytopes[k + 1])).radius_m, 0.0);
    }
  }
  // The covered path reaches max_length_m (or the path's end).
  double covered = 0.0;
  for (size_t k = 0; k + 1 < cor.nodes.size(); ++k) covered += (cor.nodes[k + 1].p - cor.nodes[k].p).norm();
  double total = 0.0;
  for (size_t k = 0; k + 1 < c.path.size(); ++k) total += (c.path[k + 1].p - c.path[k].p).norm();
  EXPECT_GE(covered, std::min(total, opt.max_length_m) - 0.5);  // joins cut corners a little
}

TEST(StCorridor, PolytopesExcludeStaticAndPredictedDynamicPoints) {
  Rng rng(99);
  int built = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Case c = RandomCase(rng);
    StCorridorOptions opt;
    const StCorridorResult r = BuildSpatioTemporalCorridor(c.path, c.cloud, opt);
    if (r.status == CorridorStatus::kSeedInCollision) continue;  // the random path hit something
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    ++built;
    ExpectCorridorInvariants(c, opt, r);
  }
  EXPECT_GT(built, 20);
}

TEST(StCorridor, ForcedJoiningPolytopesKeepTheInvariants) {
  Rng rng(7);
  int joins = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Case c = RandomCase(rng);
    StCorridorOptions opt;
    opt.min_overlap_m = 100.0;  // join everywhere
    const StCorridorResult r = BuildSpatioTemporalCorridor(c.path, c.cloud, opt);
    if (r.status == CorridorStatus::kSeedInCollision) continue;
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    for (int s : r.corridor.source_segment) joins += s < 0;
    ExpectCorridorInvariants(c, opt, r);
  }
  EXPECT_GT(joins, 0);
}

// Invariant: with the planning bounds set, every corridor polytope (joining ones included) lies in
// the bounds, checked on its vertices; a path along the arena's edge, where the unclipped seed boxes
// (1 m margin) reach beyond it.
bool Inside(const Aabb& box, const Vec3& p) {
  return (p.array() >= box.lo.array() - 1e-9).all() && (p.array() <= box.hi.array() + 1e-9).all();
}

TEST(StCorridor, CorridorAlongTheArenaEdgeStaysInsideTheBounds) {
  const Aabb bounds{Vec3(0, -8, 0.5), Vec3(16, 8, 3.0)};
  Rng rng(5);
  int outside_unclipped = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Case c = RandomCase(rng);
    // Push the path against the +y edge and the floor, ending on the edge (a goal on the boundary).
    for (PathNode& n : c.path) n.p = Vec3(n.p.x(), bounds.hi.y() - 0.05 - 0.3 * std::abs(n.p.y()), 0.6);
    c.path.back().p.y() = bounds.hi.y();
    StCorridorOptions opt;
    opt.min_overlap_m = trial % 2 ? 100.0 : opt.min_overlap_m;  // joining polytopes in every other trial
    const StCorridorResult free = BuildSpatioTemporalCorridor(c.path, c.cloud, opt);
    opt.ciri.clip_to_bounds = true;
    opt.ciri.bounds = bounds;
    const StCorridorResult r = BuildSpatioTemporalCorridor(c.path, c.cloud, opt);
    if (r.status == CorridorStatus::kSeedInCollision) continue;
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    ExpectCorridorInvariants(c, opt, r);
    for (const HPolytope& p : r.corridor.polytopes) {
      const std::vector<Vec3> verts = EnumerateVertices(p);
      ASSERT_GE(verts.size(), 4u);
      for (const Vec3& v : verts) EXPECT_TRUE(Inside(bounds, v)) << v.transpose();
    }
    for (const HPolytope& p : free.corridor.polytopes)
      for (const Vec3& v : EnumerateVertices(p)) outside_unclipped += !Inside(bounds, v);
  }
  EXPECT_GT(outside_unclipped, 0);  // without the bounds the same corridors leave the arena
}

TEST(StCorridor, BadPathsAreReported) {
  PointCloud cloud;
  EXPECT_EQ(BuildSpatioTemporalCorridor({PathNode{}}, cloud).status, CorridorStatus::kEmptyPath);
  std::vector<PathNode> back_in_time{PathNode{Vec3(0, 0, 1), 1.0}, PathNode{Vec3(1, 0, 1), 0.5}};
  EXPECT_EQ(BuildSpatioTemporalCorridor(back_in_time, cloud).status, CorridorStatus::kInvalidInput);
}

TEST(StCorridor, NearRootShortWindowsKeepAnEscapeThatTheFullSweepCutsOff) {
  // The vehicle escapes along +x, (0,0) at t = 0 to (2,0) at t = 2. A cylinder (r 0.3) crosses
  // behind it, coming down -y at 1 m/s: at t = 2 its surface is 0.35 m from the path's start. A
  // single 2 s window holds its whole sweep, so the seed segment is in collision; with 0.4 s
  // windows near the root every polytope only holds the points where they are at its own times.
  PointCloud cloud;
  cloud.stamp_s = 0.0;
  const double kPi = 3.14159265358979323846;
  for (int i = 0; i < 24; ++i)
    for (double z = 0.5; z <= 2.5; z += 0.25) {
      const double a = 2 * kPi * i / 24;
      cloud.push_back(Vec3(0.6 + 0.3 * std::cos(a), 2.65 + 0.3 * std::sin(a), z), Vec3(0, -1, 0));
    }
  const std::vector<PathNode> path = {PathNode{Vec3(0, 0, 1.5), 0.0}, PathNode{Vec3(2, 0, 1.5), 2.0}};
  StCorridorOptions plain;
  const StCorridorResult full = BuildSpatioTemporalCorridor(path, cloud, plain);
  EXPECT_NE(full.status, CorridorStatus::kSuccess);
  StCorridorOptions root = plain;
  root.near_root_window_s = 0.4;
  root.near_root_span_s = 1.2;
  const StCorridorResult r = BuildSpatioTemporalCorridor(path, cloud, root);
  ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
  ASSERT_GE(r.corridor.polytopes.size(), 4u);
  for (const HPolytope& poly : r.corridor.polytopes) {
    const double w = poly.t_end_s - poly.t_begin_s;
    if (poly.t_begin_s < 1.2 - 1e-9) {
      EXPECT_LE(w, 0.4 + 1e-9);
    }
    EXPECT_LE(w, 2.0 + 1e-9);
    // Excludes the points at every sample time of its own window by the robot radius.
    for (const Vec3& q : WindowObstaclePoints(cloud, poly.t_begin_s, poly.t_end_s, 0.2))
      EXPECT_GE(poly.max_violation(q), root.ciri.robot_radius_m - 1e-6);
  }
  // The windows tile [0, 2] in order.
  EXPECT_NEAR(r.corridor.nodes.front().t_s, 0.0, 1e-12);
  EXPECT_NEAR(r.corridor.nodes.back().t_s, 2.0, 1e-12);
}

}  // namespace
}  // namespace spot
