#include "spot/spot/spot_method.hpp"

#include "spot/spot/spot_planner.hpp"

namespace spot {

namespace {

// One planner, one option apart: enable_backup.
MethodDescriptor Describe(MethodLabels labels, bool enable_backup) {
  OptionTable<SpotOptions> table;
  table.add("max_speed_mps", &SpotOptions::max_speed_mps, "top speed vmax (a cap)", 0.01, 50.0)
      .add("period_s", &SpotOptions::period_s, "planning period", 0.001, 10.0)
      .add("initial_samples", &SpotOptions::initial_samples, "ST-RRT* samples in Initial mode", 1, 1e7)
      .add("refine_samples", &SpotOptions::refine_samples, "ST-RRT* samples per Incremental cycle", 0, 1e7)
      .add("codes_ciri", &SpotOptions::codes_ciri,
           "every CIRI polytope as SPOT's code builds it: SUPER's seed ellipsoid and FIRI's L-BFGS ellipsoid between rounds (false: our seed and the exact John ellipsoid, the builds before 2026-12-23)")
      .add("commit_fraction", &SpotOptions::commit_fraction, "commit target at this fraction of T", 0.0, 1.0)
      .add("backup_reached_m", &SpotOptions::backup_reached_m, "Backup -> Hover within this distance of the backup goal and below 0.2 m/s (or when the backup trajectory ends)", 0.0, 100.0)
      .add("initial_failures_before_backup", &SpotOptions::initial_failures_before_backup,
           "failed Initial attempts before Backup", 0, 1e6);
  SpotOptions defaults;
  defaults.name = labels.name;
  defaults.enable_backup = enable_backup;
  // Caps: vmax and SpotOptions::max_accel_mps2 (2 m/s^2).
  return DescribeMethod(
      std::move(labels), std::move(table), defaults,
      [](const SpotOptions& o) { return std::make_unique<SpotPlanner>(o); },
      [](const SpotOptions& o) { return DynamicLimits{o.max_speed_mps, o.max_accel_mps2}; });
}

}  // namespace

MethodDescriptor SpotMethod() {
  MethodDescriptor d = Describe({"spot", "SPOT", "SPOT", 1, {{10, 100.0}, {20, 92.0}, {30, 80.2}}}, true);
  d.paper_means = {{10, {16.77, 3, 0, 19.13}}, {20, {23.73, 11, 2, 34.56}}, {30, {26.44, 23, 5, 50.9}}};
  return d;
}

MethodDescriptor SpotNoBackupMethod() {
  return Describe({"spot-nobackup", "SPOT w/o backup", "SPOT-w/o backup", 2, {{10, 94.2}, {20, 82.4}, {30, 52.2}}},
                  false);
}

}  // namespace spot
