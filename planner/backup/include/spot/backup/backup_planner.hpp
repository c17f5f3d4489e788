// SPOT's backup mode (paper Sec. III-E; docs/spot.md "Backup", docs/algorithms.md "Cauchy").
//
// 1. C_static: one CIRI polytope around the vehicle from the STATIC points only (zero velocity),
//    inside a +-box_half_m box clipped to the planning bounds. It guarantees no static collision.
// 2. Escape direction from the Cauchy potential field over the tracked boxes (cauchy_field.hpp).
// 3. Backup goal: where the ray from the vehicle along the escape direction leaves C_static,
//    minus goal_margin_m. A backup always moves the vehicle: when that ray leaves C_static within
//    min_escape_m (the vehicle sits at a face of C_static, e.g. the arena's), the escape turns to
//    the nearest of line_headings headings (0, +1, -1, +2, ... steps) whose ray reaches min_escape_m.
// 4. Candidates (deviations from the paper, issue 10, each below):
//    - the ST-RRT* path to the backup goal (first solution) against the full clearance map, its
//      corridor and MINCO with durations from a tree at 0.6 vmax; near the root the corridor uses
//      short windows (near_root_window_s over near_root_span_s, st_corridor.hpp) so that an
//      approaching obstacle's whole 2 s sweep does not fill the escape's first polytope;
//    - escape lines over line_headings headings starting at the escape direction: each
//      accelerates to vmax within the acceleration cap and comes to rest inside C_static
//      (EscapeLineTrajectory; SPOT's fallback (docs/spot.md "Backup") is a rest-to-rest move at 0.5 vmax);
//    - braking to rest, only when the vehicle is moving (faster than moving_mps): braking in
//      place is no backup (the state machine hovers instead).
//    Every candidate is within the caps (dynamic_limits.hpp, 1.05 x vmax and a_max).
// 5. Selection: each candidate's first conflict is that of the one safety criterion
//    (spot/collision/safety_criterion.hpp: the safety monitor's samples, window, rest at the end
//    and 0.5 m, against the clearance map's predicted dynamic points), so a conflict-free backup is
//    one the monitor accepts. A conflict-free candidate always beats one with a conflict; among
//    conflicting ones the later conflict wins; among free ones (or equal conflict times) the higher
//      score = weight_escape (p_end - p0) . e  +  weight_goal (|p0 - g| - |p_end - g|)
//              + weight_clearance min(clearance over the window, clearance_cap_m)
//    (e the escape direction, g the goal) wins. The backup goal is the chosen trajectory's end.
// The FSM tries a goal-directed plan every backup cycle and leaves Backup as soon as one passes
// the safety monitor (see spot_planner.hpp).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "spot/backup/cauchy_field.hpp"
#include "spot/backup/trajectory_tools.hpp"
#include "spot/collision/clearance.hpp"
#include "spot/collision/safety_criterion.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/rng.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/st_rrt/st_rrt_star.hpp"

