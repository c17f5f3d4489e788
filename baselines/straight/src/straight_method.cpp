#include "spot/straight/straight_method.hpp"

#include "spot/straight/straight_planner.hpp"

namespace spot::straight {

MethodDescriptor StraightMethod() {
  OptionTable<StraightOptions> table;
  table.add("max_speed_mps", &StraightOptions::max_speed_mps, "top speed along the line (a cap)", 0.01, 50.0)
      .add("max_accel_mps2", &StraightOptions::max_accel_mps2, "acceleration cap", 0.01, 100.0)
      .add("period_s", &StraightOptions::period_s, "planning period", 0.001, 10.0);
  // Its caps are its speed and acceleration options.
  return DescribeMethod(
      MethodLabels{"straight", "straight", "straight", 0, {}}, std::move(table), StraightOptions{},
      [](const StraightOptions& o) { return std::make_unique<StraightLinePlanner>(o); },
      [](const StraightOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

}  // namespace spot::straight
