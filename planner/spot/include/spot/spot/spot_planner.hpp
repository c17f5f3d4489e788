// SPOT: Spatio-Temporal Obstacle-free Trajectory planning (ICRA 2026), the planner in the loop.
// Paper Sec. III-A (pipeline and FSM), III-B..D (ST-RRT*, ST corridor, MINCO), III-E (backup);
// docs/spot.md and docs/algorithms.md.
//
// State machine (one plan() call per planning period):
//   Idle -> Initial.
//   Initial: ST-RRT* from request.start to the goal (initial_samples), corridor of the first 6 m of
//     the path, MINCO minimum-jerk with durations from the node times, starting at request.start.
//     Success -> Incremental: commit target = trajectory at commit_fraction T; the tree is re-rooted
//     there. Failure -> Hover (a braking trajectory to rest) and retry every cycle; with the backup
//     enabled, Backup after initial_failures_before_backup consecutive failures ("fails to find a
//     feasible path within the time budget") or as soon as the hover is unsafe.
//   Incremental: safety monitor on the active trajectory every cycle (safety_monitor.hpp):
//     urgent -> Backup (or, without backup, Initial); later -> Initial. Otherwise the tree is
//     evaluated against the new cloud (invalid nodes pruned, orphans repaired); near the commit
//     target (it will be passed before the next cycle) the corridor and trajectory are rebuilt from
//     the refined path starting at request.start and a new commit target is set; else the tree is
//     refined (refine_samples). No solution at the commit target -> Initial.
//   Backup: backup_planner.hpp. Every backup cycle (and on entering Backup) first tries a
//     goal-directed plan (the Initial pipeline, backup_goal_samples) and, when it passes the
//     monitor, switches to Initial -> Incremental at once (paper Fig. 1 d; deviation from
//     SPOT's code's "within 1 m of the backup goal -> Initial", which waited for a refuge that moved
//     with every replan). Otherwise any monitor violation on the backup trajectory plans a new
//     backup; when the backup is REACHED (the vehicle within backup_reached_m of the backup goal
//     and slower than backup_reached_speed_mps, or the backup trajectory has ended) and still
//     safe -> Hover (this cycle's goal attempt was the Initial that failed; entering Initial again
//     would only re-run it).
//   Hover (while awaiting a path): retries Initial every cycle (a retry is not a new replan).
//     With the backup enabled it enters Backup when holding here is unsafe by the one safety
//     criterion (safety_criterion.hpp: the monitor's, not a stricter one: a hover the monitor
//     would accept is kept), or after initial_failures_before_backup failures unless the goal
//     region itself is occupied (every GoalRegionPoints point closer than the tree's goal
//     clearance to an obstacle now): then SPOT holds where it is, a safe standoff, until the goal
//     frees, instead of cycling through backups that cannot help.
//   GoalReached: within goal_reached_m of the goal; keeps the trajectory.
// ST-RRT* may end its path at any point of the goal region (goal_region_m around the goal, inside
// the scenario's success ball), not only at the goal itself.
// PlanResult::mode_switches lists every mode entered in the call (the trace keeps them; the loop
// counts flights, not entries: results/SCHEMA.md "replans", "backups").
//
// Budgets are counts (deterministic): samples for the trees, evaluations for the optimiser.
// Faithfulness: the backup is enabled and only static points build C_static and the static
// kd-tree (SPOT's released code disables the backup and puts dynamic points into the kd-tree).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "spot/backup/backup_planner.hpp"
#include "spot/backup/trajectory_tools.hpp"
#include "spot/collision/clearance.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/rng.hpp"
#include "spot/spot/safety_monitor.hpp"
#include "spot/st_rrt/st_rrt_star.hpp"

