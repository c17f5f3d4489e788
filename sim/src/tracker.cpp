#include "spot/sim/tracker.hpp"

#include <cmath>

namespace spot::sim {

bool CylinderInView(const CylinderDef& c, const Aabb& arena, double t_s, const Vec3& sensor, double view_yaw_rad,
                    const TrackerParams& params) {
  const Vec2 d = CylinderCenterAt(c, arena, t_s) - sensor.head<2>();
  const double dist = d.norm();
  if (dist <= c.radius_m) return true;  // the sensor is above or below the cylinder's footprint
  constexpr double kPi = 3.14159265358979323846;
  const double bearing = std::atan2(d.y(), d.x());
  const double off = std::abs(std::remainder(bearing - view_yaw_rad, 2.0 * kPi));
  if (off - std::asin(c.radius_m / dist) > params.view_half_h_rad) return false;
  const double rho = dist - c.radius_m;
  const double e_lo = std::atan2(0.0 - sensor.z(), rho), e_hi = std::atan2(c.height_m - sensor.z(), rho);
  return e_lo <= params.view_half_v_rad && e_hi >= -params.view_half_v_rad;
}

TrackedObstacles TrackGroundTruth(const WorldDef& world, double t_s, const Vec3& sensor, const TrackerParams& params,
                                  Rng* rng, double view_yaw_rad) {
  TrackedObstacles out;
  const bool noisy = params.position_sigma_m > 0.0 || params.velocity_sigma_mps > 0.0;
  for (std::size_t i = 0; i < world.cylinders.size(); ++i) {
    const CylinderDef& c = world.cylinders[i];
    if (DistanceToCylinder(sensor, c, world.arena, t_s) > params.range_m) continue;
    if (params.in_view && !CylinderInView(c, world.arena, t_s, sensor, view_yaw_rad, params)) continue;
    if (params.dropout_probability > 0.0 && rng && rng->uniform() < params.dropout_probability) continue;
    const Vec2 xy = CylinderCenterAt(c, world.arena, t_s);
    const Vec2 vxy = CylinderVelocityAt(c, world.arena, t_s);
    TrackedObstacle o;
    o.id = static_cast<int>(i);
    const double side = 2.0 * c.radius_m + params.box_margin_m;
    o.center = Vec3(xy.x(), xy.y(), 0.5 * c.height_m);
    o.size = Vec3(side, side, c.height_m);
    o.velocity = Vec3(vxy.x(), vxy.y(), 0.0);
    if (noisy && rng) {
      o.center.x() += rng->normal(0.0, params.position_sigma_m);
      o.center.y() += rng->normal(0.0, params.position_sigma_m);
      o.velocity.x() += rng->normal(0.0, params.velocity_sigma_mps);
      o.velocity.y() += rng->normal(0.0, params.velocity_sigma_mps);
    }
    out.push_back(o);
  }
  return out;
}

void SegmentCloud(const TrackedObstacles& boxes, PointCloud* cloud) {
  for (std::size_t k = 0; k < cloud->size(); ++k) {
    cloud->velocities[k].setZero();
    for (const TrackedObstacle& b : boxes) {
      if (b.contains(cloud->points[k])) {
        cloud->velocities[k] = b.velocity;
        break;
      }
    }
  }
}

}  // namespace spot::sim
