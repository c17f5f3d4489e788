// The comparison's hard caps, one check for every method (SPOT, its ablation and the baselines).
//
// Each method declares its speed and acceleration caps; no planner hands over a trajectory whose
// densely sampled speed or acceleration exceeds kHandOverTolerance times those caps. The closed
// loop measures what was actually flown against the same caps (that check lives in bench/).
//
// CheckFlyable is the one flyability check of every method (SPOT's trajectory_tools.cpp, SUPER,
// SOGM): an optimised trajectory is handed over only when it exists, is finite, its optimiser
// reported a usable result, it leaves its corridor by at most the method's corridor tolerance and
// its sampled peaks keep the caps (WithinLimits). The caps are hard: no slack factor anywhere.
#pragma once

#include <limits>

#include "spot/core/piecewise_polynomial.hpp"

namespace spot {

// Hand-over tolerance on the caps: numerical overshoot of a trajectory that was optimised against
// the caps, not a slack. Nothing above 1.05 x the caps is flown.
inline constexpr double kHandOverTolerance = 1.05;
// Sampling step of the hand-over check [s] (the tests sample every 10 ms as well).
inline constexpr double kLimitCheckStep_s = 0.01;

// A method's declared caps.
struct DynamicLimits {
  double max_speed_mps = 1.0;   // cap on |v| [m/s]
  double max_accel_mps2 = 2.0;  // cap on |a| [m/s^2]
};

// Sampled peaks of a trajectory over [t0, t1] (clamped to its range).
struct TrajectoryPeaks {
  double speed_mps = 0.0;   // max |v|
  double accel_mps2 = 0.0;  // max |a|
  double t_speed_s = 0.0;   // where max |v| occurs
  double t_accel_s = 0.0;   // where max |a| occurs
};

// Peaks sampled every `step_s` (plus both ends and every break time, where jerk-continuous pieces
// meet). An empty trajectory has zero peaks; non-finite samples give infinite peaks.
TrajectoryPeaks SampledPeaks(const PiecewisePolynomial& trajectory, double step_s = kLimitCheckStep_s);
TrajectoryPeaks SampledPeaks(const PiecewisePolynomial& trajectory, double t0_s, double t1_s,
                             double step_s = kLimitCheckStep_s);

// True when the sampled speed and acceleration stay within tolerance x caps. `peaks` (optional)
// receives what was measured.
bool WithinLimits(const PiecewisePolynomial& trajectory, const DynamicLimits& limits,
                  double tolerance = kHandOverTolerance, TrajectoryPeaks* peaks = nullptr);

// The hand-over rules of a method: its caps and how far an optimised trajectory may leave the
// corridor it was optimised in (the optimiser keeps the corridor with a soft penalty).
struct FlyabilityRules {
  DynamicLimits caps;
  // Largest accepted corridor violation [m] (SUPER and SOGM 0.05, SPOT 0.1).
  double max_corridor_violation_m = 0.05;
  // Tolerance on the caps (kHandOverTolerance, the loop's own check).
  double tolerance = kHandOverTolerance;
};

// Why a trajectory is (not) flyable, in the order the checks run.
enum class Flyability {
  kFlyable,
  kEmpty,           // no trajectory
  kNotFinite,       // NaN or infinite coefficients
  kSolverFailed,    // the optimiser's own status rules it out (decided by the caller)
  kLeavesCorridor,  // corridor violation above rules.max_corridor_violation_m
  kAboveCaps,       // sampled speed or acceleration above tolerance x caps
};
// Name of a verdict.
const char* to_string(Flyability f);

// The verdict and, when the caps were checked, the sampled peaks.
struct FlyabilityCheck {
  Flyability verdict = Flyability::kEmpty;
  TrajectoryPeaks peaks;
  bool ok() const { return verdict == Flyability::kFlyable; }
};

// The flyability check (see the file comment). `solver_ok`: the optimiser's status allows the
// result (each method keeps its own list of usable statuses); `corridor_violation_m`: the
// optimiser's largest corridor violation (-inf when the trajectory comes from no corridor).
FlyabilityCheck CheckFlyable(const PiecewisePolynomial& trajectory, const FlyabilityRules& rules,
                             bool solver_ok = true,
                             double corridor_violation_m = -std::numeric_limits<double>::infinity());

}  // namespace spot