namespace spot {

// Every parameter of SPOT (defaults: docs/spot.md, at vmax = 1 m/s).
struct SpotOptions {
  // Method name reported by name() (spot or spot-nobackup).
  std::string_view name = "spot";
  // Top speed vmax [m/s] (the optimiser's speed limit; the tree runs at 0.75 vmax, see tree).
  double max_speed_mps = 1.0;
  // Acceleration limit of the optimiser [m/s^2].
  double max_accel_mps2 = 2.0;
  // Planning period [s] (SPOT's planner runs at 5 Hz).
  double period_s = 0.2;
  // Backup mode on (spot) or off (spot-nobackup).
  bool enable_backup = true;
  // ST-RRT* (tree speed 0.75 m/s, w = 0.75, dt in [0.5, 2] s, r_min 1.0, r_max 1.5, 5 % goal,
  // 25 % local box +-6 m, informed sampling after the first solution).
  StRrtOptions tree;
  // Clearance map (sensing range 6 m, r_max 1.5 m, hash grid 2 m / 0.1 s / 8 s).
  ClearanceOptions clearance;
  // The clearance map is built from the cloud downsampled to this voxel [m] (0, the default: the
  // full cloud, exact distances; the corridor always uses the full cloud). With a voxel a query can
  // read up to voxel sqrt(3) more clearance than there is (cloud_filter.hpp); 0.1 m cost up to
  // 0.17 m of a 0.5 m margin, and the full cloud costs 3 % more instructions (docs/spot.md).
  double map_voxel_m = 0.0;
  // Initial-mode sample budget [samples]. SPOT's code spends 0.4 s of wall clock; see the .cpp for
  // how the count was chosen.
  int initial_samples = 2000;
  // Incremental-mode refinement per cycle [samples] (SPOT: 0.3 s of wall clock).
  int refine_samples = 150;
  // Incremental refinement pauses while the tree holds this many nodes [count] (every node is
  // re-checked each cycle, so this bounds the cost of a cycle).
  int max_tree_nodes = 3000;
  // Re-attach orphans when evaluating the tree against a new cloud.
  bool evaluate_repair = true;
  // Path -> corridor (6 m, 0.2 s, 2 s windows, robot radius 0.5 m) -> MINCO (s = 3, 1e4 / 1e5).
  PathTrajectoryOptions trajectory;
  // Every CIRI polytope (corridors, C_static, the backup's corridor) as SPOT's code builds it
  // (WithCodesCiri: SUPER's seed ellipsoid and FIRI's MVIE run; the default since 2026-12-23);
  // false: our seed and the exact John ellipsoid between rounds, as the builds before (docs/spot.md
  // "Spatio-temporal corridor").
  bool codes_ciri = true;
  // Commit target at this fraction of the new trajectory's duration [-].
  double commit_fraction = 0.5;
  // Safety monitor (0.1 s samples over 0.5 T, 0.5 m, 3 s; hover 3.5 m / 1.0 m).
  SafetyMonitorOptions monitor;
  // Backup planner (C_static +-3 m, CAPF k = 5, tree at 0.6 vmax, straight at 0.5 vmax).
  BackupOptions backup;
  // The backup is reached within this distance of the backup goal [m] ...
  double backup_reached_m = 1.0;
  // ... at a speed below this [m/s] (or when the backup trajectory has ended).
  double backup_reached_speed_mps = 0.2;
  // ST-RRT* may end at any free point within this distance of the goal [m] (set_context caps it
  // at 0.7 x the scenario's goal tolerance; 0: the goal itself).
  double goal_region_m = 0.7;
  // Sample budget of the goal-directed attempt made in every backup cycle [samples].
  int backup_goal_samples = 1000;
  // Consecutive Initial failures (while hovering) that trigger Backup [count].
  int initial_failures_before_backup = 2;
  // Goal reached within this distance [m].
  double goal_reached_m = 0.5;
  // Deceleration of the braking (hover) trajectory [m/s^2].
  double brake_decel_mps2 = 1.0;
};

// The clearance map SPOT plans one cycle with: from `cloud` (downsampled only when
// options.map_voxel_m > 0), the sensor at sensor_origin, unseen space free beyond
// sensing_range_m + r_max. With the defaults its distances are the exact distances to the cloud's
// points, up to the hash grid's time bin (clearance.hpp, st_hash_grid.hpp).
ClearanceMap SpotClearanceMap(const PointCloud& cloud, const Vec3& sensor_origin, double sensing_range_m,
                              const SpotOptions& options);

// SPOT as a Planner (methods `spot` and, with enable_backup = false, `spot-nobackup`).
class SpotPlanner final : public Planner {
 public:
  // A planner with the given options; options.trajectory.optimizer limits follow max_speed_mps and
  // max_accel_mps2.
  explicit SpotPlanner(const SpotOptions& options = SpotOptions{});
  std::string_view name() const override { return options_.name; }
  double period_s() const override { return options_.period_s; }
  // The vehicle radius (the tree is rebuilt by reset), and the goal region capped at 0.7 x the scenario's success ball.
  void set_context(const PlannerContext& context) override;
  void reset(std::uint64_t seed) override;
  PlanResult plan(const PlanRequest& request) override;

  // Current mode.
  PlannerMode mode() const { return mode_; }
  // Options in use.
  const SpotOptions& options() const { return options_; }
  // The current commit target time [s] (NaN when none).
  double commit_time_s() const { return commit_t_s_; }
  // The current backup goal [m] (valid in Backup mode).
  const Vec3& backup_goal() const { return backup_goal_; }

 private:
  // One planning cycle's shared inputs.
  struct Cycle;
  // Mode handlers; each fills `out` and may switch mode.
  void run_initial(Cycle& c, PlanResult& out, bool is_retry);
  // The Initial pipeline with `samples`: on a trajectory that passes the monitor, accept it into
  // `out` and return true; else `why` and false (no mode change, nothing accepted).
  bool try_goal_plan(Cycle& c, PlanResult& out, int samples, std::string* why);
  // Backup: the goal attempt; true when it succeeded (mode is Incremental).
  bool backup_goal_attempt(Cycle& c, PlanResult& out);
  // Entering Backup: goal attempt, else a backup plan.
  void backup_cycle(Cycle& c, PlanResult& out);
  void run_incremental(Cycle& c, PlanResult& out);
  void run_backup(Cycle& c, PlanResult& out);
  void run_hover(Cycle& c, PlanResult& out);
  // True when every point of the goal region is closer than the tree's goal clearance to an
  // obstacle now (no goal path can end there).
  bool goal_occupied(const Cycle& c) const;
  // Plan a backup trajectory (the caller has entered Backup).
  void plan_backup(Cycle& c, PlanResult& out);
  // Enter a mode (recorded in out.mode_switches).
  void enter(PlannerMode m, PlanResult& out);
  // Accept a new normal-mode trajectory: commit target, tree re-root.
  void accept(Cycle& c, PathTrajectoryResult&& pt, PlanResult& out);
  // Hover: brake (new trajectory) unless already at rest on a hover trajectory.
  void brake(Cycle& c, PlanResult& out, const std::string& why);

  SpotOptions options_;
  Rng rng_;
  StRrtStar tree_;
  // The goal region in use: options_.goal_region_m, capped by set_context [m].
  double goal_region_m_ = 0.0;
  PlannerMode mode_ = PlannerMode::kIdle;
  bool initial_entered_ = false;
  int initial_failures_ = 0;
  double commit_t_s_ = 0.0;
  Vec3 commit_p_ = Vec3::Zero();
  Vec3 backup_goal_ = Vec3::Zero();
  double backup_end_s_ = 0.0;
  bool hovering_on_brake_ = false;
};

}  // namespace spot
