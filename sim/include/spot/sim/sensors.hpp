// Ground-truth range sensors by Bullet ray tests: a 360-degree lidar and a forward depth camera
// (docs/vehicle.md; paper Sec. IV-A uses a 360-degree ground-truth cloud within 6 m).
//
// Both sensors are gravity-levelled (they keep the horizon level whatever the body tilt; the lidar
// scans in world azimuth, the camera looks along a yaw angle with zero pitch), so each column of
// rays lies in one vertical plane through the sensor. A column only tests the obstacles whose
// angular extent seen from the sensor contains its azimuth (a sensor-shaped broadphase), plus the
// ground for rays pointing down; each test is Bullet's closest-hit ray test against that object.
// Every point carries the obstacle index it hit or kLabelGround; a ray that misses gives no point.
#pragma once

#include <cstdint>
#include <vector>

#include "spot/core/point_cloud.hpp"
#include "spot/sim/world.hpp"

namespace spot::sim {

// How a ray finds its first hit once the column culling has picked the candidates.
enum class RayBackend {
  kBullet,    // btCollisionWorld::rayTestSingle per candidate object (GJK ray cast; ~3 us a test)
  kAnalytic,  // closed-form ray vs vertical cylinder (side, top cap) and ground plane (~20 ns)
};
// Lower-case name (bullet, analytic).
const char* to_string(RayBackend b);

// A spinning multi-beam lidar.
struct LidarParams {
  // Rays per revolution (azimuth step 360 / n) and beams in elevation.
  int horizontal_rays = 360;
  int vertical_rays = 20;
  // Beams span [-half, +half] elevation, ends included [deg].
  double elevation_half_deg = 30.0;
  // Maximum range [m].
  double range_m = 6.0;
  // Mount offset above the body centre, world z [m].
  double mount_height_m = 0.4;
  // Scan rate [Hz] (used by the closed loop).
  double rate_hz = 10.0;
  // Ray backend (both are tested against each other and an independent oracle to 1 mm).
  RayBackend backend = RayBackend::kBullet;
};

// A pinhole depth camera (RealSense D455-like field of view).
struct DepthCameraParams {
  // Field of view [deg].
  double fov_h_deg = 87.0;
  double fov_v_deg = 58.0;
  // Resolution [px].
  int width_px = 160;
  int height_px = 96;
  // Maximum depth (along the optical axis) [m].
  double range_m = 6.0;
  // Mount offset above the body centre, world z [m].
  double mount_height_m = 0.0;
  // Frame rate [Hz] (used by the closed loop).
  double rate_hz = 15.0;
  // Look along the horizontal velocity instead of the body yaw (when moving faster than 0.1 m/s).
  bool yaw_follows_motion = false;
  // Ray backend.
  RayBackend backend = RayBackend::kBullet;
};

// A depth image, row-major (row v, column u at v * width + u); 0 where nothing was hit.
struct DepthImage {
  int width = 0;
  int height = 0;
  // Depth along the optical axis [m].
  std::vector<float> depth_m;
  // What each pixel hit (obstacle index, kLabelGround, or kLabelUnknown for no return).
  std::vector<std::int32_t> label;
};

// Work counters of one scan (for benchmarks and sanity checks).
struct ScanStats {
  // Rays cast.
  std::int64_t rays = 0;
  // Bullet ray-object tests performed (after the azimuth culling).
  std::int64_t object_tests = 0;
};

// One lidar revolution from the vehicle's position (plus mount height) at the world's time; the
// points are appended to `cloud` (cleared first), stamped with the world time; velocities zero.
ScanStats ScanLidar(const World& world, const LidarParams& params, PointCloud* cloud);
// The same from an explicit sensor origin (tests, benchmarks).
ScanStats ScanLidarFrom(const World& world, const Vec3& origin, const LidarParams& params, PointCloud* cloud);

// The camera's heading for the vehicle state [rad].
double CameraYaw(const RigidBodyState& state, const DepthCameraParams& params);
// One depth frame from an explicit origin and heading; fills the image and/or the cloud (either
// may be null; the cloud is cleared first).
ScanStats CaptureDepthFrom(const World& world, const Vec3& origin, double yaw_rad, const DepthCameraParams& params,
                           DepthImage* image, PointCloud* cloud);
// One depth frame from the vehicle (mount height, CameraYaw).
ScanStats CaptureDepth(const World& world, const DepthCameraParams& params, DepthImage* image, PointCloud* cloud);

}  // namespace spot::sim
