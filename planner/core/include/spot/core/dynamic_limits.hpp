// The comparison's hard caps, one check for every method (SPOT, its ablation and the baselines).
//
// Each method declares its speed and acceleration caps; no planner hands over a trajectory whose
// densely sampled speed or acceleration exceeds kHandOverTolerance times those caps. The closed
// loop measures what was actually flown against the same caps (that check lives in bench/).
#pragma once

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

}  // namespace spot
