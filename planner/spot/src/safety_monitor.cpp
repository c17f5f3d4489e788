#include "spot/spot/safety_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace spot {

const char* to_string(SafetyVerdict v) {
  switch (v) {
    case SafetyVerdict::kSafe: return "safe";
    case SafetyVerdict::kUrgent: return "urgent";
    case SafetyVerdict::kLater: return "later";
  }
  return "unknown";
}

SafetyReport CheckTrajectory(const PiecewisePolynomial& trajectory, double t_now_s,
                             const ClearanceMap& map, const SafetyMonitorOptions& options) {
  SafetyReport rep;
  if (trajectory.empty() || map.grid().empty()) return rep;
  double horizon =
      std::max(options.min_horizon_s, options.horizon_fraction * trajectory.duration());
  // Ends at rest inside the look-ahead: keep checking the hover at its end position.
  if (trajectory.t_end() < t_now_s + horizon)
    horizon = std::max(horizon, trajectory.t_end() + options.rest_hold_s - t_now_s);
  const double dt = std::max(options.sample_dt_s, 1e-3);
  const int n = static_cast<int>(std::ceil(horizon / dt));
  for (int k = 0; k <= n; ++k) {
    const double t = t_now_s + std::min(k * dt, horizon);
    // Before its start and after its end the trajectory holds its end states (vehicle at rest).
    const double d = map.dynamic_distance(trajectory.position(t), t);
    rep.min_distance_m = std::min(rep.min_distance_m, d);
    if (d < options.min_dynamic_distance_m && rep.verdict == SafetyVerdict::kSafe) {
      rep.t_violation_s = t;
      rep.verdict = (t - t_now_s < options.urgent_within_s) ? SafetyVerdict::kUrgent
                                                            : SafetyVerdict::kLater;
      // The first violation decides; the minimum is still of interest for logs but not needed.
      break;
    }
  }
  return rep;
}

double HoverClosestApproach(const Vec3& p, const PointCloud& cloud,
                            const SafetyMonitorOptions& options) {
  double best = std::numeric_limits<double>::infinity();
  const double r2 = options.hover_radius_m * options.hover_radius_m;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_dynamic(i)) continue;
    const Vec3 d = cloud.points[i] - p;
    if (d.squaredNorm() > r2) continue;
    const Vec3& v = cloud.velocities[i];
    // Closest approach of d + v t for t in [0, horizon].
    const double vv = v.squaredNorm();
    const double t = std::clamp(vv > 0.0 ? -d.dot(v) / vv : 0.0, 0.0, options.hover_horizon_s);
    best = std::min(best, (d + t * v).norm());
  }
  return best;
}

bool HoverIsUnsafe(const Vec3& p, const PointCloud& cloud, const SafetyMonitorOptions& options) {
  return HoverClosestApproach(p, cloud, options) < options.hover_min_approach_m;
}

}  // namespace spot
