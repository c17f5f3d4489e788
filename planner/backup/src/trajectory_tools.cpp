#include "spot/backup/trajectory_tools.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/core/dynamic_limits.hpp"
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

DynamicLimits LimitsOf(const PathTrajectoryOptions& options) {
  return DynamicLimits{options.optimizer.max_speed_mps, options.optimizer.max_accel_mps2};
}

// The hard caps and the corridor tolerance of the one flyability check (dynamic_limits.hpp): soft
// penalties do not bound speed and acceleration, so every trajectory is checked densely before it
// is handed over.
FlyabilityRules RulesOf(const PathTrajectoryOptions& options) {
  FlyabilityRules rules;
  rules.caps = LimitsOf(options);
  rules.max_corridor_violation_m = options.max_corridor_violation_m;
  return rules;
}

// An optimiser result: usable when it converged (or made no progress) with a finite cost.
FlyabilityCheck CheckOptimized(const TrajOptResult& o, const PathTrajectoryOptions& options) {
  const bool solver_ok = (o.status == TrajOptStatus::kSuccess || o.status == TrajOptStatus::kNoProgress) &&
                         std::isfinite(o.cost);
  return CheckFlyable(o.trajectory, RulesOf(options), solver_ok, o.max_corridor_violation_m);
}

// Everything but the caps passed (the optimiser converged inside its corridor).
bool Converged(const FlyabilityCheck& c) {
  return c.verdict == Flyability::kFlyable || c.verdict == Flyability::kAboveCaps;
}

std::string Refusal(const TrajectoryPeaks& peaks) {
  return "refused: speed " + std::to_string(peaks.speed_mps) + " m/s, accel " +
         std::to_string(peaks.accel_mps2) + " m/s^2";
}

// Duration scale that brings sampled peaks back under the caps (speed scales with 1/k, acceleration
// with 1/k^2 for a pure time scaling; the boundary states keep it approximate, hence the rounds).
double RetimeFactor(const TrajectoryPeaks& peaks, const PathTrajectoryOptions& options) {
  const DynamicLimits lim = LimitsOf(options);
  const double kv = peaks.speed_mps / std::max(lim.max_speed_mps, 1e-6);
  const double ka = std::sqrt(peaks.accel_mps2 / std::max(lim.max_accel_mps2, 1e-6));
  return std::max(1.1, 1.05 * std::max(kv, ka));
}

// The optimisation problem of one corridor: boundary states, piece durations and inner waypoints.
struct CorridorProblem {
  State s0, goal;
  std::vector<double> durations;
  std::vector<Vec3> waypoints;
  int pieces = 0;
};

// Builds r->corridor along r->path; on failure of a later segment (with truncation enabled) the
// path is cut at that segment and the corridor rebuilt. Sets r->status/message and returns false
// when no usable corridor results; *notes receives the truncation remark.
bool BuildCorridorForPath(const PointCloud& cloud, const PathTrajectoryOptions& options,
                          PathTrajectoryResult* r, std::string* notes) {
  StCorridorResult cr = BuildSpatioTemporalCorridor(r->path, cloud, options.corridor);
  if (cr.status != CorridorStatus::kSuccess && options.truncate_at_failed_segment &&
      cr.failed_segment >= 1 && cr.failed_segment < static_cast<int>(r->path.size()) - 1) {
    // The segments before the failing one are fine: fly those and stop at the failing segment's
    // first node (the tree certified it at its time); the next cycles replace the trajectory.
    *notes = std::string("corridor truncated at segment ") + std::to_string(cr.failed_segment) +
             " (" + to_string(cr.status) + ")";
    r->path.resize(cr.failed_segment + 1);
    cr = BuildSpatioTemporalCorridor(r->path, cloud, options.corridor);
  }
  if (cr.status != CorridorStatus::kSuccess || cr.corridor.polytopes.empty() ||
      cr.corridor.nodes.size() != cr.corridor.polytopes.size() + 1) {
    r->status = PathTrajectoryStatus::kCorridorFailed;
    r->message = std::string("corridor: ") + to_string(cr.status) + " at segment " +
                 std::to_string(cr.failed_segment) + (cr.message.empty() ? "" : ": " + cr.message);
    return false;
  }
  r->corridor = std::move(cr.corridor);
  return true;
}

