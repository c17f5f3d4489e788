// Lidar and depth camera against an analytic ray-cylinder / ray-plane oracle on random worlds.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <limits>
#include <map>

#include "spot/core/rng.hpp"
#include "spot/sim/sensors.hpp"
#include "spot/sim/tracker.hpp"

namespace spot::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Analytic first hit of the ray o + s d (|d| = 1, s >= 0) with cylinders at time t and the ground
// z = 0. Returns the distance (inf on a miss); *label and *grazing (within tol of an edge or a
// tangent) describe it.
double AnalyticHit(const WorldDef& w, double t, const Vec3& o, const Vec3& d, int* label, bool* grazing) {
  double best = kInf;
  *label = -2;
  *grazing = false;
  const double tol = 2e-3;
  for (std::size_t i = 0; i < w.cylinders.size(); ++i) {
    const CylinderDef& c = w.cylinders[i];
    const Vec2 ctr = CylinderCenterAt(c, w.arena, t);
    const Vec2 oc = o.head<2>() - ctr;
    const Vec2 dxy = d.head<2>();
    const double a = dxy.squaredNorm();
    if (a > 1e-14) {
      const double b = 2.0 * dxy.dot(oc), cc = oc.squaredNorm() - c.radius_m * c.radius_m;
      const double disc = b * b - 4.0 * a * cc;
      // Perpendicular distance of the ray line from the axis, for tangency.
      const double perp = std::abs(dxy.x() * oc.y() - dxy.y() * oc.x()) / std::sqrt(a);
      if (disc >= 0.0) {
        const double s = (-b - std::sqrt(disc)) / (2.0 * a);
        const double z = o.z() + s * d.z();
        if (s >= 0.0 && z >= 0.0 && z <= c.height_m && s < best) {
          best = s;
          *label = static_cast<int>(i);
          *grazing = std::abs(perp - c.radius_m) < tol || std::abs(z - c.height_m) < tol;
        }
      }
      if (std::abs(perp - c.radius_m) < tol) {
        // Near-tangent rays may or may not register; mark if the tangent point is within range.
        const double s_t = -dxy.dot(oc) / a;
        const double z_t = o.z() + s_t * d.z();
        if (s_t > 0.0 && z_t > -tol && z_t < c.height_m + tol && s_t < best + tol) *grazing = true;
      }
    }
    if (std::abs(d.z()) > 1e-12) {
      const double s = (c.height_m - o.z()) / d.z();
      if (s >= 0.0) {
        const Vec2 q = o.head<2>() + s * d.head<2>() - ctr;
        const double qn = q.norm();
        if (qn <= c.radius_m && s < best) {
          best = s;
          *label = static_cast<int>(i);
          *grazing = std::abs(qn - c.radius_m) < tol;
        }
        if (std::abs(qn - c.radius_m) < tol && s < best + tol) *grazing = true;
      }
    }
  }
  if (d.z() < 0.0) {
    const double s = -o.z() / d.z();
    // A ground hit at a cylinder's foot is ambiguous at the tolerance level.
    if (std::abs(s - best) < tol) *grazing = true;
    if (s < best) {
      best = s;
      *label = kLabelGround;
    }
  }
  return best;
}

// A random world: n cylinders of random radius and height in a 16 x 16 arena.
WorldDef RandomWorld(Rng* rng, int n) {
  WorldDef w;
  w.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  for (int i = 0; i < n; ++i) {
    CylinderDef c;
    const double y = rng->uniform(-8, 8);  // y before x: the order these seeded worlds were made with
    c.center_xy = Vec2(rng->uniform(0, 16), y);
    c.radius_m = rng->uniform(0.2, 0.5);
    c.height_m = rng->uniform(1.0, 5.0);
    const double vy = rng->uniform(-0.5, 0.5);
    c.velocity_xy = Vec2(rng->uniform(-0.5, 0.5), vy);
    w.cylinders.push_back(c);
  }
  return w;
}