namespace spot {

// ST-RRT* options of the backup tree at vmax = 1 m/s: first solution only, tree speed and time
// weight 0.6 m/s (= 0.6 vmax: the node times fix the trajectory's durations, so this is the
// backup's speed), node safety margin r_min 0.6 m, goal clearance 0.5 m.
StRrtOptions DefaultBackupTreeOptions();

// Path -> corridor -> MINCO options of the backup tree's path: SPOT's, with the near-root short
// windows (0.4 s windows over the first 1.2 s).
PathTrajectoryOptions DefaultBackupPathOptions();

// Parameters of the backup planner (defaults: docs/spot.md, at vmax = 1 m/s).
struct BackupOptions {
  // Vehicle caps: top speed vmax [m/s] and acceleration [m/s^2].
  double max_speed_mps = 1.0;
  double max_accel_mps2 = 2.0;
  // Escape lines (accelerate to vmax, then rest) and how many headings are tried [count].
  EscapeLineOptions line;
  int line_headings = 16;
  // Candidate conflicts: the one safety criterion (SPOT sets it to its monitor's).
  SafetyCriterion safety;
  // Candidate scoring: score weights [-] and clearance cap [m].
  double weight_escape = 1.0;
  double weight_goal = 0.5;
  double weight_clearance = 1.0;
  double clearance_cap_m = 2.0;
  // Deceleration of the braking candidate [m/s^2].
  double brake_decel_mps2 = 1.0;
  // The braking candidate is offered only above this speed [m/s].
  double moving_mps = 0.1;
  // The escape ray must reach at least this far inside C_static before goal_margin_m [m].
  double min_escape_m = 0.5;
  // Half side of the box around the vehicle C_static is built in [m] (SPOT's code: 3).
  double box_half_m = 3.0;
  // The backup goal stays this far inside C_static along the ray [m].
  double goal_margin_m = 0.3;
  // C_static decomposition: robot radius 0.5 m, 4 CIRI rounds (the seed is the vehicle position).
  CorridorOptions polytope;
  // When the vehicle is within polytope.robot_radius_m of a static point, retry with this radius [m].
  double fallback_robot_radius_m = 0.3;
  // Escape direction field.
  CauchyFieldOptions field;
  // Backup tree: ST-RRT* stopping at its first solution; tree speed 0.6 vmax (SPOT's code: "MINCO at
  // 0.6 vmax"; durations come from the node times), goal clearance relaxed to 0.5 m (the goal is
  // a refuge next to moving obstacles; the dynamic edge check still applies).
  StRrtOptions tree = DefaultBackupTreeOptions();
  // Sample budget of the backup tree [samples] (SPOT's code: 1.5 s wall clock in SPOT's code).
  std::int64_t max_samples = 1500;
  // Path -> corridor -> MINCO (speed limit vmax; the tree's speed sets the pace).
  PathTrajectoryOptions trajectory = DefaultBackupPathOptions();
  // Polytope containment tolerance of the escape lines [m].
  double straight_tolerance_m = 0.05;
};

// Which kind of backup trajectory was produced.
enum class BackupStatus {
  kTreeTrajectory,  // ST-RRT* + corridor + MINCO
  kStraight,        // escape line inside C_static (accelerate to vmax, then rest)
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
  // What happened (which candidate and why).
  std::string message;
  // First predicted conflict of the chosen candidate after its start [s] (+inf: none in window).
  double first_conflict_s = std::numeric_limits<double>::infinity();
  // Number of candidates scored.
  int candidates = 0;
};

// One backup candidate and its score (see 5. above).
struct EscapeCandidate {
  BackupStatus status = BackupStatus::kFailed;
  PiecewisePolynomial trajectory;
  std::vector<PathNode> path;
  Corridor corridor;
  std::string note;
  double first_conflict_s = std::numeric_limits<double>::infinity();  // [s] after start
  double clearance_m = std::numeric_limits<double>::infinity();       // min over the window [m]
  double score = 0.0;
};

// Fill first_conflict_s, clearance_m and score of c (c.trajectory starts at start.t_s).
void ScoreEscape(EscapeCandidate& c, const State& start, const Vec3& escape_dir, const Vec3& goal,
                 const ClearanceMap& map, const BackupOptions& options = {});

// True when a is preferred to b (conflict-free first, then later conflict, then higher score).
bool BetterEscape(const EscapeCandidate& a, const EscapeCandidate& b);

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

// The escape heading: dir when its ray reaches min_escape_m + goal_margin_m inside poly, else the
// nearest of line_headings horizontal rotations of dir (0, +1, -1, +2, -2, ... steps) that does;
// dir itself when none does.
Vec3 EscapeHeading(const HPolytope& poly, const Vec3& p, const Vec3& dir, const BackupOptions& options = {});

// The whole backup plan from request.start (the vehicle's committed state) among request.cloud
// and request.obstacles, with `map` the clearance map of request.cloud. Never throws.
BackupResult PlanBackup(const PlanRequest& request, const ClearanceMap& map, Rng& rng,
                        const BackupOptions& options = {});

}  // namespace spot
