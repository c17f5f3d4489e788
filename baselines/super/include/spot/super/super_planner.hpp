// The SUPER baseline (Ren et al., "Safety-assured high-speed navigation for MAVs", Science Robotics
// 2025), docs/baselines.md "SUPER"; methods `super-5` and `super-1` are this planner with different
// options. A static-world planner: every sensed point, moving or not, is an obstacle where it was
// seen (no motion compensation).
//
// One cycle (15 Hz):
//   1. fuse the newest scan into the occupancy map (occupancy_map.hpp, ray-cast clearing);
//   2. A* (grid_astar.hpp) from the start to a local goal at most `planning_horizon_m` away,
//      unknown space passable, occupied cells inflated by the robot radius;
//   3. exploratory corridor: CIRI polytopes (planner/corridor) around the path split into segments
//      of at most `segment_max_length_m`, box +- `corridor_bound_m`, unknown space free;
//      exploratory trajectory, ending at rest: SUPER's exploratory optimiser (`free_durations`,
//      the default; exploratory_optimizer.hpp): the durations and waypoints of MINCO minimum-snap
//      pieces at once, time-weighted, with SUPER's attractors and penalties (attitude included);
//      (free_durations false: MINCO minimum snap (s = 4, planner/minco) in the corridor over fixed
//      trapezoid durations, re-timed while above the caps or SUPER's attitude limits,
//      attitude_limits.hpp);
//   4. backup polytope (SUPER's code, `joint_backup`, the default): the exploratory trajectory is
//      followed from the start while the vehicle sees it, along a clear line of at most
//      `safe_corridor_length_m`; the one safe polytope is CIRI around the line from the start to
//      the farthest point seen. "Clear" and the polytope's obstacles: known-free space only (unknown
//      cells at the boundary of known space are obstacles); with the depth camera
//      (`safe_corridor_in_sight`) occupied cells only, as SUPER's code does for any sensor;
//   5. backup trajectory (backup_optimizer.hpp): SUPER's one optimisation of the branch time t_b,
//      the duration and the rest point of two MINCO pieces inside that polytope;
//      (joint_backup false: CIRI polytopes along the path's first `safe_corridor_length_m`, then the
//      latest of up to 9 branch points within `receding_distance_m` x 4 stop times whose two-piece
//      stop stays inside the polytope holding the branch point; docs/baselines.md "SUPER's backup")
//   6. commit exploratory[t_start, t_b] + backup (the exploratory trajectory alone when the vehicle
//      sees all of it). When a later replan fails the vehicle keeps flying this and, past t_b,
//      follows the backup to rest in known-free space (mode kBackup).
// A cycle without a safe backup commits nothing (kNoSolution): SUPER never flies a trajectory
// without a way to stop in known-free space.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "spot/core/planner.hpp"
#include "spot/minco/traj_opt.hpp"
#include "spot/super/attitude_limits.hpp"
#include "spot/super/backup_optimizer.hpp"
#include "spot/super/grid_astar.hpp"
#include "spot/super/occupancy_map.hpp"

