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
  // What the sensor saw (in_view false: every direction, as motion capture): an obstacle is
  // reported only when the same scan returned at least one point from it (the cloud's ground-truth
  // labels), as a detector needs the obstacle in its image: the camera's frustum, the lidar's
  // beams, occlusion and the sensor's range all come from the sensor model itself.
  bool in_view = false;
};

// Boxes and velocities of the obstacles near `sensor` at time t. Noise and dropout draw from rng
// (only when enabled, so a noiseless tracker consumes no random numbers). With params.in_view,
// `scan` is the scan taken at t (its labels; a null scan reports nothing).
TrackedObstacles TrackGroundTruth(const WorldDef& world, double t_s, const Vec3& sensor, const TrackerParams& params,
                                  Rng* rng, const PointCloud* scan = nullptr);

// Give every point inside a box that box's velocity (the first containing box in order); all
// other points get zero velocity (static).
void SegmentCloud(const TrackedObstacles& boxes, PointCloud* cloud);

}  // namespace spot::sim
