// Ground-truth obstacle tracker and the segmentation it feeds (paper Sec. III-A: every point
// inside a tracked box inherits the box's velocity, the rest are static; docs/vehicle.md:
// boxes of side 2 r + 0.5 m around each obstacle within 6 m).
#pragma once

#include "spot/core/point_cloud.hpp"
#include "spot/core/rng.hpp"
#include "spot/core/tracked_obstacle.hpp"
#include "spot/world/world_def.hpp"

namespace spot::sim {

// How the ground-truth tracker reports (defaults: perfect, 6 m).
struct TrackerParams {
  // Obstacles whose surface is within this distance of the sensor are reported [m].
  double range_m = 6.0;
  // Box side = 2 r + box_margin_m horizontally; height = the cylinder's [m].
  double box_margin_m = 0.5;
  // Gaussian noise on the box centre (x, y) [m] and on the velocity (x, y) [m/s].
  double position_sigma_m = 0.0;
  double velocity_sigma_mps = 0.0;
  // Probability that an obstacle in range is missing from one report.
  double dropout_probability = 0.0;
  // Field of view (in_view false: every direction): an obstacle is reported only when some point
  // of its cylinder lies within view_half_h_rad of the view's heading (TrackGroundTruth's
  // view_yaw_rad) and within view_half_v_rad of the horizontal, seen from the sensor; occlusion is
  // not modelled.
  bool in_view = false;
  double view_half_h_rad = 3.14159265358979323846;
  double view_half_v_rad = 1.5707963267948966;
};

// True when some point of cylinder c (at time t) lies within the field of view of `params` from
// `sensor` looking along view_yaw_rad: its bearing within the horizontal half-angle plus the
// cylinder's angular half-width, and its height span [0, height], seen at its nearest horizontal
// distance, overlapping the vertical half-angle.
bool CylinderInView(const CylinderDef& c, const Aabb& arena, double t_s, const Vec3& sensor, double view_yaw_rad,
                    const TrackerParams& params);

// Boxes and velocities of the obstacles near `sensor` at time t. Noise and dropout draw from rng
// (only when enabled, so a noiseless tracker consumes no random numbers).
TrackedObstacles TrackGroundTruth(const WorldDef& world, double t_s, const Vec3& sensor, const TrackerParams& params,
                                  Rng* rng, double view_yaw_rad = 0.0);

// Give every point inside a box that box's velocity (the first containing box in order); all
// other points get zero velocity (static).
void SegmentCloud(const TrackedObstacles& boxes, PointCloud* cloud);

}  // namespace spot::sim
