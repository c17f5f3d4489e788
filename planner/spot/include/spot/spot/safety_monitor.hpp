// SPOT's safety monitor (docs/spot.md "State machine"; SPOT paper Sec. III-A: "evaluating the safety
// of the trajectory currently being executed"), as free functions over the one safety criterion
// (spot/collision/safety_criterion.hpp), which the hover check, the backup candidates and the
// escape scoring share.
//
// Trajectory check: ScanConflicts of the trajectory from t_now (samples every 0.1 s over
// max(3 s, 0.5 T), and the rest at its end for 3 s; min_horizon_s = 3 s is our deviation from
// SPOT's 1 s, issue 10). A first conflict within urgent_within_s of t_now is URGENT (stop and
// go Backup), a later one is LATER (go Initial).
// Hover check: ScanHold at the vehicle's position: the same clearance (0.5 m), the same obstacle
// representation (the clearance map's predicted dynamic points) and the same window as the rest
// at a trajectory's end. (SPOT's code's hover test, a closest approach below 1.0 m within 8 s
// on the raw cloud, disagreed with the monitor and the backup scoring: a hover unsafe by it was
// safe by them, and the state machine alternated between Hover and a braking Backup in place.)
#pragma once

#include <limits>

#include "spot/collision/clearance.hpp"
#include "spot/collision/safety_criterion.hpp"
#include "spot/core/piecewise_polynomial.hpp"

namespace spot {

// Parameters of the safety monitor (defaults: docs/spot.md).
struct SafetyMonitorOptions {
  // The one criterion (0.1 s samples, 0.5 m, max(3 s, 0.5 T), 3 s of rest).
  SafetyCriterion criterion;
  // A violation sooner than this after t_now is urgent [s].
  double urgent_within_s = 3.0;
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
  // Smallest predicted dynamic distance over the samples up to the first violation [m].
  double min_distance_m = std::numeric_limits<double>::infinity();
};

// Check `trajectory` from t_now_s against the dynamic points of `map`.
SafetyReport CheckTrajectory(const PiecewisePolynomial& trajectory, double t_now_s,
                             const ClearanceMap& map, const SafetyMonitorOptions& options = {});

// True when holding at rest at p from t_now_s violates the criterion.
bool HoverIsUnsafe(const Vec3& p, double t_now_s, const ClearanceMap& map, const SafetyMonitorOptions& options = {});

}  // namespace spot
