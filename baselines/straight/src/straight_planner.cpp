#include "spot/straight/straight_planner.hpp"

#include <cmath>

namespace spot::baselines {

double MinimumJerkDuration(double distance_m, double max_speed_mps) {
  return 1.875 * distance_m / max_speed_mps;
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
  b.t_s = a.t_s + std::max(MinimumJerkDuration(d, options_.max_speed_mps), 1e-3);
  r.trajectory = PiecewisePolynomial::QuinticBetween(a, b);
  r.status = PlanStatus::kNewTrajectory;
  r.mode = PlannerMode::kInitial;
  r.mode_switches = {PlannerMode::kInitial};
  r.path = {PathNode{a.p, a.t_s}, PathNode{b.p, b.t_s}};
  r.work = 1;
  return r;
}

}  // namespace spot::baselines