// A sensor origin outside every cylinder (with a margin).
Vec3 FreeOrigin(const WorldDef& w, double t, Rng* rng) {
  for (;;) {
    const double z = rng->uniform(0.5, 3.0);  // z, y, x: as above
    const double y = rng->uniform(-6, 6);
    const Vec3 p(rng->uniform(2, 14), y, z);
    bool ok = true;
    for (const CylinderDef& c : w.cylinders)
      if (DistanceToCylinder(p, c, w.arena, t) < 0.2) ok = false;
    if (ok) return p;
  }
}

WorldModel ModelOf(const WorldDef& w) {
  WorldModel m;
  m.world = w;
  return m;
}

void CheckLidarAgainstOracle(RayBackend backend) {
  Rng rng(7);
  LidarParams lp;  // 360 x 20, +-30 deg, 6 m
  lp.backend = backend;
  int checked = 0, hits = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const WorldDef w = RandomWorld(&rng, 30);
    RigidBodyState st;
    st.t_s = rng.uniform(0.0, 50.0);
    World world(ModelOf(w), st);
    const Vec3 o = FreeOrigin(w, st.t_s, &rng);
    PointCloud cloud;
    ScanLidarFrom(world, o, lp, &cloud);
    EXPECT_DOUBLE_EQ(cloud.stamp_s, st.t_s);
    // Map each point back to its ray (azimuth and elevation indices).
    std::map<std::pair<int, int>, std::size_t> by_ray;
    const double del = 2.0 * lp.elevation_half_deg / (lp.vertical_rays - 1);
    for (std::size_t k = 0; k < cloud.size(); ++k) {
      const Vec3 d = (cloud.points[k] - o).normalized();
      double az = std::atan2(d.y(), d.x()) * 180.0 / M_PI;
      if (az < 0) az += 360.0;
      const int ia = static_cast<int>(std::lround(az * lp.horizontal_rays / 360.0)) % lp.horizontal_rays;
      const double el = std::asin(d.z()) * 180.0 / M_PI;
      const int ie = static_cast<int>(std::lround((el + lp.elevation_half_deg) / del));
      ASSERT_TRUE(by_ray.emplace(std::make_pair(ia, ie), k).second) << "two points on one ray";
    }
    for (int ia = 0; ia < lp.horizontal_rays; ++ia) {
      for (int ie = 0; ie < lp.vertical_rays; ++ie) {
        const double az = 2.0 * M_PI * ia / lp.horizontal_rays;
        const double el = (-lp.elevation_half_deg + del * ie) * M_PI / 180.0;
        const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        int label = 0;
        bool grazing = false;
        const double s = AnalyticHit(w, st.t_s, o, d, &label, &grazing);
        if (grazing || std::abs(s - lp.range_m) < 2e-3) continue;
        auto it = by_ray.find({ia, ie});
        const bool expect_hit = s < lp.range_m;
        ASSERT_EQ(it != by_ray.end(), expect_hit) << "ray " << ia << "," << ie << " analytic " << s;
        ++checked;
        if (!expect_hit) continue;
        ++hits;
        const double r = (cloud.points[it->second] - o).norm();
        EXPECT_NEAR(r, s, 1e-3) << "ray " << ia << "," << ie;
        EXPECT_EQ(cloud.labels[it->second], label);
      }
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(checked, 30000);
}

TEST(Lidar, BulletRangesMatchTheAnalyticIntersectionAndMissesGiveNoPoint) {
  CheckLidarAgainstOracle(RayBackend::kBullet);
}

TEST(Lidar, ClosedFormBackendRangesMatchTheOracleAndMissesGiveNoPoint) {
  CheckLidarAgainstOracle(RayBackend::kAnalytic);
}

void CheckDepthAgainstOracle(RayBackend backend) {
  Rng rng(11);
  DepthCameraParams cp;
  cp.backend = backend;
  cp.width_px = 96;
  cp.height_px = 64;
  int hits = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const WorldDef w = RandomWorld(&rng, 30);
    RigidBodyState st;
    st.t_s = rng.uniform(0.0, 50.0);
    World world(ModelOf(w), st);
    const Vec3 o = FreeOrigin(w, st.t_s, &rng);
    const double yaw = rng.uniform(-M_PI, M_PI);
    DepthImage img;
    PointCloud cloud;
    CaptureDepthFrom(world, o, yaw, cp, &img, &cloud);
    ASSERT_EQ(img.width, cp.width_px);
    const double fx = 0.5 * cp.width_px / std::tan(0.5 * cp.fov_h_deg * M_PI / 180.0);
    const double fy = 0.5 * cp.height_px / std::tan(0.5 * cp.fov_v_deg * M_PI / 180.0);
    const Vec3 fwd(std::cos(yaw), std::sin(yaw), 0.0), left(-std::sin(yaw), std::cos(yaw), 0.0);
    std::size_t n_returns = 0;
    for (int v = 0; v < cp.height_px; ++v) {
      for (int u = 0; u < cp.width_px; ++u) {
        const Vec3 dir = fwd - left * ((u + 0.5 - 0.5 * cp.width_px) / fx) + Vec3(0, 0, 1) * (-(v + 0.5 - 0.5 * cp.height_px) / fy);
        const Vec3 d = dir.normalized();
        int label = 0;
        bool grazing = false;
        const double s = AnalyticHit(w, st.t_s, o, d, &label, &grazing);
        const double depth = s * d.dot(fwd);
        const float got = img.depth_m[static_cast<std::size_t>(v * cp.width_px + u)];
        if (got > 0.0f) ++n_returns;
        if (grazing || std::abs(depth - cp.range_m) < 2e-3) continue;
        const bool expect_hit = depth < cp.range_m;
        ASSERT_EQ(got > 0.0f, expect_hit) << "pixel " << u << "," << v << " analytic depth " << depth;
        if (!expect_hit) continue;
        ++hits;
        EXPECT_NEAR(got, depth, 1e-3);
        EXPECT_EQ(img.label[static_cast<std::size_t>(v * cp.width_px + u)], label);
      }
    }
    EXPECT_EQ(n_returns, cloud.size());
  }
  EXPECT_GT(hits, 3000);
}

