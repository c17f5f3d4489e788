#include "spot/backup/backup_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spot {

StRrtOptions DefaultBackupTreeOptions() {
  StRrtOptions o;
  o.stop_at_first_solution = true;
  // The backup's speed is set by the tree: the trajectory's durations come from the node times, so
  // a tree speed of 0.6 vmax is what makes the backup fly "at 0.6 vmax" (the optimiser keeps the
  // vehicle's own limit vmax as its penalty bound).
  o.tree_speed_mps = 0.6;
  o.time_weight_mps = 0.6;
  // The refuge lies next to moving obstacles by construction; 0.5 m keeps the safety monitor's
  // margin at the goal while the nodes on the way still need r_min.
  o.goal_min_clearance_m = 0.5;
  // The backup starts next to an obstacle: with r_min = 1 m the root's small sphere has almost no
  // admissible neighbour and the tree cannot grow out (observed in closed loop). The dynamic edge
  // check (0.5 m) and the corridor (0.5 m robot radius) still apply.
  o.r_min_m = 0.6;
  // The backup box is +-3 m: a local box of the same size is the whole sampling volume anyway.
  o.local_box_half_m = 3.0;
  return o;
}

const char* to_string(BackupStatus s) {
  switch (s) {
    case BackupStatus::kTreeTrajectory: return "tree_trajectory";
    case BackupStatus::kStraight: return "straight";
    case BackupStatus::kBraking: return "braking";
    case BackupStatus::kFailed: return "failed";
  }
  return "unknown";
}

double RayExitDistance(const HPolytope& poly, const Vec3& origin, const Vec3& dir) {
  double s_exit = std::numeric_limits<double>::infinity();
  for (int i = 0; i < poly.num_faces(); ++i) {
    const Vec3 a = poly.A.row(i).transpose();
    const double slack = poly.b[i] - a.dot(origin);
    if (slack < 0.0) return 0.0;  // origin outside this face
    const double rate = a.dot(dir);
    if (rate > 1e-12) s_exit = std::min(s_exit, slack / rate);
  }
  return s_exit;
}

std::vector<Vec3> StaticPoints(const PointCloud& cloud) {
  std::vector<Vec3> out;
  out.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.is_dynamic(i)) out.push_back(cloud.points[i]);
  return out;
}

namespace {

// The +-half box around p, clipped to bounds but always containing p.
Aabb BoxAround(const Vec3& p, double half_m, const Aabb& bounds) {
  Aabb box{p.array() - half_m, p.array() + half_m};
  if ((bounds.hi.array() > bounds.lo.array()).all()) {
    box.lo = box.lo.cwiseMax(bounds.lo).cwiseMin(p);
    box.hi = box.hi.cwiseMin(bounds.hi).cwiseMax(p);
  }
  return box;
}

}  // namespace

PolytopeResult BuildStaticPolytope(const Vec3& p, const std::vector<Vec3>& static_points,
                                   const Aabb& bounds, const BackupOptions& options) {
  const Aabb box = BoxAround(p, options.box_half_m, bounds);
  // Only points that can touch the box matter; the rest would only cost time in CIRI.
  const double reach = options.polytope.robot_radius_m;
  std::vector<Vec3> near;
  near.reserve(static_points.size());
  for (const Vec3& q : static_points)
    if ((q.array() >= box.lo.array() - reach).all() && (q.array() <= box.hi.array() + reach).all())
      near.push_back(q);
  CorridorOptions copt = options.polytope;
  copt.clip_to_bounds = false;
  PolytopeResult r = BuildPolytope(p, p, near, box, copt);
  if (r.status == CorridorStatus::kSeedInCollision &&
      options.fallback_robot_radius_m < copt.robot_radius_m) {
    copt.robot_radius_m = options.fallback_robot_radius_m;
    r = BuildPolytope(p, p, near, box, copt);
    if (r.status == CorridorStatus::kSuccess)
      r.message = "built with the fallback robot radius " + std::to_string(copt.robot_radius_m);
  }
  return r;
}

Vec3 BackupGoal(const HPolytope& poly, const Vec3& p, const Vec3& dir,
                const BackupOptions& options) {
  double s = RayExitDistance(poly, p, dir);
  if (!std::isfinite(s)) s = options.box_half_m;
  return p + std::max(0.0, s - options.goal_margin_m) * dir;
}

