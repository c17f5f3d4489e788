// SPOT's backup mode (paper Sec. III-E; reference.md Sec. 4 "Backup" and Sec. 7).
//
// 1. C_static: one CIRI polytope around the vehicle from the STATIC points only (zero velocity),
//    inside a +-box_half_m box clipped to the planning bounds. It guarantees no static collision.
// 2. Escape direction from the Cauchy potential field over the tracked boxes (cauchy_field.hpp).
// 3. Backup goal: where the ray from the vehicle along the escape direction leaves C_static,
//    minus goal_margin_m.
// 4. ST-RRT* to the backup goal (first solution) against the full clearance map (static and
//    dynamic), corridor, MINCO with durations from a tree at 0.6 vmax.
// 5. If that fails: a straight minimum-jerk move at straight_speed_fraction vmax (peak) that stays
//    inside C_static; the escape direction first, turned in straight_turn_step_deg steps when its
//    line meets a predicted moving obstacle (our addition: the reference's single straight line
//    ignores the dynamic points). 6. Finally a braking trajectory.
// The FSM leaves Backup for Initial within 1 m of the backup goal (see spot_planner.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "spot/backup/cauchy_field.hpp"
#include "spot/backup/trajectory_tools.hpp"
#include "spot/collision/clearance.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/rng.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/st_rrt/st_rrt_star.hpp"

namespace spot {

// ST-RRT* options of the backup tree at vmax = 1 m/s: first solution only, tree speed and time
// weight 0.6 m/s (= 0.6 vmax: the node times fix the trajectory's durations, so this is the
// backup's speed), node safety margin r_min 0.6 m, goal clearance 0.5 m.
StRrtOptions DefaultBackupTreeOptions();

// Parameters of the backup planner (defaults: reference.md at vmax = 1 m/s).
struct BackupOptions {
  // Vehicle top speed vmax [m/s].
  double max_speed_mps = 1.0;
  // Straight fallback peak speed = straight_speed_fraction vmax (reference: 0.5).
  double straight_speed_fraction = 0.5;
  // Half side of the box around the vehicle C_static is built in [m] (reference: 3).
  double box_half_m = 3.0;
  // The backup goal stays this far inside C_static along the ray [m].
  double goal_margin_m = 0.3;
  // C_static decomposition: robot radius 0.5 m, 4 CIRI rounds (the seed is the vehicle position).
  CorridorOptions polytope;
  // When the vehicle is within polytope.robot_radius_m of a static point, retry with this radius [m].
  double fallback_robot_radius_m = 0.3;
  // Escape direction field.
  CauchyFieldOptions field;
  // Backup tree: ST-RRT* stopping at its first solution; tree speed 0.6 vmax (reference: "MINCO at
  // 0.6 vmax"; durations come from the node times), goal clearance relaxed to 0.5 m (the goal is
  // a refuge next to moving obstacles; the dynamic edge check still applies).
  StRrtOptions tree = DefaultBackupTreeOptions();
  // Sample budget of the backup tree [samples] (reference: 1.5 s wall clock in SPOT's code).
  std::int64_t max_samples = 1500;
  // Path -> corridor -> MINCO (speed limit vmax; the tree's speed sets the pace).
  PathTrajectoryOptions trajectory;
  // Polytope containment tolerance of the straight fallback [m].
  double straight_tolerance_m = 0.05;
  // Straight fallback: a line whose predicted distance to the dynamic points stays above this is
  // safe [m]; otherwise the direction is turned by straight_turn_step_deg (both ways) [deg].
  double straight_min_dynamic_m = 0.5;
  double straight_turn_step_deg = 30.0;
};

// Which kind of backup trajectory was produced.
enum class BackupStatus {
  kTreeTrajectory,  // ST-RRT* + corridor + MINCO
  kStraight,        // straight move inside C_static
  kBraking,         // nothing better: stop where we are
  kFailed,          // no trajectory at all (invalid input)
};
// Name of a status.
const char* to_string(BackupStatus s);

// Result of PlanBackup.
struct BackupResult {
  BackupStatus status = BackupStatus::kFailed;
  // The backup trajectory from request.start.t_s (empty when kFailed).
  PiecewisePolynomial trajectory;
  // The backup goal [m].
  Vec3 backup_goal = Vec3::Zero();
  // Unit escape direction [-].
  Vec3 escape_direction = Vec3::UnitX();
  // C_static (empty rows when it could not be built).
  HPolytope static_polytope;
  // Path and corridor behind the trajectory (for traces).
  std::vector<PathNode> path;
  Corridor corridor;
  // Samples plus optimiser evaluations.
  std::int64_t work = 0;
  // What happened (which fallback and why).
  std::string message;
};

// Distance along the unit ray origin + s dir until it leaves {A x <= b} (0 when origin is outside,
// +infinity when the ray never leaves).
double RayExitDistance(const HPolytope& poly, const Vec3& origin, const Vec3& dir);

// The static points of a segmented cloud (zero velocity).
std::vector<Vec3> StaticPoints(const PointCloud& cloud);

// C_static around p: one CIRI polytope (seed a = b = p) of the static points in the +-box_half_m
// box clipped to `bounds`; retried with fallback_robot_radius_m when p is too close to a point.
PolytopeResult BuildStaticPolytope(const Vec3& p, const std::vector<Vec3>& static_points,
                                   const Aabb& bounds, const BackupOptions& options = {});

// Backup goal: p + max(0, exit - goal_margin_m) dir, with `exit` the ray's exit distance from poly
// (capped at box_half_m when unbounded).
Vec3 BackupGoal(const HPolytope& poly, const Vec3& p, const Vec3& dir,
                const BackupOptions& options = {});

// The whole backup plan from request.start (the vehicle's committed state) among request.cloud
// and request.obstacles, with `map` the clearance map of request.cloud. Never throws.
BackupResult PlanBackup(const PlanRequest& request, const ClearanceMap& map, Rng& rng,
                        const BackupOptions& options = {});

}  // namespace spot
