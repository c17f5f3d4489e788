// Method `stop-line`: fly the straight minimum-jerk line to the goal, and stop when a tracked box,
// moved at its measured velocity, is predicted to come within the vehicle's radius plus a margin
// of the line within a look-ahead horizon. Hover until the prediction is clear, then fly the line
// again from where the vehicle is. Static points of the cloud are ignored: it is a floor for
// dynamic scenes, not a complete planner.
#include <algorithm>
#include <cmath>
#include <memory>

#include "spot/core/plugin.hpp"

namespace {

struct StopLineOptions {
  double max_speed_mps = 1.0;
  double max_accel_mps2 = 2.0;
  double period_s = 0.1;
  double horizon_s = 2.0;
  double margin_m = 0.3;
  // Fraction of max_speed_mps flown along the line; above 1 the trajectories break the declared
  // caps (the loop flags such trials in their message).
  double speed_fraction = 0.9;
};

// Rest-to-rest quintic duration for distance d with peak speed v and peak acceleration a.
double LineDuration(double d, double v, double a) {
  return std::max({1.875 * d / v, std::sqrt(10.0 / std::sqrt(3.0) * d / a), 1e-3});
}

class StopLinePlanner final : public spot::Planner {
 public:
  explicit StopLinePlanner(const StopLineOptions& o) : o_(o) {}
  std::string_view name() const override { return "stop-line"; }
  double period_s() const override { return o_.period_s; }
  void set_context(const spot::PlannerContext& c) override { radius_m_ = c.vehicle_radius_m; }
  void reset(std::uint64_t /*seed*/) override { flying_line_ = false; }

  spot::PlanResult plan(const spot::PlanRequest& req) override {
    spot::PlanResult r;
    r.work = 1;
    const double v_line = o_.speed_fraction * o_.max_speed_mps;
    spot::State goal;
    goal.p = req.goal;
    spot::State from = req.start;
    // The line to the goal from the start state (at rest when hovering or at the beginning).
    spot::PiecewisePolynomial line;
    if (flying_line_) {
      line = req.active;
    } else {
      from.v.setZero();
      from.a.setZero();
      from.j.setZero();
      goal.t_s = from.t_s + LineDuration((goal.p - from.p).norm(), v_line, o_.max_accel_mps2);
      line = spot::PiecewisePolynomial::QuinticBetween(from, goal);
    }
    if (conflict(line, req)) {
      // Brake to rest: a quintic to a point ahead along the current velocity within the caps.
      const double speed = req.start.v.norm();
      spot::State stop;
      const double t_stop = std::max(0.2, 2.0 * speed / o_.max_accel_mps2);
      stop.p = req.start.p + 0.5 * t_stop * req.start.v;
      stop.t_s = req.start.t_s + t_stop;
      r.trajectory = speed < 1e-3 ? spot::PiecewisePolynomial::Constant(req.start.p, req.start.t_s, req.start.t_s + 1.0)
                                  : spot::PiecewisePolynomial::QuinticBetween(req.start, stop);
      r.status = spot::PlanStatus::kNewTrajectory;
      r.mode = spot::PlannerMode::kHover;
      r.mode_switches = {spot::PlannerMode::kHover};
      r.message = "stop-line: conflict predicted, stopping";
      flying_line_ = false;
      return r;
    }
    r.mode = spot::PlannerMode::kIncremental;
    if (flying_line_) {
      r.status = spot::PlanStatus::kKeepTrajectory;
      return r;
    }
    flying_line_ = true;
    r.trajectory = line;
    r.status = spot::PlanStatus::kNewTrajectory;
    r.mode_switches = {spot::PlannerMode::kIncremental};
    r.path = {spot::PathNode{from.p, from.t_s}, spot::PathNode{goal.p, goal.t_s}};
    return r;
  }

 private:
  // True when some tracked box, moved at its velocity, comes within radius + margin of the
  // trajectory at the same time within the horizon (sampled every 0.05 s).
  bool conflict(const spot::PiecewisePolynomial& traj, const spot::PlanRequest& req) const {
    if (traj.empty()) return false;
    const double pad = radius_m_ + o_.margin_m;
    for (double t = req.start.t_s; t <= req.start.t_s + o_.horizon_s; t += 0.05) {
      const spot::Vec3 p = traj.position(std::min(t, traj.t_end()));
      for (const spot::TrackedObstacle& ob : req.obstacles) {
        const spot::Vec3 c = ob.center + ob.velocity * (t - req.t_now_s);
        const spot::Vec3 gap = ((p - c).cwiseAbs() - 0.5 * ob.size).cwiseMax(0.0);
        if (gap.norm() < pad) return true;
      }
    }
    return false;
  }

  StopLineOptions o_;
  double radius_m_ = 0.3;
  bool flying_line_ = false;
};

spot::MethodDescriptor StopLineMethod() {
  spot::OptionTable<StopLineOptions> table;
  table.add("max_speed_mps", &StopLineOptions::max_speed_mps, "speed cap", 0.01, 50.0)
      .add("max_accel_mps2", &StopLineOptions::max_accel_mps2, "acceleration cap (also the braking rate)", 0.01, 100.0)
      .add("period_s", &StopLineOptions::period_s, "planning period", 0.01, 10.0)
      .add("horizon_s", &StopLineOptions::horizon_s, "look-ahead of the conflict prediction", 0.0, 30.0)
      .add("margin_m", &StopLineOptions::margin_m, "clearance added to the vehicle radius", 0.0, 10.0)
      .add("speed_fraction", &StopLineOptions::speed_fraction, "fraction of max_speed_mps flown (above 1 breaks the caps)",
           0.05, 2.0);
  return spot::DescribeMethod(
      spot::MethodLabels{"stop-line", "Stop line (plugin)", "Stop line", 0, {}}, std::move(table), StopLineOptions{},
      [](const StopLineOptions& o) { return std::make_unique<StopLinePlanner>(o); },
      [](const StopLineOptions& o) { return spot::DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

}  // namespace

SPOTBENCH_PLUGIN(registrar) { registrar->add(StopLineMethod()); }
