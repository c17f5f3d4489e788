#include "spot/backup/trajectory_tools.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/minco/minco.hpp"

namespace spot {

const char* to_string(PathTrajectoryStatus s) {
  switch (s) {
    case PathTrajectoryStatus::kOptimized: return "optimized";
    case PathTrajectoryStatus::kFallback: return "fallback";
    case PathTrajectoryStatus::kEmptyPath: return "empty_path";
    case PathTrajectoryStatus::kCorridorFailed: return "corridor_failed";
    case PathTrajectoryStatus::kOptimizerFailed: return "optimizer_failed";
  }
  return "unknown";
}

std::vector<PathNode> AnchorPath(const State& start, const std::vector<PathNode>& path,
                                 double min_dt_s) {
  std::vector<PathNode> out;
  out.reserve(path.size() + 1);
  out.push_back(PathNode{start.p, start.t_s});
  // The tree's root is the committed state; the vehicle's actual start differs from it by at most
  // one planning period of flight, so the root is replaced rather than kept as an extra node.
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!path[i].p.allFinite() || !std::isfinite(path[i].t_s)) continue;
    if (path[i].t_s < out.back().t_s + min_dt_s) continue;
    out.push_back(path[i]);
  }
  if (out.size() < 2 && path.size() >= 2) {
    // Every node was too early: keep the last one, retimed at the minimum duration, so a short
    // path still yields a trajectory (the end stays where the tree wanted to go).
    PathNode last = path.back();
    last.t_s = std::max(last.t_s, start.t_s + std::max(min_dt_s, 0.5));
    if (last.p.allFinite()) out.push_back(last);
  }
  return out;
}

namespace {

// Boundary matrix (p, v, a) of a state for MINCO s = 3.
MincoJerk::Boundary BoundaryOf(const Vec3& p, const Vec3& v, const Vec3& a) {
  MincoJerk::Boundary b;
  b.col(0) = p;
  b.col(1) = v;
  b.col(2) = a;
  return b;
}

// Largest speed and acceleration sampled every 0.05 s.
void PeakDynamics(const PiecewisePolynomial& traj, double* vmax_seen, double* amax_seen) {
  *vmax_seen = 0.0;
  *amax_seen = 0.0;
  for (double t = traj.t_begin(); t <= traj.t_end() + 1e-9; t += 0.05) {
    *vmax_seen = std::max(*vmax_seen, traj.velocity(t).norm());
    *amax_seen = std::max(*amax_seen, traj.acceleration(t).norm());
  }
}

// Soft penalties do not bound speed and acceleration: a short piece (a truncated corridor, close
// node times) can give a curve the vehicle cannot track (seen in closed loop: a controller upset
// into the ground). Such trajectories are refused.
bool Trackable(const PiecewisePolynomial& traj, const PathTrajectoryOptions& options,
               std::string* why) {
  if (!traj.all_finite()) return false;
  double v = 0.0, a = 0.0;
  PeakDynamics(traj, &v, &a);
  const bool ok = v <= options.fallback_limit_factor * options.optimizer.max_speed_mps &&
                  a <= options.fallback_limit_factor * options.optimizer.max_accel_mps2;
  if (!ok)
    *why = "refused: speed " + std::to_string(v) + " m/s, accel " + std::to_string(a) + " m/s^2";
  return ok;
}

}  // namespace