TEST(DepthCamera, BulletPixelDepthsMatchTheAnalyticIntersection) { CheckDepthAgainstOracle(RayBackend::kBullet); }

TEST(DepthCamera, ClosedFormBackendPixelDepthsMatchTheOracle) { CheckDepthAgainstOracle(RayBackend::kAnalytic); }

TEST(Lidar, BothBackendsReturnTheSamePointsWithinOneMillimetre) {
  Rng rng(13);
  for (int trial = 0; trial < 4; ++trial) {
    const WorldDef w = RandomWorld(&rng, 30);
    RigidBodyState st;
    st.t_s = rng.uniform(0.0, 50.0);
    World world(ModelOf(w), st);
    const Vec3 o = FreeOrigin(w, st.t_s, &rng);
    LidarParams lb, la;
    la.backend = RayBackend::kAnalytic;
    PointCloud cb, ca;
    ScanLidarFrom(world, o, lb, &cb);
    ScanLidarFrom(world, o, la, &ca);
    // Grazing rays may differ; all but a handful must pair up in ray order.
    std::size_t i = 0, j = 0, paired = 0;
    while (i < cb.size() && j < ca.size()) {
      const Vec3 db = (cb.points[i] - o).normalized(), da = (ca.points[j] - o).normalized();
      if ((db - da).norm() < 1e-6) {
        EXPECT_NEAR((cb.points[i] - ca.points[j]).norm(), 0.0, 1e-3);
        EXPECT_EQ(cb.labels[i], ca.labels[j]);
        ++paired, ++i, ++j;
      } else if (cb.size() - i > ca.size() - j) {
        ++i;
      } else {
        ++j;
      }
    }
    EXPECT_GE(paired + 5, std::max(cb.size(), ca.size()));
  }
}