// Piece durations and inner waypoints from the corridor's nodes; false (with r->status/message)
// when the node times are not strictly increasing.
bool SetUpCorridorProblem(const State& start, PathTrajectoryResult* r, CorridorProblem* pb) {
  const std::vector<PathNode>& nodes = r->corridor.nodes;
  const int n = static_cast<int>(r->corridor.polytopes.size());
  pb->pieces = n;
  pb->durations.assign(n, 0.0);
  pb->waypoints.reserve(n > 0 ? n - 1 : 0);
  for (int i = 0; i < n; ++i) {
    pb->durations[i] = nodes[i + 1].t_s - nodes[i].t_s;
    if (!(pb->durations[i] > 0.0)) {
      r->status = PathTrajectoryStatus::kCorridorFailed;
      r->message = "corridor nodes are not strictly increasing in time";
      return false;
    }
    if (i > 0) pb->waypoints.push_back(nodes[i].p);
  }
  pb->goal.p = nodes.back().p;
  pb->goal.t_s = nodes.back().t_s;
  pb->s0 = start;
  pb->s0.t_s = nodes.front().t_s;
  return true;
}

// Above the caps: a stiffer retry, then re-timed retries (never a slack). True (with r filled)
// when one of them is flyable.
bool RetryWithinCaps(const CorridorProblem& pb, TrajectoryPeaks peaks,
                     const PathTrajectoryOptions& options, const std::string& notes,
                     PathTrajectoryResult* r) {
  TrajOptOptions stiff = options.optimizer;
  stiff.weight_dynamics *= options.stiff_weight_factor;
  std::vector<double> T = pb.durations;
  for (int round = 0; round <= options.max_retime_rounds; ++round) {
    if (round > 0) {
      const double k = RetimeFactor(peaks, options);
      for (double& d : T) d *= k;
    }
    TrajOptResult again =
        OptimizeInCorridor(pb.s0, pb.goal, r->corridor.polytopes, T, pb.waypoints, stiff);
    r->evaluations += again.evaluations;
    const FlyabilityCheck check = CheckOptimized(again, options);
    if (!Converged(check)) continue;
    peaks = check.peaks;
    if (check.ok()) {
      r->trajectory = std::move(again.trajectory);
      r->status = PathTrajectoryStatus::kOptimized;
      r->message = notes + (notes.empty() ? "" : "; ") +
                   (round == 0 ? "stiffer retry within the caps"
                               : "re-timed x" + std::to_string(T[0] / pb.durations[0]) +
                                     " within the caps");
      return true;
    }
  }
  return false;
}

// Why the optimiser's result was not used.
std::string OptimizerFailure(const TrajOptResult& opt, const std::string& notes,
                             const std::string& refusal) {
  std::string why = (notes.empty() ? "" : notes + "; ") + "optimizer: " + to_string(opt.status);
  if (!opt.message.empty()) why += " (" + opt.message + ")";
  if (opt.status == TrajOptStatus::kSuccess || opt.status == TrajOptStatus::kNoProgress)
    why += ", corridor violation " + std::to_string(opt.max_corridor_violation_m) + " m";
  if (!refusal.empty()) why += ", " + refusal;
  return why;
}

