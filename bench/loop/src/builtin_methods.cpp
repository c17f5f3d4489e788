// The one place where methods are registered. Adding a method = one `r.add(...)` line here (its
// option table may live next to it or in the method's own library). Every method declares its
// speed and acceleration caps here, from its resolved options (the comparison's hard limits):
// spot / spot-nobackup 1 m/s, 2 m/s^2 (SpotOptions); sogm 1 m/s, 2.5 m/s^2 (SogmOptions);
// super-5 5 m/s, 5 m/s^2; super-1 1 m/s, 5 m/s^2; straight 1 m/s, 2 m/s^2.
#include <algorithm>

#include "spot/loop/method_registry.hpp"
#include "spot/straight/straight_planner.hpp"
#include "spot/sogm/sogm_planner.hpp"
#include "spot/super/super_planner.hpp"
#include "spot/spot/spot_planner.hpp"

namespace spot::loop {

namespace {

MethodEntry StraightMethod() {
  using straight::StraightOptions;
  OptionTable<StraightOptions> table;
  table.add("max_speed_mps", &StraightOptions::max_speed_mps, "top speed along the line [m/s], default 1.0")
      .add("max_accel_mps2", &StraightOptions::max_accel_mps2, "acceleration cap [m/s^2], default 2.0")
      .add("period_s", &StraightOptions::period_s, "planning period [s], default 0.2");
  return MakeMethod(
      "straight", std::move(table), StraightOptions{},
      [](const StraightOptions& o, const scenario::ScenarioSpec&) {
        return std::make_unique<straight::StraightLinePlanner>(o);
      },
      [](const StraightOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

// SPOT (`spot`) and its ablation without the backup mode (`spot-nobackup`): one planner, one option.
MethodEntry SpotMethod(const char* name, bool enable_backup) {
  OptionTable<SpotOptions> table;
  table.add("max_speed_mps", &SpotOptions::max_speed_mps, "top speed vmax [m/s], default 1.0")
      .add("period_s", &SpotOptions::period_s, "planning period [s], default 0.2")
      .add("initial_samples", &SpotOptions::initial_samples, "ST-RRT* samples in Initial mode, default 2000")
      .add("refine_samples", &SpotOptions::refine_samples, "ST-RRT* samples per Incremental cycle, default 150")
      .add("commit_fraction", &SpotOptions::commit_fraction, "commit target at this fraction of T, default 0.5")
      .add("backup_reached_m", &SpotOptions::backup_reached_m, "Backup -> Initial within this distance [m], default 1.0")
      .add("initial_failures_before_backup", &SpotOptions::initial_failures_before_backup,
           "failed Initial attempts before Backup, default 2");
  SpotOptions defaults;
  defaults.name = name;
  defaults.enable_backup = enable_backup;
  return MakeMethod(name, std::move(table), defaults,
                    [](const SpotOptions& o, const scenario::ScenarioSpec& sc) {
                      SpotOptions opt = o;
                      opt.tree.robot_radius_m = sc.vehicle.collision_radius_m;
                      opt.goal_region_m = std::min(opt.goal_region_m, 0.7 * sc.goal_tolerance_m);
                      return std::make_unique<SpotPlanner>(opt);
                    },
                    [](const SpotOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

// SUPER (`super-5`, `super-1`): one planner, the speed limit differs. The vehicle radius and the
// lidar's geometry come from the scenario (SUPER's map needs the sensor origin and beam pattern).
MethodEntry SuperMethod(const char* name, const super::SuperOptions& defaults) {
  using super::SuperOptions;
  OptionTable<SuperOptions> table;
  table.add("max_speed_mps", &SuperOptions::max_speed_mps, "top speed [m/s], default 5 (super-5) or 1 (super-1)")
      .add("max_accel_mps2", &SuperOptions::max_accel_mps2, "acceleration limit [m/s^2], default 5")
      .add("max_jerk_mps3", &SuperOptions::max_jerk_mps3, "jerk limit [m/s^3], default 120")
      .add("replan_period_s", &SuperOptions::replan_period_s, "replanning period [s], default 1/15")
      .add("planning_horizon_m", &SuperOptions::planning_horizon_m, "local goal distance [m], default 7")
      .add("receding_distance_m", &SuperOptions::receding_distance_m, "backup branch within [m], default 4")
      .add("corridor_bound_m", &SuperOptions::corridor_bound_m, "CIRI box margin [m], default 1")
      .add("segment_max_length_m", &SuperOptions::segment_max_length_m, "corridor seed length [m], default 1.2")
      .add("safe_corridor_length_m", &SuperOptions::safe_corridor_length_m, "known-free corridor length [m], default 5")
      .add("ciri_iterations", &SuperOptions::ciri_iterations, "CIRI rounds, default 2")
      .add("astar_max_expansions", &SuperOptions::astar_max_expansions, "A* budget [expansions], default 60000");
  return MakeMethod(name, std::move(table), defaults, [](const SuperOptions& o, const scenario::ScenarioSpec& sc) {
    SuperOptions opt = o;
    opt.robot_radius_m = sc.vehicle.collision_radius_m;
    opt.sensor_mount_height_m = sc.sensor.mount_height_m;
    opt.sensor_range_m = sc.sensor.range_m;
    opt.no_return.enabled = sc.sensor.kind == scenario::SensorKind::kLidar;
    opt.no_return.horizontal_rays = sc.sensor.lidar_horizontal_rays;
    opt.no_return.vertical_rays = sc.sensor.lidar_vertical_rays;
    opt.no_return.elevation_half_deg = sc.sensor.lidar_elevation_half_deg;
    return std::make_unique<super::SuperPlanner>(opt);
  }, [](const SuperOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

// wu2024ICRA (`sogm`): spatio-temporal occupancy grid + kinodynamic space-time A*.
MethodEntry SogmMethod() {
  using sogm::SogmOptions;
  OptionTable<SogmOptions> table;
  table.add("max_speed_mps", &SogmOptions::max_speed_mps, "top speed [m/s], default 1")
      .add("max_accel_mps2", &SogmOptions::max_accel_mps2, "acceleration limit [m/s^2], default 2.5")
      .add("replan_period_s", &SogmOptions::replan_period_s, "replanning period [s], default 0.5")
      .add("max_failures", &SogmOptions::max_failures, "failed replans before the emergency hover, default 3")
      .add("segment_steps", &SogmOptions::segment_steps, "corridor segment [0.2 s steps], default 5")
      .add("corridor_horizon_s", &SogmOptions::corridor_horizon_s, "corridor covers [s], default 3");
  return MakeMethod("sogm", std::move(table), SogmOptions{}, [](const SogmOptions& o, const scenario::ScenarioSpec& sc) {
    SogmOptions opt = o;
    opt.robot_radius_m = sc.vehicle.collision_radius_m;
    return std::make_unique<sogm::SogmPlanner>(opt);
  }, [](const SogmOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

}  // namespace

MethodRegistry BuiltinMethods() {
  MethodRegistry r;
  r.add(StraightMethod());
  r.add(SuperMethod("super-5", super::Super5Options()));
  r.add(SuperMethod("super-1", super::Super1Options()));
  r.add(SogmMethod());
  r.add(SpotMethod("spot", true));
  r.add(SpotMethod("spot-nobackup", false));
  return r;
}

}  // namespace spot::loop