namespace spot::super {

// How no-return beams are turned into free space. The closed loop's cloud holds hits only; a real
// lidar driver reports which beams returned nothing, which SUPER's map clears to the ray range.
// With `enabled`, every beam of this pattern that has no point in the scan is cleared to the range.
struct NoReturnModel {
  // Clear the beams without a return.
  bool enabled = true;
  // Beam pattern: rays per revolution, beams in elevation, elevation half-span [deg].
  int horizontal_rays = 360;
  int vertical_rays = 20;
  double elevation_half_deg = 30.0;
};

// Options of the SUPER planner. Defaults: docs/baselines.md "SUPER" (super-5).
struct SuperOptions {
  // Method name reported by name().
  std::string name = "super-5";
  // Dynamic limits [m/s, m/s^2, m/s^3].
  double max_speed_mps = 5.0;
  double max_accel_mps2 = 5.0;
  double max_jerk_mps3 = 120.0;
  // Attitude limits of SUPER's code (its click_smooth configuration, the one these defaults follow):
  // body rate [rad/s] and thrust interval [m/s^2] (attitude_limits.hpp). SUPER's exploratory
  // optimiser (the default) penalises them and its node test refuses a result beyond them; with
  // free_durations false an exploratory trajectory above them is re-timed. A backup above them is
  // refused. max_body_rate_radps <= 0 switches the penalties and the checks off.
  double max_body_rate_radps = 2.5;
  double min_thrust_mps2 = 6.0;
  double max_thrust_mps2 = 20.0;
  // Replanning period [s] (15 Hz).
  double period_s = 1.0 / 15.0;
  // Robot radius for map inflation and corridors [m] (the vehicle's collision radius).
  double robot_radius_m = 0.3;
  // Occupancy cell edge [m].
  double resolution_m = 0.1;
  // Local goal distance along the search [m].
  double planning_horizon_m = 7.0;
  // The backup branch point lies within this distance along the exploratory trajectory [m].
  double receding_distance_m = 4.0;
  // CIRI bounding box margin around each seed segment [m].
  double corridor_bound_m = 1.0;
  // Longest seed segment of a corridor [m].
  double segment_max_length_m = 1.2;
  // Length of path covered by the safe (known-free) corridor [m].
  double safe_corridor_length_m = 5.0;
  // Safe corridor from occupied cells only, cut where the path leaves the line of sight of its
  // start (SUPER's code), instead of known-free space only. set_context turns it on for the depth
  // camera, whose unseen space outside the field of view SUPER's line of sight counts as seen.
  bool safe_corridor_in_sight = false;
  // CIRI rounds.
  int ciri_iterations = 2;
  // CIRI as SUPER's code runs it (WithCodesCiri: its seed ellipsoid and FIRI's MVIE run); false
  // (default): our seed and the exact John ellipsoid between rounds (docs/deviations.md "CIRI":
  // measured, not yet the default).
  bool codes_ciri = false;
  // Lidar mount height above the body centre [m] (sensor origin of the scans).
  double sensor_mount_height_m = 0.4;
  // Sensor range [m] (rays are cut here).
  double sensor_range_m = 6.0;
  // No-return beam handling.
  NoReturnModel no_return;
  // A* budget [expansions].
  int astar_max_expansions = 60000;
  // Trajectory optimisation budget [cost evaluations] per re-timing round (free_durations false;
  // SUPER's exploratory run is capped at 3 000, exploratory_optimizer.hpp).
  int traj_max_evaluations = 200;
  // The L-BFGS implementation of the re-timed exploratory optimisation (free_durations false) and
  // of the branch-point scan's backups (joint_backup false); SUPER's own optimisers (the defaults)
  // run their own line searches. "nlopt" (default), "liblbfgs" (the lineage of the L-BFGS in SUPER's
  // own code; with fixed durations it changes SUPER's verdicts in the paper campaign, docs/
  // baselines.md "The optimiser of the fixed durations") or "lbfgspp".
  std::string optimizer = "nlopt";
  // SUPER's replan structure (its generateExpTraj): the path starts with the still-clear part of
  // the last committed trajectory (the guide) and A* searches only what the guide leaves of the
  // planning horizon. false (default, docs/baselines.md "Replan structure" says why): A* from the
  // start over the whole horizon every cycle.
  bool reuse_guide_path = false;
  // SUPER's escape from a start inside the inflated map (its PathSearch and
  // Astar::escapePathSearch): the nearest cell outside the inflation through cells not occupied,
  // A* from there, the exploratory corridor's start as a box around the vehicle up to it and the
  // backup polytope from it (SearchPolytopeOnPath, generateBackupTrajectory). false: such a cycle
  // fails ("start cell is inside the inflated map"), the builds before 2026-12-23.
  bool escape_search = true;
  // SUPER's backup (its generateBackupTrajectory and backup optimiser, backup_optimizer.hpp): one
  // polytope from the start to the farthest exploratory point the vehicle sees, and one optimisation
  // of the branch time, duration and rest point in it. false: the branch-point scan (step 5 above,
  // up to 9 branch points x 4 stop times over the safe corridor; docs/baselines.md "SUPER's backup").
  bool joint_backup = true;
  // SUPER's exploratory optimiser (its exp_traj_optimizer_s4.cpp, exploratory_optimizer.hpp): the
  // durations and waypoints optimised at once, time-weighted, with SUPER's waypoint attractors and
  // penalties, from the guide's time stamps. false: fixed trapezoid durations, re-timed in rounds
  // of 1.3x when the result is above the caps (`optimizer` chooses its L-BFGS), the default of the
  // builds before 2026-12-23. On by default since: it is SUPER's code, its super-5 and super-1 rates
  // are nearer the paper's, and a super-5 trial is cheaper (docs/baselines.md "SUPER's exploratory
  // trajectory" has the paired comparison).
  bool free_durations = true;
  // SUPER's joint backup as its code accepts it (JointBackupOptions' defaults: thrust in newtons,
  // its lbfgs.hpp line search, a failed line search and SUPER's node test refuse the backup).
  // false: LegacyJointBackupOptions, the default before 2026-12-23 (docs/baselines.md "SUPER's
  // backup").
  bool supers_backup = true;
  // Observer of the fixed-duration exploratory optimisations (free_durations false; SUPER's
  // exploratory optimiser does not call it), for tools that record problems; empty: none.
  TrajOptObserver trajopt_observer;
  // An optimised exploratory trajectory leaving its corridor by more than this is rejected [m]
  // (spot::CheckFlyable, dynamic_limits.hpp).
  double max_corridor_violation_m = 0.05;
  // Within this distance of the goal and slower than 0.2 m/s the planner reports kGoalReached [m].
  double goal_reached_m = 0.3;
  // Extra margin the map grows beyond the request's planning volume [m].
  double map_margin_m = 1.0;
};

// Default options of `super-5` (5 m/s) and `super-1` (1 m/s; acceleration and jerk as super-5,
// docs/baselines.md fixes only the top speed).
SuperOptions Super5Options();
SuperOptions Super1Options();

// A planned exploratory + backup pair (exposed for tests and traces).
struct SuperPlan {
  // Exploratory trajectory (ends at rest at the local goal, may enter unknown space).
  PiecewisePolynomial exploratory;
  // Backup trajectory (two pieces from t_b, ends at rest inside backup_polytope; empty when the
  // exploratory trajectory is committed whole).
  PiecewisePolynomial backup;
  // The committed trajectory: exploratory on [t_start, t_b], then the backup.
  PiecewisePolynomial committed;
  // Branch time t_b [s].
  double branch_time_s = 0.0;
  // Exploratory corridor and safe corridor (joint_backup: the one backup polytope).
  Corridor exploratory_corridor;
  Corridor safe_corridor;
  // The safe polytope the backup stays in.
  HPolytope backup_polytope;
  // Path behind the trajectory.
  std::vector<Vec3> path;
  // The guide: samples of the last committed trajectory the path starts with (after the start;
  // SuperOptions::reuse_guide_path), empty when A* searched from the start.
  std::vector<Vec3> guide;
  // The first path point outside the inflated map when the path starts inside it (the escape
  // search, SuperOptions::escape_search): SUPER's backup polytope starts there, not at the vehicle.
  std::optional<Vec3> shifted_start;
};

// The last A* search of a planner and what its result depends on: the map (by a version the planner
// bumps whenever it changes the map), the start and goal cells and the planning volume.
struct GridSearchMemo {
  std::uint64_t map_version = 0;
  Index3 start{}, goal{};
  int max_radius_cells = 0;
  Aabb bounds;
  GridSearchResult result;
};

// The SUPER planner (one instance per trial).
class SuperPlanner : public Planner {
 public:
  explicit SuperPlanner(SuperOptions options = Super5Options());
  ~SuperPlanner() override;

