#include "spot/sim/tracker.hpp"

#include <vector>

namespace spot::sim {

TrackedObstacles TrackGroundTruth(const WorldDef& world, double t_s, const Vec3& sensor, const TrackerParams& params,
                                  Rng* rng, const PointCloud* scan) {
  TrackedObstacles out;
  const bool noisy = params.position_sigma_m > 0.0 || params.velocity_sigma_mps > 0.0;
  // With in_view: the obstacles the scan returned a point from.
  std::vector<char> seen;
  if (params.in_view) {
    seen.assign(world.cylinders.size(), 0);
    if (scan)
      for (std::int32_t label : scan->labels)
        if (label >= 0 && static_cast<std::size_t>(label) < seen.size()) seen[static_cast<std::size_t>(label)] = 1;
  }
  for (std::size_t i = 0; i < world.cylinders.size(); ++i) {
    const CylinderDef& c = world.cylinders[i];
    if (DistanceToCylinder(sensor, c, world.arena, t_s) > params.range_m) continue;
    if (params.in_view && !seen[i]) continue;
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
