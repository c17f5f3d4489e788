#include "spot/backup/backup_planner.hpp"
#include "spot/core/headings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "spot/core/dynamic_limits.hpp"

namespace spot {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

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

PathTrajectoryOptions DefaultBackupPathOptions() {
  PathTrajectoryOptions o;
  o.corridor.near_root_window_s = 0.4;
  o.corridor.near_root_span_s = 1.2;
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

Vec3 EscapeHeading(const HPolytope& poly, const Vec3& p, const Vec3& dir, const BackupOptions& options) {
  const double need = options.min_escape_m + options.goal_margin_m;
  const int headings = std::max(1, options.line_headings);
  for (int k = 0; k < headings; ++k) {
    const Vec3 d = AlternatingHeading(dir, k, headings);
    if (RayExitDistance(poly, p, d) >= need) return d;
  }
  return dir;
}

void ScoreEscape(EscapeCandidate& c, const State& start, const Vec3& escape_dir, const Vec3& goal,
                 const ClearanceMap& map, const BackupOptions& options) {
  const ConflictScan scan = ScanConflicts(c.trajectory, start.t_s, map, options.safety);
  c.first_conflict_s = scan.safe() ? std::numeric_limits<double>::infinity() : scan.t_conflict_s - start.t_s;
  c.clearance_m = scan.min_distance_m;
  const Vec3 end = c.trajectory.position(c.trajectory.t_end());
  Vec3 dp = end - start.p;
  dp.z() = 0.0;
  const double toward_goal = (goal - start.p).norm() - (goal - end).norm();
  c.score = options.weight_escape * dp.dot(escape_dir) + options.weight_goal * toward_goal +
            options.weight_clearance * std::min(c.clearance_m, options.clearance_cap_m);
}

bool BetterEscape(const EscapeCandidate& a, const EscapeCandidate& b) {
  const bool a_free = !std::isfinite(a.first_conflict_s);
  const bool b_free = !std::isfinite(b.first_conflict_s);
  if (a_free != b_free) return a_free;
  if (!a_free && a.first_conflict_s != b.first_conflict_s)
    return a.first_conflict_s > b.first_conflict_s;
  return a.score > b.score;
}

namespace {

// The tree's trajectory toward the backup goal as a candidate, when the tree solves, the path
// becomes a trajectory and it keeps within the caps; else a note on *notes. Adds the samples
// and optimiser evaluations to *work.
void AddTreeCandidate(const PlanRequest& request, const Vec3& goal, const ClearanceMap& map, Rng& rng,
                      const BackupOptions& options, const DynamicLimits& limits,
                      std::vector<EscapeCandidate>* candidates, std::int64_t* work, std::string* notes) {
  const State& start = request.start;
  StRrtStar tree(options.tree);
  StRrtProblem problem;
  problem.start = start.p;
  problem.t_start_s = start.t_s;
  problem.goal = goal;
  problem.bounds = BoxAround(start.p, options.box_half_m, request.bounds);
  const StRrtResult tr = tree.plan(problem, map, rng, options.max_samples);
  *work += tr.samples;
  if (tr.status != StRrtStatus::kSolved || tr.path.size() < 2) {
    *notes += std::string("backup tree: ") + to_string(tr.status) + "; ";
    return;
  }
  PathTrajectoryResult pt = PathToTrajectory(start, tr.path, request.cloud, options.trajectory);
  *work += pt.evaluations;
  if (!pt.ok() || !WithinLimits(pt.trajectory, limits)) {
    *notes += "tree path rejected: " + pt.message + "; ";
    return;
  }
  EscapeCandidate c;
  c.status = BackupStatus::kTreeTrajectory;
  c.trajectory = std::move(pt.trajectory);
  c.path = std::move(pt.path);
  c.corridor = std::move(pt.corridor.polytopes);
  c.note = pt.message.empty() ? "tree" : "tree, " + pt.message;
  candidates->push_back(std::move(c));
}

// Escape lines over line_headings headings in the order 0, +1, -1, +2, -2, ... steps from the
// escape direction: per heading the longest of three ever shorter lines that stays in `region`.
void AddEscapeLineCandidates(const State& start, const Vec3& escape_dir, const HPolytope& region,
                             const BackupOptions& options, const DynamicLimits& limits,
                             std::vector<EscapeCandidate>* candidates) {
  const int headings = std::max(1, options.line_headings);
  for (int k = 0; k < headings; ++k) {
    const double ang = AlternatingAngle(k, headings);
    const Vec3 dir = AlternatingHeading(escape_dir, k, headings);
    double length = RayExitDistance(region, start.p, dir);
    if (!std::isfinite(length)) length = options.box_half_m;
    length = std::min(length, options.box_half_m) - options.goal_margin_m;
    for (int attempt = 0; attempt < 3 && length >= options.line.min_length_m; ++attempt) {
      PiecewisePolynomial traj = EscapeLineTrajectory(start, dir, length, limits, options.line);
      if (!traj.empty() &&
          MaxPolytopeViolation(traj, region, traj.t_begin(), traj.t_end(), 0.05) <= options.straight_tolerance_m) {
        EscapeCandidate c;
        c.status = BackupStatus::kStraight;
        c.trajectory = std::move(traj);
        c.note = "escape line " + std::to_string(static_cast<int>(std::lround(ang * 180.0 / kPi))) + " deg";
        candidates->push_back(std::move(c));
        break;
      }
      length *= 0.6;  // the start velocity carries the line out of the region: shorten it
    }
  }
}

// Braking to rest inside the bounds, when it keeps within the caps.
void AddBrakingCandidate(const PlanRequest& request, const BackupOptions& options, const DynamicLimits& limits,
                         std::vector<EscapeCandidate>* candidates) {
  if (request.start.v.norm() <= options.moving_mps) return;  // braking in place is no backup
  EscapeCandidate c;
  c.status = BackupStatus::kBraking;
  c.trajectory = BrakingTrajectory(request.start, request.bounds, limits, options.brake_decel_mps2);
  c.note = "braking";
  if (WithinLimits(c.trajectory, limits)) candidates->push_back(std::move(c));
}

// Score every candidate; the index of the best (the first predicted conflict over the window,
// then the documented preference), -1 when there is none.
int PickBestEscape(std::vector<EscapeCandidate>* candidates, const PlanRequest& request, const Vec3& escape_dir,
                   const ClearanceMap& map, const BackupOptions& options) {
  int best = -1;
  for (int k = 0; k < static_cast<int>(candidates->size()); ++k) {
    EscapeCandidate& c = (*candidates)[k];
    ScoreEscape(c, request.start, escape_dir, request.goal, map, options);
    if (best < 0 || BetterEscape(c, (*candidates)[best])) best = k;
  }
  return best;
}

// The chosen candidate into *r: its trajectory, path (the straight start-end pair when it has
// none), corridor (C_static when it has none and C_static exists) and a message.
void TakeCandidate(EscapeCandidate& c, int candidates, const State& start, const PolytopeResult& poly,
                   const std::string& notes, BackupResult* r) {
  r->status = c.status;
  r->trajectory = std::move(c.trajectory);
  r->backup_goal = r->trajectory.position(r->trajectory.t_end());
  r->path = c.path.empty() ? std::vector<PathNode>{PathNode{start.p, start.t_s},
                                                  PathNode{r->backup_goal, r->trajectory.t_end()}}
                           : std::move(c.path);
  const bool have_poly = poly.status == CorridorStatus::kSuccess;
  r->corridor = c.corridor.empty() && have_poly ? Corridor{poly.polytope} : std::move(c.corridor);
  r->first_conflict_s = c.first_conflict_s;
  r->candidates = candidates;
  char buf[160];
  std::snprintf(buf, sizeof buf, "backup: %s (%d candidates, %s, score %.2f)", c.note.c_str(), r->candidates,
                std::isfinite(c.first_conflict_s) ? ("conflict in " + std::to_string(c.first_conflict_s) + " s").c_str()
                                                  : "conflict-free",
                c.score);
  r->message = notes + buf;
}

}  // namespace

BackupResult PlanBackup(const PlanRequest& request, const ClearanceMap& map, Rng& rng,
                        const BackupOptions& options) {
  BackupResult r;
  const State& start = request.start;
  if (!start.p.allFinite() || !start.v.allFinite() || !std::isfinite(start.t_s)) {
    r.status = BackupStatus::kFailed;
    r.message = "backup: non-finite start state";
    return r;
  }

  // 1. C_static from the static points only (the paper: "incorporating only static obstacles").
  //    Without it (the vehicle sits within the fallback radius of a static point) the box alone
  //    bounds the goal and the escape lines; the tree and the corridor still check every point.
  const PolytopeResult poly = BuildStaticPolytope(start.p, StaticPoints(request.cloud), request.bounds, options);
  const bool have_poly = poly.status == CorridorStatus::kSuccess;
  if (have_poly) r.static_polytope = poly.polytope;
  const HPolytope region =
      have_poly ? poly.polytope : HPolytope::FromAabb(BoxAround(start.p, options.box_half_m, request.bounds));
  std::string notes = have_poly ? "" : "C_static failed (" + std::string(to_string(poly.status)) + "); ";

  // 2. Escape direction (CAPF over the tracked boxes), 3. backup goal on the ray.
  // A backup always moves: an escape that would leave C_static at once turns to the nearest
  // heading that does not.
  r.escape_direction = EscapeHeading(
      region, start.p, EscapeDirection(start.p, start.v, request.obstacles, request.goal, options.field), options);
  r.backup_goal = BackupGoal(region, start.p, r.escape_direction, options);

  // 4. Candidates, every one within the caps and inside C_static (or the box): the tree's
  //    trajectory, escape lines (the escape direction first), braking when moving.
  const DynamicLimits limits{options.max_speed_mps, options.max_accel_mps2};
  std::vector<EscapeCandidate> candidates;
  if ((r.backup_goal - start.p).norm() > 1e-3)
    AddTreeCandidate(request, r.backup_goal, map, rng, options, limits, &candidates, &r.work, &notes);
  AddEscapeLineCandidates(start, r.escape_direction, region, options, limits, &candidates);
  AddBrakingCandidate(request, options, limits, &candidates);

  // 5. Score and choose.
  const int best = PickBestEscape(&candidates, request, r.escape_direction, map, options);
  if (best < 0) {
    r.status = BackupStatus::kFailed;
    r.message = notes + "backup: no candidate within the caps";
    return r;
  }
  TakeCandidate(candidates[best], static_cast<int>(candidates.size()), start, poly, notes, &r);
  return r;
}

}  // namespace spot
