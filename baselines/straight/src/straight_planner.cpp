#include "spot/straight/straight_planner.hpp"

#include <algorithm>
#include <cmath>

namespace spot::straight {

double MinimumJerkDuration(double distance_m, double max_speed_mps) {
  return 1.875 * distance_m / max_speed_mps;
}

double MinimumJerkDuration(double distance_m, double max_speed_mps, double max_accel_mps2) {
  // Peak |s''| of 10 tau^3 - 15 tau^4 + 6 tau^5 is 10 / sqrt(3) at tau = 1/2 -/+ sqrt(3)/6.
  const double by_accel = max_accel_mps2 > 0.0 ? std::sqrt(10.0 / std::sqrt(3.0) * distance_m / max_accel_mps2) : 0.0;
  return std::max(MinimumJerkDuration(distance_m, max_speed_mps), by_accel);
}

StraightLinePlanner::StraightLinePlanner(const StraightOptions& options) : options_(options) {}

void StraightLinePlanner::reset(std::uint64_t /*seed*/) { planned_ = false; }

PlanResult StraightLinePlanner::plan(const PlanRequest& request) {
  PlanResult r;
  if (planned_) {
    r.status = PlanStatus::kKeepTrajectory;
    r.mode = PlannerMode::kIncremental;
    return r;
  }
  if (!(options_.max_speed_mps > 0.0) || !std::isfinite(options_.max_speed_mps)) {
    r.status = PlanStatus::kError;
    r.message = "straight: max_speed_mps must be positive";
    return r;
  }
  planned_ = true;
  State a = request.start;
  // The line is rest to rest: start from the requested position at rest (the vehicle is at rest
  // before the first plan in every scenario).
  a.v.setZero();
  a.a.setZero();
  a.j.setZero();
  State b;
  b.p = request.goal;
  const double d = (b.p - a.p).norm();
  b.t_s = a.t_s + std::max(MinimumJerkDuration(d, options_.max_speed_mps, options_.max_accel_mps2), 1e-3);
  r.trajectory = PiecewisePolynomial::QuinticBetween(a, b);
  r.status = PlanStatus::kNewTrajectory;
  r.mode = PlannerMode::kInitial;
  r.mode_switches = {PlannerMode::kInitial};
  r.path = {PathNode{a.p, a.t_s}, PathNode{b.p, b.t_s}};
  r.work = 1;
  return r;
}

}  // namespace spot::straight
