#include "spot/super/super_method.hpp"

#include "spot/super/super_planner.hpp"

namespace spot::super {

namespace {

// One planner; the speed limit differs. The vehicle and the lidar come from the PlannerContext.
MethodDescriptor Describe(MethodLabels labels, const SuperOptions& defaults) {
  OptionTable<SuperOptions> table;
  table.add("max_speed_mps", &SuperOptions::max_speed_mps, "top speed (a cap)", 0.01, 50.0)
      .add("max_accel_mps2", &SuperOptions::max_accel_mps2, "acceleration limit (a cap)", 0.01, 100.0)
      .add("max_jerk_mps3", &SuperOptions::max_jerk_mps3, "jerk limit", 0.01, 1e4)
      .add("max_body_rate_radps", &SuperOptions::max_body_rate_radps,
           "body-rate limit [rad/s] of SUPER's attitude test (0: no attitude test)", 0.0, 1e3)
      .add("min_thrust_mps2", &SuperOptions::min_thrust_mps2, "thrust interval, low end (attitude test)", 0.0, 100.0)
      .add("max_thrust_mps2", &SuperOptions::max_thrust_mps2, "thrust interval, high end (attitude test)", 0.0, 1e3)
      .add("period_s", &SuperOptions::period_s, "replanning period (15 Hz)", 0.001, 10.0)
      .add("planning_horizon_m", &SuperOptions::planning_horizon_m, "local goal distance", 0.1, 100.0)
      .add("receding_distance_m", &SuperOptions::receding_distance_m, "backup branch within (the branch-point scan, joint_backup false)", 0.0, 100.0)
      .add("corridor_bound_m", &SuperOptions::corridor_bound_m, "CIRI box margin", 0.0, 100.0)
      .add("segment_max_length_m", &SuperOptions::segment_max_length_m, "corridor seed length", 0.01, 100.0)
      .add("safe_corridor_length_m", &SuperOptions::safe_corridor_length_m, "known-free corridor length; with joint_backup the longest line of sight to the seed", 0.0, 100.0)
      .add("ciri_iterations", &SuperOptions::ciri_iterations, "CIRI rounds", 1, 1000)
      .add("codes_ciri", &SuperOptions::codes_ciri,
           "CIRI as SUPER's code runs it: its seed ellipsoid and FIRI's L-BFGS ellipsoid between rounds (false: ours, the exact John ellipsoid)")
      .add("astar_max_expansions", &SuperOptions::astar_max_expansions, "A* budget [expansions]", 1, 1e9)
      .add("reuse_guide_path", &SuperOptions::reuse_guide_path,
           "path starts with the clear part of the last committed trajectory; A* searches the rest")
      .add("escape_search", &SuperOptions::escape_search,
           "SUPER's escape from a start inside the inflated map to the nearest cell outside it (false: the cycle fails)")
      .add("joint_backup", &SuperOptions::joint_backup,
           "SUPER's backup: branch time, duration and rest point optimised at once in one polytope (false: our branch-point scan)")
      .add("free_durations", &SuperOptions::free_durations,
           "SUPER's exploratory optimiser: durations and waypoints at once with its attractors (false: fixed durations, re-timed in rounds)")
      .add("supers_backup", &SuperOptions::supers_backup,
           "SUPER's backup acceptance: thrust in newtons, its line search, a failed line search or its node test refuses (false: the backup of the builds before 2026-12-23)")
      .add("optimizer", &SuperOptions::optimizer, "L-BFGS backend of the re-timed exploratory trajectory (free_durations false) and of the branch-point scan's backups: nlopt, liblbfgs or lbfgspp");
  SuperOptions d = defaults;
  d.name = labels.name;
  MethodDescriptor out = DescribeMethod(
      std::move(labels), std::move(table), d, [](const SuperOptions& o) { return std::make_unique<SuperPlanner>(o); },
      [](const SuperOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
  out.check = [d](const OptionValues& v, std::string* option) -> std::string {
    const auto it = v.find("optimizer");
    if (it != v.end() && !LbfgsBackendNamed(std::get<std::string>(it->second))) {
      *option = "optimizer";
      return "unknown optimizer '" + std::get<std::string>(it->second) + "' (liblbfgs, lbfgspp or nlopt)";
    }
    // The thrust interval must not be empty; the error names the end that moved off its default.
    auto value = [&](const char* name, double fallback) {
      const auto f = v.find(name);
      return f == v.end() ? fallback : std::get<double>(f->second);
    };
    const double lo = value("min_thrust_mps2", d.min_thrust_mps2), hi = value("max_thrust_mps2", d.max_thrust_mps2);
    if (!(lo < hi)) {
      *option = lo != d.min_thrust_mps2 ? "min_thrust_mps2" : "max_thrust_mps2";
      return "the thrust interval is empty: min_thrust_mps2 " + std::to_string(lo) + " >= max_thrust_mps2 " +
             std::to_string(hi);
    }
    return "";
  };
  return out;
}

}  // namespace

MethodDescriptor Super5Method() {
  return Describe({"super-5", "SUPER 5 m/s", "\\cite{ren2025super}-5m/s", 4, {{10, 100.0}, {20, 70.0}, {30, 62.2}}},
                  Super5Options());
}

MethodDescriptor Super1Method() {
  return Describe({"super-1", "SUPER 1 m/s", "\\cite{ren2025super}-1m/s", 5, {{10, 52.2}, {20, 42.8}, {30, 10.2}}},
                  Super1Options());
}

}  // namespace spot::super
