#include "spot/collision/safety_criterion.hpp"

#include <algorithm>
#include <cmath>

namespace spot {

double SafetyWindowEnd(const PiecewisePolynomial& trajectory, double t0_s, const SafetyCriterion& criterion) {
  const double duration = trajectory.empty() ? 0.0 : trajectory.duration();
  const double t_end = trajectory.empty() ? t0_s : trajectory.t_end();
  return std::max(t0_s + std::max(criterion.min_horizon_s, criterion.horizon_fraction * duration),
                  t_end + criterion.rest_hold_s);
}

namespace {

// The scan over [t0, t_w] with the position given by `at` (a trajectory or a rest point).
template <typename PositionAt>
ConflictScan Scan(PositionAt at, double t0_s, double t_w, const ClearanceMap& map, const SafetyCriterion& criterion) {
  ConflictScan s;
  // Beyond the grid's horizon there is no prediction: stop the window there (the scan of the
  // remaining time is the next cycle's, from a fresher cloud).
  t_w = std::min(t_w, map.prediction_end_s());
  s.t_window_end_s = t_w;
  if (map.grid().empty() || !(t_w >= t0_s)) return s;
  const double dt = std::max(criterion.sample_dt_s, 1e-3);
  const int n = static_cast<int>(std::ceil((t_w - t0_s) / dt - 1e-9));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(t0_s + k * dt, t_w);
    const double d = map.dynamic_distance(at(t), t);
    s.min_distance_m = std::min(s.min_distance_m, d);
    if (d < criterion.min_distance_m) {
      s.t_conflict_s = t;
      break;
    }
  }
  return s;
}

}  // namespace

ConflictScan ScanConflicts(const PiecewisePolynomial& trajectory, double t0_s, const ClearanceMap& map,
                           const SafetyCriterion& criterion) {
  if (trajectory.empty()) return ConflictScan{};
  // Before its start and after its end the trajectory holds its end states (vehicle at rest).
  return Scan([&](double t) { return trajectory.position(t); }, t0_s, SafetyWindowEnd(trajectory, t0_s, criterion),
              map, criterion);
}

ConflictScan ScanHold(const Vec3& p, double t0_s, const ClearanceMap& map, const SafetyCriterion& criterion) {
  const double t_w = t0_s + std::max(criterion.min_horizon_s, criterion.rest_hold_s);
  return Scan([&](double) { return p; }, t0_s, t_w, map, criterion);
}

}  // namespace spot
