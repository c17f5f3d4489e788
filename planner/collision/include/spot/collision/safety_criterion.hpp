// SPOT's one safety criterion (issue 23): the hover check, the trajectory monitor, the backup
// candidates' conflict test and the escape scoring all ask this one function, so that "safe" means
// the same thing in every mode of the state machine (a hover judged unsafe by one criterion and a
// braking backup judged conflict-free by another made the vehicle alternate in place).
//
// Criterion: a trajectory flown from t0 is safe when, sampled every sample_dt_s over the window
// [t0, t_w], the predicted distance to every dynamic point (constant velocity, the clearance map's
// spatio-temporal hash grid) stays at or above min_distance_m, with
//   t_w = max(t0 + max(min_horizon_s, horizon_fraction T), t_end + rest_hold_s),
// T the trajectory's duration and t_end its end: after its end the vehicle rests at the end
// position and that rest is checked for rest_hold_s. Holding at a point p from t0 is the same
// test for the trajectory that rests at p (T = 0, t_end = t0): the window is
// max(min_horizon_s, rest_hold_s).
// The window is capped at the map's prediction horizon (ClearanceOptions grid horizon): beyond it
// the grid holds no prediction, and a sample there would silently read the last bin.
#pragma once

#include <limits>

#include "spot/collision/clearance.hpp"
#include "spot/core/piecewise_polynomial.hpp"

namespace spot {

// The criterion's parameters (SPOT's monitor: 0.1 s samples, 0.5 m, 3 s or 0.5 T, 3 s of rest).
struct SafetyCriterion {
  // Sampling step [s].
  double sample_dt_s = 0.1;
  // A predicted distance to a dynamic point below this is a conflict [m].
  double min_distance_m = 0.5;
  // Shortest window [s].
  double min_horizon_s = 3.0;
  // Window as a fraction of the trajectory's duration [-].
  double horizon_fraction = 0.5;
  // The rest at the trajectory's end is checked this long [s].
  double rest_hold_s = 3.0;
};

// What a scan found.
struct ConflictScan {
  // Time of the first sample in conflict [s] (+infinity when none).
  double t_conflict_s = std::numeric_limits<double>::infinity();
  // Smallest predicted distance over the samples up to (and including) the first conflict [m].
  double min_distance_m = std::numeric_limits<double>::infinity();
  // End of the scanned window [s].
  double t_window_end_s = 0.0;
  // True when no sample is in conflict.
  bool safe() const { return !(t_conflict_s < std::numeric_limits<double>::infinity()); }
};

// End of the criterion's window for `trajectory` flown from t0_s (before the horizon cap).
double SafetyWindowEnd(const PiecewisePolynomial& trajectory, double t0_s, const SafetyCriterion& criterion);

// Scan `trajectory` from t0_s against the dynamic points of `map` (stops at the first conflict).
// An empty trajectory or a map without dynamic points is safe.
ConflictScan ScanConflicts(const PiecewisePolynomial& trajectory, double t0_s, const ClearanceMap& map,
                           const SafetyCriterion& criterion = {});

// The same test for holding at rest at p from t0_s.
ConflictScan ScanHold(const Vec3& p, double t0_s, const ClearanceMap& map, const SafetyCriterion& criterion = {});

}  // namespace spot
