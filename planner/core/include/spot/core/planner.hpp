// The narrow interface every planner implements (SPOT, its ablation and the baselines), in the spirit
// of OMPL: a request in, a result with a status out. A planner knows nothing of the simulator: the
// request is what a real drone would have (its state, a segmented point cloud, tracked boxes).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/point_cloud.hpp"
#include "spot/core/state.hpp"
#include "spot/core/tracked_obstacle.hpp"

namespace spot {

// What one planning call decided.
enum class PlanStatus {
  kNewTrajectory,   // `trajectory` replaces the active one from its first time on
  kKeepTrajectory,  // keep flying the active trajectory
  kNoSolution,      // nothing found this cycle; the active trajectory stays (it ends at rest)
  kError,           // numerical failure (NaN, exception); recorded as a trial error
};
const char* to_string(PlanStatus s);

// The mode a planner's state machine is in (SPOT's FSM; baselines use the subset they have).
enum class PlannerMode {
  kIdle,         // not planned yet
  kInitial,      // searching from scratch
  kIncremental,  // refining and evaluating while flying
  kBackup,       // escaping along a backup trajectory
  kHover,        // stopped, waiting for a path
  kGoalReached,  // at the goal
};
const char* to_string(PlannerMode m);

// What a planner is told about its trial before it starts (Planner::begin_trial): the vehicle, the
// sensor, the volume and the caps, the same for every method. The one channel from the scenario
// to a planner besides PlanRequest; no scenario fact reaches a planner through its options.
struct PlannerContext {
  // Collision cylinder of the vehicle [m].
  double vehicle_radius_m = 0.3;
  double vehicle_height_m = 0.1;
  // Sensor model: a 360 degree lidar (ray pattern below) or a depth camera.
  enum class Sensor { kLidar, kDepth } sensor = Sensor::kLidar;
  // Sensor mount above the body centre [m] and maximum range [m].
  double sensor_mount_height_m = 0.4;
  double sensing_range_m = 6.0;
  // Lidar ray pattern: horizontal and vertical ray counts and the elevation half-span [deg].
  int lidar_horizontal_rays = 360;
  int lidar_vertical_rays = 20;
  double lidar_elevation_half_deg = 30.0;
  // Depth camera field of view [deg].
  double depth_fov_h_deg = 87.0;
  double depth_fov_v_deg = 58.0;
  // Volume the planner may use [m] (also in every PlanRequest).
  Aabb bounds;
  // The trial succeeds within this distance of the goal [m] (the scenario's success ball).
  double goal_tolerance_m = 1.0;
  // The method's declared caps (from its resolved options); has_caps false when it declares none.
  bool has_caps = false;
  double max_speed_mps = 1.0;
  double max_accel_mps2 = 2.0;
};

// Everything a planner is given at one planning cycle. Units SI, world frame, absolute time.
struct PlanRequest {
  // Current time [s].
  double t_now_s = 0.0;
  // Measured vehicle state at t_now_s.
  State measured;
  // The state a new trajectory must start from: the active trajectory evaluated at t_now + latency,
  // or, with none, the measured state held at rest (start.t_s = t_now + latency).
  State start;
  // Planning latency the caller applies [s] (start.t_s - t_now_s).
  double latency_s = 0.0;
  // Goal position [m] (to be reached at rest).
  Vec3 goal = Vec3::Zero();
  // Segmented cloud: points inside a tracked box carry its velocity, the others are static.
  PointCloud cloud;
  // Tracked obstacle boxes with velocities (within sensing range), observed at cloud.stamp_s (the
  // same scan as the cloud, before t_now_s): a box's centre at time t is center + (t - stamp) v.
  TrackedObstacles obstacles;
  // Volume the planner may use [m].
  Aabb bounds;
  // Sensing range [m] (beyond it unseen space is free).
  double sensing_range_m = 6.0;
  // The trajectory the vehicle is flying now (empty before the first plan).
  PiecewisePolynomial active;
};

// A node of a spatio-temporal path (x, y, z, t) for traces.
struct PathNode {
  Vec3 p = Vec3::Zero();
  double t_s = 0.0;
};

// What a planning call returns.
struct PlanResult {
  PlanStatus status = PlanStatus::kNoSolution;
  // New trajectory, absolute time; set when status == kNewTrajectory, starting at request.start.t_s.
  PiecewisePolynomial trajectory;
  // Mode after the call.
  PlannerMode mode = PlannerMode::kIdle;
  // Every mode the state machine entered during this call, in order (counts replans and backups).
  std::vector<PlannerMode> mode_switches;
  // Skeleton path behind the trajectory (for traces), may be empty.
  std::vector<PathNode> path;
  // Corridor behind the trajectory (for traces), may be empty.
  Corridor corridor;
  // Deterministic work counter of this call (samples, expansions, iterations), for budgets and logs.
  std::int64_t work = 0;
  // Human-readable note (why it failed, which fallback ran).
  std::string message;
};

// A planner. Stateful (state machines, trees); one instance per trial; not thread-safe.
class Planner {
 public:
  virtual ~Planner() = default;
  // Method name as used on the command line (spot, super-5, ...).
  virtual std::string_view name() const = 0;
  // Planning period [s]: the closed loop calls plan() at this rate.
  virtual double period_s() const = 0;
  // Start a trial: take the context, then reset(seed). The loop calls this once before a trial.
  void begin_trial(std::uint64_t seed, const PlannerContext& context) {
    set_context(context);
    reset(seed);
  }
  // Take the trial's scenario facts (vehicle, sensor, bounds, caps). The default keeps nothing (a
  // planner that needs none, such as `straight`).
  virtual void set_context(const PlannerContext& context) { (void)context; }
  // Forget all state and reseed (called by begin_trial; tests call it directly).
  virtual void reset(std::uint64_t seed) = 0;
  // One planning cycle. Must not throw for ordinary failures (return kNoSolution); exceptions and
  // non-finite trajectories are turned into kError by the caller.
  virtual PlanResult plan(const PlanRequest& request) = 0;
};

}  // namespace spot
