// The one place where methods are registered. Adding a method = one `r.add(...)` line here (its
// option table may live next to it or in the method's own library).
#include "spot/loop/method_registry.hpp"
#include "spot/straight/straight_planner.hpp"
#include "spot/fsm/spot_planner.hpp"

namespace spot::loop {

namespace {

MethodEntry StraightMethod() {
  using baselines::StraightOptions;
  OptionTable<StraightOptions> table;
  table.add("max_speed_mps", &StraightOptions::max_speed_mps, "top speed along the line [m/s], default 1.0")
      .add("period_s", &StraightOptions::period_s, "planning period [s], default 0.2");
  return MakeMethod("straight", std::move(table), StraightOptions{},
                    [](const StraightOptions& o, const scenario::ScenarioSpec&) {
                      return std::make_unique<baselines::StraightLinePlanner>(o);
                    });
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
                      return std::make_unique<SpotPlanner>(opt);
                    });
}

}  // namespace

MethodRegistry BuiltinMethods() {
  MethodRegistry r;
  r.add(StraightMethod());
  r.add(SpotMethod("spot", true));
  r.add(SpotMethod("spot-nobackup", false));
  return r;
}

}  // namespace spot::loop
