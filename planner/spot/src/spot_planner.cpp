#include "spot/spot/spot_planner.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <utility>

#include "spot/core/dynamic_limits.hpp"
#include "spot/spot/cloud_filter.hpp"

namespace spot {

// Budgets. SPOT's code gives the tree 0.4 s (initial), 0.3 s (refine per cycle) and 1.5 s (backup)
// of wall clock on a desktop i7. A batch simulator needs counts. Our ST-RRT* draws on the order of
// 1e4-1e5 samples/s here (bench/micro/spot_bench.cpp and the st_rrt benchmarks), so 0.4 s would be
// thousands of samples; but SPOT's wall-clock loop also pays for ROS messaging and visualisation,
// and in the paper's 16 m arena the first solution needs a few hundred samples. We choose
// initial = 2000 samples (first solution plus informed refinement), refine = 150 samples per
// 0.2 s cycle (3000 over a 4 s commit interval), backup = 1500 samples, first solution only.
// The counts keep the median planning call under 10 ms (the target) and are fixed, so every run
// of a seed gives the same flight.

namespace {

// The trajectory options of one request: every corridor polytope is intersected with the planning
// bounds (the seed box is clipped to them, ciri.hpp SeedBox), so the optimised trajectory, which
// stays in its corridor, stays inside the arena (the comparison's rules, outcome out_of_bounds).
PathTrajectoryOptions WithinBounds(PathTrajectoryOptions options, const Aabb& bounds) {
  options.corridor.ciri.clip_to_bounds = true;
  options.corridor.ciri.bounds = bounds;
  return options;
}

}  // namespace

ClearanceMap SpotClearanceMap(const PointCloud& cloud, const Vec3& sensor_origin, double sensing_range_m,
                              const SpotOptions& options) {
  ClearanceOptions copt = options.clearance;
  copt.sensing_range_m = sensing_range_m;
  // The full cloud by default: within the 0.5 m monitor margin, a 0.1 m voxel's 0.17 m error was
  // a third of the margin, and the full cloud costs little (the grid's bins are built lazily; 3 %
  // more instructions in a 30-obstacle trial, 21 % with the dense depth camera of pedestrians).
  if (!(options.map_voxel_m > 0.0)) return ClearanceMap::FromCloud(cloud, sensor_origin, copt);
  return ClearanceMap::FromCloud(DownsampleCloud(cloud, options.map_voxel_m), sensor_origin, copt);
}

struct SpotPlanner::Cycle {
  const PlanRequest& req;
  ClearanceMap map;
};

SpotPlanner::SpotPlanner(const SpotOptions& options)
    : options_(options), rng_(0), tree_(options.tree) {
  // SPOT's solver settings (L-BFGS memory 8, stall stop; the cost, weights and budgets unchanged).
  options_.trajectory.optimizer = SpotSolverSettings(options_.trajectory.optimizer);
  options_.backup.trajectory.optimizer = SpotSolverSettings(options_.backup.trajectory.optimizer);
  options_.trajectory.optimizer.max_speed_mps = options_.max_speed_mps;
  options_.trajectory.optimizer.max_accel_mps2 = options_.max_accel_mps2;
  // One safety criterion: the backup's candidates are judged by the monitor's.
  options_.backup.safety = options_.monitor.criterion;
  goal_region_m_ = options_.goal_region_m;
  options_.backup.max_speed_mps = options_.max_speed_mps;
  options_.backup.max_accel_mps2 = options_.max_accel_mps2;
  options_.backup.trajectory.optimizer.max_speed_mps = options_.max_speed_mps;
  options_.backup.trajectory.optimizer.max_accel_mps2 = options_.max_accel_mps2;
  if (options_.codes_ciri) {
    options_.trajectory.corridor.ciri = WithCodesCiri(options_.trajectory.corridor.ciri);
    options_.backup.trajectory.corridor.ciri = WithCodesCiri(options_.backup.trajectory.corridor.ciri);
    options_.backup.polytope = WithCodesCiri(options_.backup.polytope);
  }
}

void SpotPlanner::set_context(const PlannerContext& context) {
  options_.tree.robot_radius_m = context.vehicle_radius_m;
  goal_region_m_ = std::min(options_.goal_region_m, 0.7 * context.goal_tolerance_m);
}

void SpotPlanner::reset(std::uint64_t seed) {
  rng_ = Rng(seed);
  tree_ = StRrtStar(options_.tree);
  mode_ = PlannerMode::kIdle;
  initial_entered_ = false;
  initial_failures_ = 0;
  commit_t_s_ = 0.0;
  commit_p_.setZero();
  backup_goal_.setZero();
  backup_end_s_ = 0.0;
  hovering_on_brake_ = false;
}

void SpotPlanner::enter(PlannerMode m, PlanResult& out) {
  mode_ = m;
  out.mode_switches.push_back(m);
  if (m == PlannerMode::kInitial) initial_entered_ = true;
}

PlanResult SpotPlanner::plan(const PlanRequest& request) {
  PlanResult out;
  try {
    Cycle c{request, SpotClearanceMap(request.cloud, request.measured.p, request.sensing_range_m, options_)};
    // At the goal, or at the goal region's edge while its centre is occupied (where a path to a
    // free point of the region ends).
    const double to_goal = (request.measured.p - request.goal).norm();
    const bool at_goal = to_goal < options_.goal_reached_m ||
                         (to_goal < goal_region_m_ + 0.05 &&
                          c.map.clearance_capped(request.goal, request.t_now_s, options_.tree.goal_min_clearance_m) <
                              options_.tree.goal_min_clearance_m);
    if (mode_ == PlannerMode::kGoalReached || at_goal) {
      if (mode_ != PlannerMode::kGoalReached) enter(PlannerMode::kGoalReached, out);
      out.status = PlanStatus::kKeepTrajectory;
    } else {
      switch (mode_) {
        case PlannerMode::kIdle:
        case PlannerMode::kInitial:
          enter(PlannerMode::kInitial, out);
          run_initial(c, out, false);
          break;
        case PlannerMode::kIncremental: run_incremental(c, out); break;
        case PlannerMode::kBackup: run_backup(c, out); break;
        case PlannerMode::kHover: run_hover(c, out); break;
        case PlannerMode::kGoalReached: break;
      }
    }
  } catch (const std::exception& e) {
    // A planner bug must not end the campaign: report it and stop the vehicle.
    PlanResult err;
    err.mode_switches = std::move(out.mode_switches);
    err.work = out.work;
    mode_ = PlannerMode::kHover;
    err.mode_switches.push_back(PlannerMode::kHover);
    err.trajectory = BrakingTrajectory(request.start, request.bounds,
                                       DynamicLimits{options_.max_speed_mps, options_.max_accel_mps2},
                                       options_.brake_decel_mps2);
    err.status = PlanStatus::kNewTrajectory;
    err.message = std::string("exception: ") + e.what() + "; braking";
    hovering_on_brake_ = true;
    out = std::move(err);
  }
  // Hard caps (dynamic_limits.hpp): every trajectory SPOT hands over is within 1.05 x its caps.
  // The builders already guarantee it; this is the last line, a braking stop within the caps.
  const DynamicLimits limits{options_.max_speed_mps, options_.max_accel_mps2};
  if (out.status == PlanStatus::kNewTrajectory && !WithinLimits(out.trajectory, limits)) {
    out.trajectory =
        BrakingTrajectory(request.start, request.bounds, limits, options_.brake_decel_mps2);
    out.path.clear();
    out.corridor.clear();
    out.message += "; above the caps, replaced by braking";
  }
  out.mode = mode_;
  return out;
}

void SpotPlanner::accept(Cycle& c, PathTrajectoryResult&& pt, PlanResult& out) {
  const PiecewisePolynomial& traj = pt.trajectory;
  commit_t_s_ = traj.t_begin() + options_.commit_fraction * traj.duration();
  commit_p_ = traj.position(commit_t_s_);
  if (!tree_.reroot_at(commit_p_, commit_t_s_, c.map)) {
    // The tree is gone (the commit point is blocked in the current map); the monitor and the
    // commit-time rebuild will send us to Initial if it stays so.
    out.message += (out.message.empty() ? "" : "; ") + std::string("re-root at commit blocked");
  }
  if (!pt.message.empty()) out.message += (out.message.empty() ? "" : "; ") + pt.message;
  out.status = PlanStatus::kNewTrajectory;
  out.trajectory = std::move(pt.trajectory);
  out.path = std::move(pt.path);
  out.corridor = std::move(pt.corridor.polytopes);
  hovering_on_brake_ = false;
}

void SpotPlanner::brake(Cycle& c, PlanResult& out, const std::string& why) {
  out.message += (out.message.empty() ? "" : "; ") + why;
  if (hovering_on_brake_ && !c.req.active.empty()) {
    out.status = PlanStatus::kKeepTrajectory;
    return;
  }
  out.trajectory = BrakingTrajectory(c.req.start, c.req.bounds,
                                     DynamicLimits{options_.max_speed_mps, options_.max_accel_mps2},
                                     options_.brake_decel_mps2);
  out.status = PlanStatus::kNewTrajectory;
  out.path.clear();
  out.corridor.clear();
  hovering_on_brake_ = true;
}

bool SpotPlanner::try_goal_plan(Cycle& c, PlanResult& out, int samples, std::string* why) {
  const PlanRequest& req = c.req;
  StRrtProblem problem;
  problem.start = req.start.p;
  problem.t_start_s = req.start.t_s;
  problem.goal = req.goal;
  problem.goal_radius_m = goal_region_m_;
  problem.bounds = req.bounds;
  const StRrtResult tr = tree_.plan(problem, c.map, rng_, samples);
  out.work += tr.samples;
  if (tr.status != StRrtStatus::kSolved) {
    *why = std::string("st-rrt*: ") + to_string(tr.status);
    return false;
  }
  PathTrajectoryResult pt = PathToTrajectory(req.start, tr.path, req.cloud,
                                            WithinBounds(options_.trajectory, req.bounds));
  out.work += pt.evaluations;
  if (!pt.ok()) {
    *why = pt.message;
    return false;
  }
  // The new trajectory must pass the monitor that would otherwise discard it next cycle.
  const SafetyReport rep = CheckTrajectory(pt.trajectory, req.start.t_s, c.map, options_.monitor);
  if (rep.verdict != SafetyVerdict::kSafe) {
    *why = std::string("trajectory fails the monitor (") + to_string(rep.verdict) + " at t=" +
           std::to_string(rep.t_violation_s) + ")";
    return false;
  }
  initial_failures_ = 0;
  accept(c, std::move(pt), out);
  return true;
}

void SpotPlanner::run_initial(Cycle& c, PlanResult& out, bool is_retry) {
  std::string why;
  if (try_goal_plan(c, out, options_.initial_samples, &why)) {
    enter(PlannerMode::kIncremental, out);
    return;
  }
  ++initial_failures_;
  if (mode_ != PlannerMode::kHover) enter(PlannerMode::kHover, out);
  brake(c, out, (is_retry ? "initial retry failed: " : "initial failed: ") + why);
}

void SpotPlanner::run_incremental(Cycle& c, PlanResult& out) {
  const PlanRequest& req = c.req;
  if (req.active.empty()) {
    enter(PlannerMode::kInitial, out);
    run_initial(c, out, false);
    return;
  }
  const SafetyReport rep = CheckTrajectory(req.active, req.t_now_s, c.map, options_.monitor);
  if (rep.verdict == SafetyVerdict::kUrgent) {
    out.message = "monitor: collision predicted at t=" + std::to_string(rep.t_violation_s);
    if (options_.enable_backup) {
      enter(PlannerMode::kBackup, out);
      backup_cycle(c, out);
    } else {
      enter(PlannerMode::kInitial, out);
      run_initial(c, out, false);
    }
    return;
  }
  if (rep.verdict == SafetyVerdict::kLater) {
    out.message = "monitor: late collision predicted at t=" + std::to_string(rep.t_violation_s);
    enter(PlannerMode::kInitial, out);
    run_initial(c, out, false);
    return;
  }
  // Re-check the tree against the new cloud first: the rebuild and the refinement both use it.
  tree_.evaluate(c.map, options_.evaluate_repair);
  const bool near_commit = req.start.t_s + options_.period_s >= commit_t_s_;
  if (near_commit) {
    std::string why = "no path at the commit target";
    if (tree_.has_solution()) {
      PathTrajectoryResult pt =
          PathToTrajectory(req.start, tree_.best_path(), req.cloud,
                           WithinBounds(options_.trajectory, req.bounds));
      out.work += pt.evaluations;
      if (pt.ok()) {
        const SafetyReport check =
            CheckTrajectory(pt.trajectory, req.start.t_s, c.map, options_.monitor);
        if (check.verdict == SafetyVerdict::kSafe) {
          accept(c, std::move(pt), out);
          return;
        }
        why = std::string("rebuilt trajectory fails the monitor (") + to_string(check.verdict) +
              ")";
      } else {
        why = "rebuild: " + pt.message;
      }
    }
    out.message = why;
    enter(PlannerMode::kInitial, out);
    run_initial(c, out, false);
    return;
  }
  // The tree is re-evaluated every cycle, so its size is the cost of a cycle: refinement stops at
  // max_tree_nodes (re-rooting at the next commit drops the past and makes room again).
  if (tree_.num_nodes() < options_.max_tree_nodes) {
    const StRrtResult tr = tree_.refine(c.map, rng_, options_.refine_samples);
    out.work += tr.samples;
  }
  out.status = PlanStatus::kKeepTrajectory;
}

void SpotPlanner::plan_backup(Cycle& c, PlanResult& out) {
  BackupResult br = PlanBackup(c.req, c.map, rng_, options_.backup);
  out.work += br.work;
  initial_failures_ = 0;
  if (br.status == BackupStatus::kFailed || br.trajectory.empty()) {
    enter(PlannerMode::kHover, out);
    brake(c, out, "backup failed: " + br.message);
    return;
  }
  backup_goal_ = br.backup_goal;
  backup_end_s_ = br.trajectory.t_end();
  out.message += (out.message.empty() ? "" : "; ") + br.message;
  out.status = PlanStatus::kNewTrajectory;
  out.trajectory = std::move(br.trajectory);
  out.path = std::move(br.path);
  out.corridor = std::move(br.corridor);
  hovering_on_brake_ = false;
}

bool SpotPlanner::backup_goal_attempt(Cycle& c, PlanResult& out) {
  // Paper Fig. 1 d: back to goal-directed planning as soon as a path to the goal exists. The
  // Initial pipeline runs with its own budget; a trajectory that passes the monitor ends Backup.
  std::string why;
  PlanResult trial;
  if (!try_goal_plan(c, trial, options_.backup_goal_samples, &why)) {
    out.work += trial.work;
    out.message += (out.message.empty() ? "" : "; ") + ("goal attempt: " + why);
    return false;
  }
  out.work += trial.work;
  enter(PlannerMode::kInitial, out);
  enter(PlannerMode::kIncremental, out);
  out.status = trial.status;
  out.trajectory = std::move(trial.trajectory);
  out.path = std::move(trial.path);
  out.corridor = std::move(trial.corridor);
  out.message += (out.message.empty() ? "" : "; ") + ("goal path safe, leaving backup" +
                                                      (trial.message.empty() ? "" : ": " + trial.message));
  return true;
}

void SpotPlanner::backup_cycle(Cycle& c, PlanResult& out) {
  if (backup_goal_attempt(c, out)) return;
  plan_backup(c, out);
}

void SpotPlanner::run_backup(Cycle& c, PlanResult& out) {
  const PlanRequest& req = c.req;
  if (backup_goal_attempt(c, out)) return;
  // Reached: at the backup goal at low speed (not merely passing within 1 m of it at cruise speed,
  // which braked escapes in mid-flight), or the backup trajectory has ended.
  const bool reached = (req.measured.p - backup_goal_).norm() < options_.backup_reached_m &&
                       req.measured.v.norm() < options_.backup_reached_speed_mps;
  const SafetyReport rep = req.active.empty()
                               ? SafetyReport{}
                               : CheckTrajectory(req.active, req.t_now_s, c.map, options_.monitor);
  if (rep.verdict != SafetyVerdict::kSafe || req.active.empty()) {
    out.message += (out.message.empty() ? "" : "; ") +
                   ("monitor: backup trajectory unsafe at t=" + std::to_string(rep.t_violation_s));
    enter(PlannerMode::kBackup, out);
    plan_backup(c, out);
    return;
  }
  if (reached || req.t_now_s >= backup_end_s_) {
    // The refuge is reached and still safe, but no goal path yet (the attempt above was the
    // Initial that failed): hover there (Hover retries Initial every cycle and re-enters Backup
    // when the hover becomes unsafe).
    initial_failures_ = 1;
    enter(PlannerMode::kHover, out);
    brake(c, out, "backup goal reached, no goal path yet");
    return;
  }
  out.status = PlanStatus::kKeepTrajectory;
}

bool SpotPlanner::goal_occupied(const Cycle& c) const {
  const double need = options_.tree.goal_min_clearance_m;
  for (const Vec3& q : GoalRegionPoints(c.req.goal, c.req.measured.p, goal_region_m_))
    if (c.map.clearance_capped(q, c.req.t_now_s, need) >= need) return false;
  return true;
}

void SpotPlanner::run_hover(Cycle& c, PlanResult& out) {
  if (options_.enable_backup) {
    const bool unsafe = HoverIsUnsafe(c.req.measured.p, c.req.t_now_s, c.map, options_.monitor);
    const bool no_path = initial_failures_ >= options_.initial_failures_before_backup;
    if (unsafe || (no_path && !goal_occupied(c))) {
      out.message = unsafe ? "hover unsafe" : "no path within the budget";
      enter(PlannerMode::kBackup, out);
      backup_cycle(c, out);
      return;
    }
    if (no_path) out.message = "goal region occupied: holding at a safe standoff";
  }
  run_initial(c, out, true);
}

}  // namespace spot
