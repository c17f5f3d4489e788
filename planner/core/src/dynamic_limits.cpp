#include "spot/core/dynamic_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spot {
namespace {

void Sample(const PiecewisePolynomial& traj, double t, TrajectoryPeaks& pk) {
  const double v = traj.velocity(t).norm();
  const double a = traj.acceleration(t).norm();
  const double inf = std::numeric_limits<double>::infinity();
  const double vs = std::isfinite(v) ? v : inf;
  const double as = std::isfinite(a) ? a : inf;
  if (vs > pk.speed_mps) { pk.speed_mps = vs; pk.t_speed_s = t; }
  if (as > pk.accel_mps2) { pk.accel_mps2 = as; pk.t_accel_s = t; }
}

}  // namespace

TrajectoryPeaks SampledPeaks(const PiecewisePolynomial& trajectory, double step_s) {
  return SampledPeaks(trajectory, trajectory.t_begin(), trajectory.t_end(), step_s);
}

TrajectoryPeaks SampledPeaks(const PiecewisePolynomial& trajectory, double t0_s, double t1_s,
                             double step_s) {
  TrajectoryPeaks pk;
  if (trajectory.empty()) return pk;
  const double lo = std::max(t0_s, trajectory.t_begin());
  const double hi = std::min(t1_s, trajectory.t_end());
  if (!(hi >= lo)) return pk;
  const double step = step_s > 0.0 ? step_s : kLimitCheckStep_s;
  const long n = static_cast<long>(std::ceil((hi - lo) / step));
  for (long k = 0; k <= n; ++k) Sample(trajectory, std::min(hi, lo + static_cast<double>(k) * step), pk);
  // Break times: acceleration of a jerk-continuous MINCO is continuous there, but a polynomial of
  // another origin (re-timed, concatenated) may jump; sample both sides.
  for (double tb : trajectory.breaks()) {
    if (tb < lo || tb > hi) continue;
    Sample(trajectory, tb, pk);
    Sample(trajectory, std::max(lo, tb - 1e-9), pk);
  }
  return pk;
}

bool WithinLimits(const PiecewisePolynomial& trajectory, const DynamicLimits& limits, double tolerance,
                  TrajectoryPeaks* peaks) {
  const TrajectoryPeaks pk = SampledPeaks(trajectory);
  if (peaks) *peaks = pk;
  return pk.speed_mps <= tolerance * limits.max_speed_mps &&
         pk.accel_mps2 <= tolerance * limits.max_accel_mps2;
}

const char* to_string(Flyability f) {
  switch (f) {
    case Flyability::kFlyable: return "flyable";
    case Flyability::kEmpty: return "empty";
    case Flyability::kNotFinite: return "not_finite";
    case Flyability::kSolverFailed: return "solver_failed";
    case Flyability::kLeavesCorridor: return "leaves_corridor";
    case Flyability::kAboveCaps: return "above_caps";
  }
  return "?";
}

FlyabilityCheck CheckFlyable(const PiecewisePolynomial& trajectory, const FlyabilityRules& rules,
                             bool solver_ok, double corridor_violation_m) {
  FlyabilityCheck c;
  if (trajectory.empty()) return c;
  c.verdict = Flyability::kNotFinite;
  if (!trajectory.all_finite()) return c;
  c.verdict = Flyability::kSolverFailed;
  if (!solver_ok) return c;
  c.verdict = Flyability::kLeavesCorridor;
  if (!(corridor_violation_m <= rules.max_corridor_violation_m)) return c;
  const bool within = WithinLimits(trajectory, rules.caps, rules.tolerance, &c.peaks);
  c.verdict = within ? Flyability::kFlyable : Flyability::kAboveCaps;
  return c;
}

}  // namespace spot
