#include "spot/spot/safety_monitor.hpp"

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
  const ConflictScan scan = ScanConflicts(trajectory, t_now_s, map, options.criterion);
  rep.min_distance_m = scan.min_distance_m;
  if (scan.safe()) return rep;
  rep.t_violation_s = scan.t_conflict_s;
  rep.verdict = (scan.t_conflict_s - t_now_s < options.urgent_within_s) ? SafetyVerdict::kUrgent
                                                                        : SafetyVerdict::kLater;
  return rep;
}

bool HoverIsUnsafe(const Vec3& p, double t_now_s, const ClearanceMap& map, const SafetyMonitorOptions& options) {
  return !ScanHold(p, t_now_s, map, options.criterion).safe();
}

}  // namespace spot