TEST(Tracker, ReportsExactlyTheObstaclesWithinRangeWithTheirBoxAndVelocity) {
  Rng rng(3);
  const WorldDef w = RandomWorld(&rng, 30);
  const Vec3 sensor(8, 0, 1.5);
  const double t = 12.3;
  TrackerParams tp;
  const TrackedObstacles boxes = TrackGroundTruth(w, t, sensor, tp, nullptr);
  std::size_t expected = 0;
  for (std::size_t i = 0; i < w.cylinders.size(); ++i)
    if (DistanceToCylinder(sensor, w.cylinders[i], w.arena, t) <= 6.0) ++expected;
  ASSERT_EQ(boxes.size(), expected);
  for (const TrackedObstacle& b : boxes) {
    const CylinderDef& c = w.cylinders[static_cast<std::size_t>(b.id)];
    const Vec2 ctr = CylinderCenterAt(c, w.arena, t);
    EXPECT_NEAR((b.center.head<2>() - ctr).norm(), 0.0, 1e-12);
    EXPECT_NEAR(b.size.x(), 2 * c.radius_m + 0.5, 1e-12);
    EXPECT_NEAR(b.size.z(), c.height_m, 1e-12);
    EXPECT_NEAR((b.velocity.head<2>() - CylinderVelocityAt(c, w.arena, t)).norm(), 0.0, 1e-12);
  }
}

// With in_view, the reports are the in-range obstacles the scan returned a point from: against an
// independent oracle, the closed-form ray cast (AnalyticHit) of every pixel of the camera, from
// free origins at several heights (above the pedestrians' tops too, where the top cap shows) and
// headings, including occluded obstacles. A null scan reports nothing; without in_view every
// in-range obstacle is reported, whatever was seen.
TEST(Tracker, InViewReportsTheObstaclesTheScanReturnedPointsFrom) {
  Rng rng(7);
  DepthCameraParams cp;
  cp.backend = RayBackend::kAnalytic;
  cp.width_px = 96;
  cp.height_px = 64;
  int hidden_in_range = 0, reported = 0;
  for (int trial = 0; trial < 8; ++trial) {
    WorldDef w = RandomWorld(&rng, 30);
    if (trial % 2 == 1)
      for (CylinderDef& c : w.cylinders) c.height_m = 1.8;  // pedestrians, the camera above some
    RigidBodyState st;
    st.t_s = rng.uniform(0.0, 50.0);
    World world(ModelOf(w), st);
    Vec3 o = FreeOrigin(w, st.t_s, &rng);
    while (trial % 2 == 1) {  // heights up to 3 m (above the tops), clear of every cylinder
      o.z() = rng.uniform(1.0, 3.0);
      bool clear = true;
      for (const CylinderDef& c : w.cylinders) clear = clear && DistanceToCylinder(o, c, w.arena, st.t_s) >= 0.2;
      if (clear) break;
      o = FreeOrigin(w, st.t_s, &rng);
    }
    const double yaw = rng.uniform(-M_PI, M_PI);
    DepthImage img;
    PointCloud cloud;
    CaptureDepthFrom(world, o, yaw, cp, &img, &cloud);
    // The oracle: the labels of the pixels' closed-form hits within range (grazing rays aside).
    const double fx = 0.5 * cp.width_px / std::tan(0.5 * cp.fov_h_deg * M_PI / 180.0);
    const double fy = 0.5 * cp.height_px / std::tan(0.5 * cp.fov_v_deg * M_PI / 180.0);
    const Vec3 fwd(std::cos(yaw), std::sin(yaw), 0.0), left(-std::sin(yaw), std::cos(yaw), 0.0);
    std::vector<int> sure(w.cylinders.size(), 0), maybe(w.cylinders.size(), 0);
    for (int v = 0; v < cp.height_px; ++v)
      for (int u = 0; u < cp.width_px; ++u) {
        const Vec3 dir = fwd - left * ((u + 0.5 - 0.5 * cp.width_px) / fx) + Vec3(0, 0, 1) * (-(v + 0.5 - 0.5 * cp.height_px) / fy);
        const Vec3 d = dir.normalized();
        int label = -1;
        bool grazing = false;
        const double s = AnalyticHit(w, st.t_s, o, d, &label, &grazing);
        if (label < 0 || !(s * d.dot(fwd) < cp.range_m + 2e-3)) continue;
        const bool clear = !grazing && s * d.dot(fwd) < cp.range_m - 2e-3;
        (clear ? sure : maybe)[static_cast<std::size_t>(label)] = 1;
      }
    TrackerParams tp;
    tp.in_view = true;
    const TrackedObstacles boxes = TrackGroundTruth(w, st.t_s, o, tp, nullptr, &cloud);
    std::vector<int> got(w.cylinders.size(), 0);
    for (const TrackedObstacle& b : boxes) got[static_cast<std::size_t>(b.id)] = 1;
    for (std::size_t i = 0; i < w.cylinders.size(); ++i) {
      const bool in_range = DistanceToCylinder(o, w.cylinders[i], w.arena, st.t_s) <= tp.range_m;
      if (!in_range) {
        EXPECT_FALSE(got[i]) << "trial " << trial << " obstacle " << i << " out of range";
        continue;
      }
      if (sure[i]) {
        EXPECT_TRUE(got[i]) << "trial " << trial << " obstacle " << i << " is in the image";
      }
      if (!sure[i] && !maybe[i]) {
        EXPECT_FALSE(got[i]) << "trial " << trial << " obstacle " << i << " is not";
      }
      reported += got[i];
      hidden_in_range += !got[i];
    }
    EXPECT_TRUE(TrackGroundTruth(w, st.t_s, o, tp, nullptr, nullptr).empty());
    tp.in_view = false;
    std::size_t in_range = 0;
    for (const CylinderDef& c : w.cylinders) in_range += DistanceToCylinder(o, c, w.arena, st.t_s) <= tp.range_m;
    EXPECT_EQ(TrackGroundTruth(w, st.t_s, o, tp, nullptr, &cloud).size(), in_range);
  }
  EXPECT_GT(reported, 10);
  EXPECT_GT(hidden_in_range, 10);  // the camera hides obstacles in range (behind it, occluded)
}