  std::string_view name() const override { return options_.name; }
  double period_s() const override { return options_.period_s; }
  // The vehicle radius, the sensor's mount, range and lidar beam pattern (no-return handling);
  // a depth camera turns on safe_corridor_in_sight.
  void set_context(const PlannerContext& context) override;
  void reset(std::uint64_t seed) override;
  PlanResult plan(const PlanRequest& request) override;

  // The map (null before the first plan).
  const OccupancyMap* map() const { return map_.get(); }
  // The last successful plan, if any.
  const std::optional<SuperPlan>& last_plan() const { return last_plan_; }
  // Options in use.
  const SuperOptions& options() const { return options_; }

  // Fuse a cloud captured from `sensor_origin` (creates the map over `bounds` on first use).
  void integrate(const PointCloud& cloud, const Vec3& sensor_origin, const Aabb& bounds);
  // Plan exploratory + backup from `start` toward `goal` on the current map (no scan fusion).
  // Returns std::nullopt and sets *why on failure; *work counts A* expansions and optimiser calls.
  std::optional<SuperPlan> plan_once(const State& start, const Vec3& goal, const Aabb& bounds,
                                     std::string* why, std::int64_t* work) const;

 private:
  SuperOptions options_;
  LbfgsBackend backend_ = TrajOptOptions{}.backend;  // set from options_.optimizer
  std::unique_ptr<OccupancyMap> map_;
  std::optional<SuperPlan> last_plan_;
  double last_stamp_s_ = -1e300;
  PlannerMode mode_ = PlannerMode::kIdle;
  // Unit directions of the no-return beam pattern (v-major), filled on the first scan.
  std::vector<Vec3> beam_directions_;
  // A*'s reusable memory and its last search (caches: plan_once stays logically const). Scans
  // arrive at a lower rate than the 15 Hz replans, so between two scans a replan often searches
  // the same map from the same start cell to the same goal cell: the memo repeats that result.
  mutable GridAStarWorkspace astar_workspace_;
  mutable std::optional<GridSearchMemo> search_memo_;
  // Bumped by every change of the map (a fused scan, the cleared body volume, a new map).
  std::uint64_t map_version_ = 0;
};

// Backup trajectory from `branch` (a state at branch.t_s) to rest inside `polytope`: two MINCO
// minimum-snap pieces, braking along the current velocity with at most `max_accel_mps2`, the stop
// point kept `margin_m` inside the polytope. Returns an empty trajectory when the result leaves the
// polytope (checked on a dense sample) or the optimisation fails.
// `backend` minimises it (SuperOptions::optimizer). With `attitude`, a result that fails SUPER's
// attitude test on its 12 + 1 samples per piece (attitude_limits.hpp) is refused too.
PiecewisePolynomial BackupToRest(const State& branch, const HPolytope& polytope, double max_speed_mps,
                                 double max_accel_mps2, double max_jerk_mps3, double margin_m = 0.05,
                                 LbfgsBackend backend = TrajOptOptions{}.backend,
                                 const std::optional<AttitudeLimits>& attitude = std::nullopt);

// The attitude limits of `options` (nullopt when max_body_rate_radps <= 0: no check).
std::optional<AttitudeLimits> SuperAttitudeLimits(const SuperOptions& options);
// The planner's speed and acceleration caps and attitude test in SUPER's sampled penalties.
void ApplySuperLimits(const SuperOptions& options, SampledPenaltyOptions* penalties);
// The joint backup the planner runs: SUPER's acceptance (supers_backup) or the fixed-duration builds'
// (LegacyJointBackupOptions), with the planner's limits.
JointBackupOptions SuperJointBackupOptions(const SuperOptions& options);

// Durations of the pieces of a polyline flown from speed v0 to rest with a trapezoidal speed
// profile (limits vmax, amax), one per segment [s].
std::vector<double> TrapezoidDurations(const std::vector<Vec3>& polyline, double v0_mps,
                                       double vmax_mps, double amax_mps2);

// SUPER's guide for its exploratory optimiser: the polyline sampled every `spacing_m` (its vertices
// kept) and the time of each sample from the start on the trapezoidal profile of
// TrapezoidDurations (SUPER stamps its A* path by its point-mass allocator, simplePMTimeAllocator).
void GuideSamples(const std::vector<Vec3>& polyline, double v0_mps, double vmax_mps, double amax_mps2,
                  double spacing_m, std::vector<Vec3>* points, std::vector<double>* stamps_s);

// `traj` truncated at t (pieces after t dropped, the piece holding t shortened); t inside its range.
// The head is joined to the backup by spot::Concatenate (piecewise_polynomial.hpp).
PiecewisePolynomial TruncateAt(const PiecewisePolynomial& traj, double t_s);

}  // namespace spot::super
