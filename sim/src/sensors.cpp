#include "spot/sim/sensors.hpp"

#include <cmath>

#include "bullet_scene.hpp"
#include "spot/sim/controller.hpp"

namespace spot::sim {

namespace {

double Deg(double d) { return d * M_PI / 180.0; }

double WrapPi(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

// One obstacle's angular extent seen from the sensor.
struct Sector {
  int index = 0;
  double azimuth = 0.0;     // of the centre [rad]
  double half_width = 0.0;  // [rad]; >= pi when the sensor is inside the circle
};

// Obstacles that a ray of length <= max_len from origin can reach, with their sectors.
std::vector<Sector> VisibleSectors(const World& world, const Vec3& origin, double max_len) {
  std::vector<Sector> out;
  const auto& scene = world.scene();
  for (int i = 0; i < world.num_obstacles(); ++i) {
    const CylinderDef& c = world.model().world.cylinders[static_cast<std::size_t>(i)];
    const btVector3 o = scene.obstacles[static_cast<std::size_t>(i)]->getWorldTransform().getOrigin();
    const double dx = o.x() - origin.x(), dy = o.y() - origin.y();
    const double d = std::hypot(dx, dy);
    if (d - c.radius_m > max_len) continue;
    Sector s;
    s.index = i;
    s.azimuth = std::atan2(dy, dx);
    // A small pad keeps grazing rays (and the Bullet margin) inside the sector.
    const double r = c.radius_m + 2e-3;
    s.half_width = d <= r ? 4.0 : std::asin(r / d) + 1e-6;
    out.push_back(s);
  }
  return out;
}

// Casts the rays of one vertical column against its candidates; reports each hit.
class ColumnCaster {
 public:
  ColumnCaster(const World& world, const Vec3& origin, RayBackend backend)
      : world_(world), origin_(origin), backend_(backend) {
    from_.setIdentity();
    from_.setOrigin(btVector3(origin.x(), origin.y(), origin.z()));
    ground_reachable_z_ = origin.z() - world.model().ground_plane_z_m;
  }

  // Candidates of the column at this azimuth.
  void select(const std::vector<Sector>& sectors, double azimuth) {
    candidates_.clear();
    for (const Sector& s : sectors)
      if (std::abs(WrapPi(azimuth - s.azimuth)) <= s.half_width) candidates_.push_back(s.index);
  }

  // Closest hit along origin + dir * [0, length]; returns false on a miss.
  bool cast(const Vec3& dir, double length, Vec3* point, int* label, ScanStats* stats) {
    ++stats->rays;
    if (backend_ == RayBackend::kAnalytic) return cast_analytic(dir, length, point, label, stats);
    const Vec3 to = origin_ + dir * length;
    const btVector3 bt_from = from_.getOrigin();
    const btVector3 bt_to(to.x(), to.y(), to.z());
    btTransform to_tf;
    to_tf.setIdentity();
    to_tf.setOrigin(bt_to);
    btCollisionWorld::ClosestRayResultCallback cb(bt_from, bt_to);
    const auto& scene = world_.scene();
    for (int i : candidates_) {
      btRigidBody* body = scene.obstacles[static_cast<std::size_t>(i)].get();
      btCollisionWorld::rayTestSingle(from_, to_tf, body, body->getCollisionShape(), body->getWorldTransform(), cb);
      ++stats->object_tests;
    }
    // The ground only for rays that go down far enough to reach it.
    if (dir.z() < 0.0 && -dir.z() * length >= ground_reachable_z_) {
      btRigidBody* g = scene.ground.get();
      btCollisionWorld::rayTestSingle(from_, to_tf, g, g->getCollisionShape(), g->getWorldTransform(), cb);
      ++stats->object_tests;
    }
    if (!cb.hasHit()) return false;
    *point = Vec3(cb.m_hitPointWorld.x(), cb.m_hitPointWorld.y(), cb.m_hitPointWorld.z());
    *label = cb.m_collisionObject->getUserIndex();
    return true;
  }

 private:
  // Exact first hit against the candidates' vertical cylinders (side and top cap; the bottom cap
  // lies on the ground) and the ground plane.
  bool cast_analytic(const Vec3& d, double length, Vec3* point, int* label, ScanStats* stats) {
    double best = length;
    int best_label = kLabelUnknown;
    const auto& cyls = world_.model().world.cylinders;
    const auto& scene = world_.scene();
    for (int i : candidates_) {
      ++stats->object_tests;
      const CylinderDef& c = cyls[static_cast<std::size_t>(i)];
      const btVector3 o = scene.obstacles[static_cast<std::size_t>(i)]->getWorldTransform().getOrigin();
      const double ox = origin_.x() - o.x(), oy = origin_.y() - o.y();
      const double a = d.x() * d.x() + d.y() * d.y();
      const double r2 = c.radius_m * c.radius_m;
      if (a > 1e-14) {
        const double b = d.x() * ox + d.y() * oy;  // half of the usual b
        const double cc = ox * ox + oy * oy - r2;
        const double disc = b * b - a * cc;
        if (disc >= 0.0) {
          const double s = (-b - std::sqrt(disc)) / a;
          const double z = origin_.z() + s * d.z();
          if (s >= 0.0 && s < best && z >= 0.0 && z <= c.height_m) {
            best = s;
            best_label = i;
          }
        }
      }
      if (d.z() < 0.0 && origin_.z() > c.height_m) {  // top cap, seen from above
        const double s = (c.height_m - origin_.z()) / d.z();
        const double qx = ox + s * d.x(), qy = oy + s * d.y();
        if (s < best && qx * qx + qy * qy <= r2) {
          best = s;
          best_label = i;
        }
      }
    }
    if (d.z() < 0.0 && -d.z() * length >= ground_reachable_z_) {
      ++stats->object_tests;
      const double s = -ground_reachable_z_ / d.z();
      if (s < best) {
        best = s;
        best_label = kLabelGround;
      }
    }
    if (best_label == kLabelUnknown) return false;
    *point = origin_ + best * d;
    *label = best_label;
    return true;
  }

  const World& world_;
  Vec3 origin_;
  RayBackend backend_;
  btTransform from_;
  double ground_reachable_z_ = 0.0;
  std::vector<int> candidates_;
};

}  // namespace

const char* to_string(RayBackend b) {
  switch (b) {
    case RayBackend::kBullet: return "bullet";
    case RayBackend::kAnalytic: return "analytic";
  }
  return "unknown";
}

ScanStats ScanLidarFrom(const World& world, const Vec3& origin, const LidarParams& params, PointCloud* cloud) {
  ScanStats stats;
  cloud->clear();
  cloud->stamp_s = world.time_s();
  const int nh = std::max(1, params.horizontal_rays), nv = std::max(1, params.vertical_rays);
  cloud->reserve(static_cast<std::size_t>(nh) * static_cast<std::size_t>(nv) / 2);
  std::vector<double> cos_el(static_cast<std::size_t>(nv)), sin_el(static_cast<std::size_t>(nv));
  for (int j = 0; j < nv; ++j) {
    const double el = nv == 1 ? 0.0 : Deg(-params.elevation_half_deg + 2.0 * params.elevation_half_deg * j / (nv - 1));
    cos_el[static_cast<std::size_t>(j)] = std::cos(el);
    sin_el[static_cast<std::size_t>(j)] = std::sin(el);
  }
  const std::vector<Sector> sectors = VisibleSectors(world, origin, params.range_m);
  ColumnCaster caster(world, origin, params.backend);
  for (int k = 0; k < nh; ++k) {
    const double az = 2.0 * M_PI * k / nh;
    caster.select(sectors, az);
    const double ca = std::cos(az), sa = std::sin(az);
    for (int j = 0; j < nv; ++j) {
      const Vec3 dir(cos_el[static_cast<std::size_t>(j)] * ca, cos_el[static_cast<std::size_t>(j)] * sa,
                     sin_el[static_cast<std::size_t>(j)]);
      Vec3 p;
      int label = 0;
      if (caster.cast(dir, params.range_m, &p, &label, &stats)) cloud->push_back(p, Vec3::Zero(), label);
    }
  }
  return stats;
}

ScanStats ScanLidar(const World& world, const LidarParams& params, PointCloud* cloud) {
  return ScanLidarFrom(world, world.vehicle().p + Vec3(0, 0, params.mount_height_m), params, cloud);
}

double CameraYaw(const RigidBodyState& state, const DepthCameraParams& params) {
  if (params.yaw_follows_motion && state.v.head<2>().norm() > 0.1) return std::atan2(state.v.y(), state.v.x());
  return RollPitchYaw(state.q).z();
}

ScanStats CaptureDepthFrom(const World& world, const Vec3& origin, double yaw_rad, const DepthCameraParams& params,
                           DepthImage* image, PointCloud* cloud) {
  ScanStats stats;
  const int W = std::max(1, params.width_px), H = std::max(1, params.height_px);
  if (image) {
    image->width = W;
    image->height = H;
    image->depth_m.assign(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), 0.0f);
    image->label.assign(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), kLabelUnknown);
  }
  if (cloud) {
    cloud->clear();
    cloud->stamp_s = world.time_s();
  }
  const double fx = 0.5 * W / std::tan(0.5 * Deg(params.fov_h_deg));
  const double fy = 0.5 * H / std::tan(0.5 * Deg(params.fov_v_deg));
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  // The farthest a ray may go: range at the image corner.
  const double corner = std::sqrt(1.0 + std::pow(0.5 * W / fx, 2) + std::pow(0.5 * H / fy, 2));
  const std::vector<Sector> sectors = VisibleSectors(world, origin, params.range_m * corner);
  ColumnCaster caster(world, origin, params.backend);
  for (int u = 0; u < W; ++u) {
    const double left = -((u + 0.5) - 0.5 * W) / fx;  // camera y (left) per unit forward
    caster.select(sectors, yaw_rad + std::atan(left));
    for (int v = 0; v < H; ++v) {
      const double up = -((v + 0.5) - 0.5 * H) / fy;
      // Camera frame: x forward, y left, z up; rotate by yaw about world z.
      const Vec3 d_cam(1.0, left, up);
      const Vec3 d_world(cy * d_cam.x() - sy * d_cam.y(), sy * d_cam.x() + cy * d_cam.y(), d_cam.z());
      const double len = d_world.norm();
      Vec3 p;
      int label = 0;
      // Depth <= range_m means a ray length <= range_m * |d| for the unit-forward direction d.
      if (!caster.cast(d_world / len, params.range_m * len, &p, &label, &stats)) continue;
      const double depth = (p - origin).dot(Vec3(cy, sy, 0.0));
      if (image) {
        const std::size_t idx = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
        image->depth_m[idx] = static_cast<float>(depth);
        image->label[idx] = label;
      }
      if (cloud) cloud->push_back(p, Vec3::Zero(), label);
    }
  }
  return stats;
}

ScanStats CaptureDepth(const World& world, const DepthCameraParams& params, DepthImage* image, PointCloud* cloud) {
  const RigidBodyState& s = world.vehicle();
  return CaptureDepthFrom(world, s.p + Vec3(0, 0, params.mount_height_m), CameraYaw(s, params), params, image, cloud);
}

}  // namespace spot::sim