PathTrajectoryResult PathToTrajectory(const State& start, const std::vector<PathNode>& path,
                                      const PointCloud& cloud,
                                      const PathTrajectoryOptions& options) {
  PathTrajectoryResult r;
  r.path = AnchorPath(start, path, options.min_piece_duration_s);
  if (r.path.size() < 2) {
    r.status = PathTrajectoryStatus::kEmptyPath;
    r.message = "path has fewer than two usable nodes";
    return r;
  }
  StCorridorResult cr = BuildSpatioTemporalCorridor(r.path, cloud, options.corridor);
  std::string notes;
  if (cr.status != CorridorStatus::kSuccess && options.truncate_at_failed_segment &&
      cr.failed_segment >= 1 && cr.failed_segment < static_cast<int>(r.path.size()) - 1) {
    // The segments before the failing one are fine: fly those and stop at the failing segment's
    // first node (the tree certified it at its time); the next cycles replace the trajectory.
    notes = std::string("corridor truncated at segment ") + std::to_string(cr.failed_segment) +
            " (" + to_string(cr.status) + ")";
    r.path.resize(cr.failed_segment + 1);
    cr = BuildSpatioTemporalCorridor(r.path, cloud, options.corridor);
  }
  if (cr.status != CorridorStatus::kSuccess || cr.corridor.polytopes.empty() ||
      cr.corridor.nodes.size() != cr.corridor.polytopes.size() + 1) {
    r.status = PathTrajectoryStatus::kCorridorFailed;
    r.message = std::string("corridor: ") + to_string(cr.status) + " at segment " +
                std::to_string(cr.failed_segment) + (cr.message.empty() ? "" : ": " + cr.message);
    return r;
  }
  r.corridor = std::move(cr.corridor);
  const std::vector<PathNode>& nodes = r.corridor.nodes;
  const int n = static_cast<int>(r.corridor.polytopes.size());
  std::vector<double> durations(n);
  std::vector<Vec3> waypoints;
  waypoints.reserve(n > 0 ? n - 1 : 0);
  for (int i = 0; i < n; ++i) {
    durations[i] = nodes[i + 1].t_s - nodes[i].t_s;
    if (!(durations[i] > 0.0)) {
      r.status = PathTrajectoryStatus::kCorridorFailed;
      r.message = "corridor nodes are not strictly increasing in time";
      return r;
    }
    if (i > 0) waypoints.push_back(nodes[i].p);
  }
  State goal;
  goal.p = nodes.back().p;
  goal.t_s = nodes.back().t_s;
  State s0 = start;
  s0.t_s = nodes.front().t_s;

  TrajOptResult opt =
      OptimizeInCorridor(s0, goal, r.corridor.polytopes, durations, waypoints, options.optimizer);
  r.evaluations = opt.evaluations;
  const bool opt_ok = (opt.status == TrajOptStatus::kSuccess ||
                       opt.status == TrajOptStatus::kNoProgress) &&
                      !opt.trajectory.empty() && opt.trajectory.all_finite() &&
                      std::isfinite(opt.cost) &&
                      opt.max_corridor_violation_m <= options.max_corridor_violation_m;
  std::string refusal;
  if (opt_ok && Trackable(opt.trajectory, options, &refusal)) {
    r.trajectory = std::move(opt.trajectory);
    r.status = PathTrajectoryStatus::kOptimized;
    r.message = notes;
    return r;
  }
  std::string why = (notes.empty() ? "" : notes + "; ") + "optimizer: " + to_string(opt.status);
  if (!opt.message.empty()) why += " (" + opt.message + ")";
  if (opt.status == TrajOptStatus::kSuccess || opt.status == TrajOptStatus::kNoProgress)
    why += ", corridor violation " + std::to_string(opt.max_corridor_violation_m) + " m";
  if (!refusal.empty()) why += ", " + refusal;
  if (options.fallback_unoptimized) {
    // The minimum-jerk curve through the corridor nodes themselves: the nodes are centres of free
    // spheres, so this is the tree's own path made smooth; it is what the optimiser started from.
    MincoJerk minco;
    minco.set_conditions(BoundaryOf(s0.p, s0.v, s0.a), BoundaryOf(goal.p, goal.v, goal.a), n);
    Eigen::Matrix3Xd q(3, std::max(0, n - 1));
    for (int i = 0; i + 1 < n; ++i) q.col(i) = waypoints[i];
    Eigen::VectorXd T(n);
    for (int i = 0; i < n; ++i) T[i] = durations[i];
    if (minco.set_parameters(q, T)) {
      PiecewisePolynomial traj = minco.trajectory(s0.t_s);
      std::string fallback_refusal;
      const bool trackable = Trackable(traj, options, &fallback_refusal);
      if (!fallback_refusal.empty()) why += "; fallback " + fallback_refusal;
      if (trackable) {
        r.trajectory = std::move(traj);
        r.status = PathTrajectoryStatus::kFallback;
        r.message = why + "; fallback: unoptimised MINCO through the corridor nodes";
        return r;
      }
    }
  }
  r.status = PathTrajectoryStatus::kOptimizerFailed;
  r.message = why;
  return r;
}

PiecewisePolynomial BrakingTrajectory(const State& start, const Aabb& bounds, double decel_mps2,
                                      double min_duration_s) {
  const double speed = start.v.norm();
  const double T = std::max(min_duration_s, 2.0 * speed / std::max(decel_mps2, 1e-3));
  State end;
  end.t_s = start.t_s + T;
  end.p = start.p + 0.5 * T * start.v;
  // Stay inside the planning volume (the quintic may overshoot slightly; the box is a soft aim).
  if ((bounds.hi.array() > bounds.lo.array()).all())
    end.p = end.p.cwiseMax(bounds.lo).cwiseMin(bounds.hi);
  if (!end.p.allFinite()) end.p = start.p;
  State a = start;
  a.j.setZero();
  return PiecewisePolynomial::QuinticBetween(a, end);
}

PiecewisePolynomial StraightTrajectory(const State& start, const Vec3& goal, double speed_mps,
                                       double min_duration_s) {
  const double d = (goal - start.p).norm();
  const double T = std::max(min_duration_s, 1.875 * d / std::max(speed_mps, 1e-3));
  State end;
  end.p = goal;
  end.t_s = start.t_s + T;
  State a = start;
  a.j.setZero();
  return PiecewisePolynomial::QuinticBetween(a, end);
}

double MaxPolytopeViolation(const PiecewisePolynomial& traj, const HPolytope& poly, double t0_s,
                            double t1_s, double dt_s) {
  double worst = -std::numeric_limits<double>::infinity();
  if (traj.empty() || poly.num_faces() == 0) return worst;
  const int n = std::max(1, static_cast<int>(std::ceil((t1_s - t0_s) / std::max(dt_s, 1e-3))));
  for (int k = 0; k <= n; ++k) {
    const double t = t0_s + (t1_s - t0_s) * k / n;
    worst = std::max(worst, poly.max_violation(traj.position(t)));
  }
  return worst;
}

}  // namespace spot
