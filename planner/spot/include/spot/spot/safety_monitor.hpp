// SPOT's safety monitor (docs/spot.md "State machine"; SPOT paper Sec. III-A: "evaluating the safety
// of the trajectory currently being executed"), as free functions.
//
// Trajectory check: sample the trajectory every sample_dt_s over [t_now, t_now + horizon] with
// horizon = max(min_horizon_s, horizon_fraction T) (T its duration; min_horizon_s = 3 s, our
// deviation from SPOT's 1 s, issue 10: a short trajectory still gets 3 s of look-ahead).
// When the trajectory ends (at rest) before t_now + horizon, the samples continue at its end
// position until t_end + rest_hold_s: hovering there must be safe too. At each sample the predicted
// distance to the dynamic points (constant velocity, the spatio-temporal hash grid) below
// min_dynamic_distance_m is a violation: within urgent_within_s of t_now it is URGENT (stop and go
// Backup), later it is a LATER violation (go Initial).
// Hover check: a dynamic point within hover_radius_m whose closest approach to the hovering vehicle
// (t >= 0, constant velocity, within hover_horizon_s) is below hover_min_approach_m.
#pragma once

#include <limits>

#include "spot/collision/clearance.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/point_cloud.hpp"

namespace spot {

// Parameters of the safety monitor (defaults: docs/spot.md).
struct SafetyMonitorOptions {
  // Sampling step along the trajectory [s].
  double sample_dt_s = 0.1;
  // Look-ahead as a fraction of the trajectory's duration [-].
  double horizon_fraction = 0.5;
  // Shortest look-ahead [s] (a nearly finished trajectory still gets its hold checked).
  double min_horizon_s = 3.0;
  // A trajectory ending inside the look-ahead is checked hovering at its end this long [s].
  double rest_hold_s = 3.0;
  // Predicted distance to a dynamic point below this is a violation [m].
  double min_dynamic_distance_m = 0.5;
  // A violation sooner than this after t_now is urgent [s].
  double urgent_within_s = 3.0;
  // Hover: dynamic points within this radius are considered [m].
  double hover_radius_m = 3.5;
  // Hover: a closest approach below this is unsafe [m].
  double hover_min_approach_m = 1.0;
  // Hover: closest approach is looked for over [0, hover_horizon_s] [s].
  double hover_horizon_s = 8.0;
};

// What the trajectory check found.
enum class SafetyVerdict {
  kSafe,    // no violation within the look-ahead
  kUrgent,  // violation within urgent_within_s: stop and go Backup
  kLater,   // violation later in the look-ahead: replan (Initial)
};
// Name of a verdict.
const char* to_string(SafetyVerdict v);

// Result of CheckTrajectory.
struct SafetyReport {
  SafetyVerdict verdict = SafetyVerdict::kSafe;
  // Time of the first violation [s] (NaN when safe).
  double t_violation_s = std::numeric_limits<double>::quiet_NaN();
  // Smallest predicted dynamic distance over the samples [m].
  double min_distance_m = std::numeric_limits<double>::infinity();
};

// Check `trajectory` from t_now_s against the dynamic points of `map`.
SafetyReport CheckTrajectory(const PiecewisePolynomial& trajectory, double t_now_s,
                             const ClearanceMap& map, const SafetyMonitorOptions& options = {});

// Smallest closest-approach distance of a dynamic point of `cloud` within hover_radius_m of p to
// p, over t in [0, hover_horizon_s] from the cloud's stamp [m] (+infinity when none).
double HoverClosestApproach(const Vec3& p, const PointCloud& cloud,
                            const SafetyMonitorOptions& options = {});

// True when HoverClosestApproach < hover_min_approach_m.
bool HoverIsUnsafe(const Vec3& p, const PointCloud& cloud, const SafetyMonitorOptions& options = {});

}  // namespace spot