BackupResult PlanBackup(const PlanRequest& request, const ClearanceMap& map, Rng& rng,
                        const BackupOptions& options) {
  BackupResult r;
  const State& start = request.start;
  if (!start.p.allFinite() || !start.v.allFinite() || !std::isfinite(start.t_s)) {
    r.status = BackupStatus::kFailed;
    r.message = "backup: non-finite start state";
    return r;
  }
  const double vmax = options.max_speed_mps;

  // 1. C_static from the static points only (the paper: "incorporating only static obstacles").
  const PolytopeResult poly = BuildStaticPolytope(start.p, StaticPoints(request.cloud),
                                                  request.bounds, options);
  const bool have_poly = poly.status == CorridorStatus::kSuccess;
  if (have_poly) r.static_polytope = poly.polytope;

  // 2. Escape direction (CAPF over the tracked boxes), 3. backup goal on the ray.
  r.escape_direction =
      EscapeDirection(start.p, start.v, request.obstacles, request.goal, options.field);
  if (have_poly) {
    r.backup_goal = BackupGoal(poly.polytope, start.p, r.escape_direction, options);
  } else {
    // Without C_static (the vehicle sits within the fallback radius of a static point) the box
    // alone bounds the goal; the tree and the corridor still check every point.
    const HPolytope box = HPolytope::FromAabb(BoxAround(start.p, options.box_half_m,
                                                        request.bounds));
    r.backup_goal = BackupGoal(box, start.p, r.escape_direction, options);
  }
  std::string notes = have_poly ? "" : "C_static failed (" + std::string(to_string(poly.status)) +
                                           "); ";

  // 4. ST-RRT* to the backup goal (first solution), corridor, MINCO (tree at 0.6 vmax).
  if ((r.backup_goal - start.p).norm() > 1e-3) {
    StRrtStar tree(options.tree);
    StRrtProblem problem;
    problem.start = start.p;
    problem.t_start_s = start.t_s;
    problem.goal = r.backup_goal;
    problem.bounds = BoxAround(start.p, options.box_half_m, request.bounds);
    const StRrtResult tr = tree.plan(problem, map, rng, options.max_samples);
    r.work += tr.samples;
    if (tr.status == StRrtStatus::kSolved && tr.path.size() >= 2) {
      PathTrajectoryResult pt = PathToTrajectory(start, tr.path, request.cloud, options.trajectory);
      r.work += pt.evaluations;
      if (pt.ok()) {
        r.status = BackupStatus::kTreeTrajectory;
        r.trajectory = std::move(pt.trajectory);
        r.path = std::move(pt.path);
        r.corridor = std::move(pt.corridor.polytopes);
        r.message = notes + (pt.message.empty() ? "backup: tree" : "backup: tree, " + pt.message);
        return r;
      }
      notes += "tree path rejected: " + pt.message + "; ";
    } else {
      notes += std::string("backup tree: ") + to_string(tr.status) + "; ";
    }
  }

  // 5. Straight move inside C_static at straight_speed_fraction vmax. The escape direction comes
  //    first; when its line meets a moving obstacle (predicted dynamic distance below
  //    straight_min_dynamic_m), the direction is turned in straight_turn_step_deg steps, both
  //    ways, and the first safe line is taken (else the one with the largest predicted distance).
  if (have_poly) {
    const double speed = options.straight_speed_fraction * vmax;
    const double step = options.straight_turn_step_deg * 3.14159265358979323846 / 180.0;
    const int turns = std::max(0, static_cast<int>(std::floor(180.0 / options.straight_turn_step_deg)));
    double best_margin = -std::numeric_limits<double>::infinity();
    PiecewisePolynomial best;
    Vec3 best_goal = r.backup_goal, best_dir = r.escape_direction;
    for (int k = 0; k <= 2 * turns; ++k) {
      const int j = (k + 1) / 2;
      const double ang = (k % 2 == 1 ? 1.0 : -1.0) * j * step;
      if (k > 0 && j * step > 3.14159265358979323846 + 1e-9) continue;
      const Vec3 dir = Eigen::AngleAxisd(ang, Vec3::UnitZ()) * r.escape_direction;
      const Vec3 goal = BackupGoal(poly.polytope, start.p, dir, options);
      if ((goal - start.p).norm() < 1e-3) continue;
      PiecewisePolynomial traj = StraightTrajectory(start, goal, speed);
      if (!traj.all_finite()) continue;
      if (MaxPolytopeViolation(traj, poly.polytope, traj.t_begin(), traj.t_end(), 0.05) >
          options.straight_tolerance_m)
        continue;
      double margin = std::numeric_limits<double>::infinity();
      for (double t = traj.t_begin(); t <= traj.t_end() + 1e-9; t += 0.1)
        margin = std::min(margin, map.dynamic_distance(traj.position(t), t));
      if (margin > best_margin) {
        best_margin = margin;
        best = std::move(traj);
        best_goal = goal;
        best_dir = dir;
      }
      if (margin >= options.straight_min_dynamic_m) break;
    }
    if (!best.empty()) {
      r.status = BackupStatus::kStraight;
      r.trajectory = std::move(best);
      r.backup_goal = best_goal;
      r.escape_direction = best_dir;
      r.path = {PathNode{start.p, start.t_s}, PathNode{r.backup_goal, r.trajectory.t_end()}};
      r.corridor = {poly.polytope};
      r.message = notes + "backup: straight fallback";
      return r;
    }
    notes += "every straight move leaves C_static; ";
  }

  // 6. Nothing better: brake to rest.
  r.status = BackupStatus::kBraking;
  r.trajectory = BrakingTrajectory(start, request.bounds);
  r.backup_goal = r.trajectory.position(r.trajectory.t_end());
  r.path = {PathNode{start.p, start.t_s}, PathNode{r.backup_goal, r.trajectory.t_end()}};
  r.message = notes + "backup: braking";
  return r;
}

}  // namespace spot
