#include "spot/sogm/sogm_method.hpp"

#include "spot/sogm/sogm_planner.hpp"

namespace spot::sogm {

MethodDescriptor SogmMethod() {
  OptionTable<SogmOptions> table;
  table.add("max_speed_mps", &SogmOptions::max_speed_mps, "top speed (a cap)", 0.01, 50.0)
      .add("max_accel_mps2", &SogmOptions::max_accel_mps2, "acceleration limit (a cap)", 0.01, 100.0)
      .add("period_s", &SogmOptions::period_s, "replanning period", 0.001, 10.0)
      .add("max_failures", &SogmOptions::max_failures, "failed replans before the emergency hover", 0, 1e6)
      .add("segment_steps", &SogmOptions::segment_steps, "corridor segment [0.2 s steps]", 1, 1000)
      .add("corridor_horizon_s", &SogmOptions::corridor_horizon_s, "corridor covers", 0.0, 100.0);
  return DescribeMethod(
      MethodLabels{"sogm", "wu2024ICRA (sogm)", "\\cite{wu2024ICRA}", 3, {{10, 100.0}, {20, 71.3}, {30, 57.1}}},
      std::move(table), SogmOptions{}, [](const SogmOptions& o) { return std::make_unique<SogmPlanner>(o); },
      [](const SogmOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

}  // namespace spot::sogm
