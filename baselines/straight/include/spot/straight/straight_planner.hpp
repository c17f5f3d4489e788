// The floor any planner must beat: one rest-to-rest minimum-jerk straight line from the start to
// the goal, planned once, ignoring every obstacle. The quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5
// peaks at 1.875 d / T, so T = 1.875 d / vmax makes the top speed exactly vmax.
#pragma once

#include "spot/core/planner.hpp"

namespace spot::straight {

// Options of the straight-line method.
struct StraightOptions {
  // Top speed along the line [m/s].
  double max_speed_mps = 1.0;
  // Planning period [s] (after the first call it only keeps its trajectory).
  double period_s = 0.2;
  // Acceleration cap [m/s^2]: the duration is stretched when the line is short enough for the
  // quintic's peak acceleration 5.7735 d / T^2 to exceed it.
  double max_accel_mps2 = 2.0;
};

// Duration of a rest-to-rest minimum-jerk move of length d with peak speed vmax [s].
double MinimumJerkDuration(double distance_m, double max_speed_mps);
// The same with the peak acceleration within amax as well: max(1.875 d / vmax, sqrt(5.7735 d / amax)).
double MinimumJerkDuration(double distance_m, double max_speed_mps, double max_accel_mps2);

// Method `straight`: plans once, then keeps the trajectory.
class StraightLinePlanner final : public Planner {
 public:
  // A planner with the given options.
  explicit StraightLinePlanner(const StraightOptions& options = StraightOptions{});
  std::string_view name() const override { return "straight"; }
  double period_s() const override { return options_.period_s; }
  void reset(std::uint64_t seed) override;
  PlanResult plan(const PlanRequest& request) override;

 private:
  StraightOptions options_;
  bool planned_ = false;
};

}  // namespace spot::straight