TEST(Tracker, NoiseAndDropoutComeOnlyFromTheGivenRng) {
  Rng rng0(5);
  const WorldDef w = RandomWorld(&rng0, 30);
  TrackerParams tp;
  tp.position_sigma_m = 0.1;
  tp.velocity_sigma_mps = 0.05;
  tp.dropout_probability = 0.3;
  Rng a(99), b(99);
  const TrackedObstacles ba = TrackGroundTruth(w, 1.0, Vec3(8, 0, 1.5), tp, &a);
  const TrackedObstacles bb = TrackGroundTruth(w, 1.0, Vec3(8, 0, 1.5), tp, &b);
  ASSERT_EQ(ba.size(), bb.size());
  for (std::size_t i = 0; i < ba.size(); ++i) EXPECT_EQ(ba[i].center, bb[i].center);
  const TrackedObstacles exact = TrackGroundTruth(w, 1.0, Vec3(8, 0, 1.5), TrackerParams{}, nullptr);
  EXPECT_LT(ba.size(), exact.size());  // 30 % dropout over ~10 boxes drops at least one here
}

TEST(Segmentation, PointsInsideABoxInheritItsVelocityOthersAreStatic) {
  TrackedObstacles boxes(1);
  boxes[0].center = Vec3(2, 0, 2.5);
  boxes[0].size = Vec3(1, 1, 5);
  boxes[0].velocity = Vec3(0.3, -0.1, 0);
  PointCloud cloud;
  cloud.push_back(Vec3(2.4, 0.4, 1.0), Vec3(9, 9, 9), 0);
  cloud.push_back(Vec3(2.6, 0.0, 1.0), Vec3(9, 9, 9), 1);
  SegmentCloud(boxes, &cloud);
  EXPECT_EQ(cloud.velocities[0], boxes[0].velocity);
  EXPECT_EQ(cloud.velocities[1], Vec3::Zero());
}

}  // namespace
}  // namespace spot::sim