// The minimum-jerk curve through the corridor nodes themselves: the nodes are centres of free
// spheres, so this is the tree's own path made smooth; it is what the optimiser started from.
// True (with r filled) when it, or a re-timed version, is flyable; else a refusal is added to *why.
bool UnoptimizedFallback(const CorridorProblem& pb, const PathTrajectoryOptions& options,
                         std::string* why, PathTrajectoryResult* r) {
  const int n = pb.pieces;
  const State& s0 = pb.s0;
  const State& goal = pb.goal;
  MincoJerk minco;
  minco.set_conditions(BoundaryOf(s0.p, s0.v, s0.a), BoundaryOf(goal.p, goal.v, goal.a), n);
  Eigen::Matrix3Xd q(3, std::max(0, n - 1));
  for (int i = 0; i + 1 < n; ++i) q.col(i) = pb.waypoints[i];
  Eigen::VectorXd T(n);
  for (int i = 0; i < n; ++i) T[i] = pb.durations[i];
  std::string fallback_refusal;
  for (int round = 0; round <= options.max_retime_rounds; ++round) {
    if (!minco.set_parameters(q, T)) break;
    PiecewisePolynomial traj = minco.trajectory(s0.t_s);
    const FlyabilityCheck check = CheckFlyable(traj, RulesOf(options));
    if (check.verdict == Flyability::kAboveCaps) fallback_refusal = Refusal(check.peaks);
    if (check.ok()) {
      r->trajectory = std::move(traj);
      r->status = PathTrajectoryStatus::kFallback;
      r->message = *why + "; fallback: unoptimised MINCO through the corridor nodes" +
                   (round > 0 ? " (re-timed)" : "");
      return true;
    }
    if (!traj.all_finite()) break;
    T *= RetimeFactor(check.peaks, options);
  }
  if (!fallback_refusal.empty()) *why += "; fallback " + fallback_refusal;
  return false;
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
  std::string notes;
  if (!BuildCorridorForPath(cloud, options, &r, &notes)) return r;
  CorridorProblem pb;
  if (!SetUpCorridorProblem(start, &r, &pb)) return r;

  TrajOptResult opt = OptimizeInCorridor(pb.s0, pb.goal, r.corridor.polytopes, pb.durations,
                                         pb.waypoints, options.optimizer);
  r.evaluations = opt.evaluations;
  const FlyabilityCheck first = CheckOptimized(opt, options);
  std::string refusal;
  if (first.verdict == Flyability::kAboveCaps) {
    refusal = Refusal(first.peaks);
    if (RetryWithinCaps(pb, first.peaks, options, notes, &r)) return r;
  } else if (first.ok()) {
    r.trajectory = std::move(opt.trajectory);
    r.status = PathTrajectoryStatus::kOptimized;
    r.message = notes;
    return r;
  }
  std::string why = OptimizerFailure(opt, notes, refusal);
  if (options.fallback_unoptimized && UnoptimizedFallback(pb, options, &why, &r)) return r;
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

PiecewisePolynomial BrakingTrajectory(const State& start, const Aabb& bounds,
                                      const DynamicLimits& limits, double decel_mps2,
                                      double min_duration_s) {
  double T = std::max(min_duration_s, 2.0 * start.v.norm() / std::max(decel_mps2, 1e-3));
  PiecewisePolynomial traj;
  for (int round = 0; round <= 12; ++round) {
    traj = BrakingTrajectory(start, bounds, decel_mps2, T);
    if (WithinLimits(traj, limits)) return traj;
    T *= 1.25;
  }
  return traj;
}

namespace {

// A quintic piece's coefficients (lowest power first) and a constant-velocity piece's.
PiecewisePolynomial::Coeffs QuinticCoeffs(const State& a, const State& b) {
  return PiecewisePolynomial::QuinticBetween(a, b).coeffs().front();
}
PiecewisePolynomial::Coeffs CruiseCoeffs(const Vec3& p, const Vec3& v) {
  PiecewisePolynomial::Coeffs c = PiecewisePolynomial::Coeffs::Zero(3, 6);
  c.col(0) = p;
  c.col(1) = v;
  return c;
}

}  // namespace

PiecewisePolynomial EscapeLineTrajectory(const State& start, const Vec3& dir_in, double length_m,
                                         const DynamicLimits& limits,
                                         const EscapeLineOptions& options) {
  const double dn = dir_in.norm();
  if (!(dn > 1e-9) || !(length_m >= options.min_length_m) || !start.p.allFinite() ||
      !start.v.allFinite() || !start.a.allFinite())
    return {};
  const Vec3 dir = dir_in / dn;
  const double a_use = std::max(1e-3, options.accel_fraction * limits.max_accel_mps2);
  double scale = 1.0;
  for (int round = 0; round < 8; ++round, scale *= 1.2) {
    for (double vc = limits.max_speed_mps; vc >= options.min_cruise_mps; vc *= 0.85) {
      const Vec3 v1 = vc * dir;
      const double T1 = scale * std::max(0.3, 1.875 * (v1 - start.v).norm() / a_use);
      const Vec3 p1 = start.p + 0.5 * (start.v + v1) * T1 + start.a * T1 * T1 / 12.0;
      const double T3 = scale * std::max(0.3, 1.875 * vc / a_use);
      const double s1 = dir.dot(p1 - start.p);
      const double s3 = 0.5 * vc * T3;
      const double cruise = length_m - s1 - s3;
      if (cruise < 0.0) continue;
      const double T2 = cruise / vc;
      State a = start;
      a.j.setZero();
      State b;
      b.p = p1;
      b.v = v1;
      b.t_s = a.t_s + T1;
      State c = b;
      c.p = p1 + cruise * dir;
      c.t_s = b.t_s + T2;
      State d;
      d.p = c.p + s3 * dir;
      d.t_s = c.t_s + T3;
      std::vector<double> breaks{a.t_s, b.t_s};
      std::vector<PiecewisePolynomial::Coeffs> coeffs{QuinticCoeffs(a, b)};
      if (T2 > 1e-3) {
        breaks.push_back(c.t_s);
        coeffs.push_back(CruiseCoeffs(b.p, v1));
      } else {
        c = b;
        d.p = c.p + s3 * dir;
        d.t_s = c.t_s + T3;
      }
      breaks.push_back(d.t_s);
      coeffs.push_back(QuinticCoeffs(c, d));
      PiecewisePolynomial traj(std::move(breaks), std::move(coeffs));
      if (traj.all_finite() && WithinLimits(traj, limits)) return traj;
      break;  // this scale overshoots the caps: lengthen the transitions
    }
  }
  return {};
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
