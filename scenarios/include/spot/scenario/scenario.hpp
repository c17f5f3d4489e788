// Plain data of a scenario and its campaign, as read from a YAML file (scenarios/*.yaml).
// Every field has the default of the paper scenario (../docs: docs/scenario.md and 3) and its
// unit in its name or comment. The YAML parser and validator (scenario_io.hpp) fill these; nothing
// outside scenarios/ ever sees a YAML node.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "spot/core/types.hpp"
#include "spot/world/world_def.hpp"
#include "spot/diagnostic/diagnostic.hpp"

namespace spot::scenario {

// Where a value came from, for FILE:LINE:COL messages (spot/diagnostic/diagnostic.hpp).
using spot::SourceMark;

// A closed interval sampled uniformly.
struct UniformRange {
  double lo = 0.0;
  double hi = 0.0;
};

// How obstacle velocities are drawn.
enum class VelocityModel {
  kSpeedHeading,  // speed ~ U(speed_mps), heading ~ U(0, 2 pi)  (paper text)
  kPerAxis,       // vx, vy ~ U(axis_velocity_mps) independently (SPOT's own runs)
  kStatic,        // no motion (static forest)
};

struct ObstacleSpec {
  // Obstacle counts of the campaign (one cell per count).
  std::vector<int> counts = {10, 20, 30};
  // Cylinder diameter [m].
  UniformRange diameter_m = {0.4, 1.0};
  // Cylinder height [m].
  double height_m = 5.0;
  // Velocity model.
  VelocityModel velocity_model = VelocityModel::kSpeedHeading;
  // Speed range for kSpeedHeading [m/s].
  UniformRange speed_mps = {0.0, 0.5};
  // Per-axis velocity range for kPerAxis [m/s].
  UniformRange axis_velocity_mps = {-0.3, 0.3};
  // Minimum horizontal distance from a cylinder's surface to start and goal [m].
  double clear_of_start_goal_m = 2.0;
  // Minimum gap between two cylinders' surfaces at spawn [m] (0: just not overlapping).
  double min_gap_m = 0.0;
  // Rejection-sampling attempts per obstacle before the generator gives up (error).
  int max_spawn_attempts = 10000;
  // Where the `obstacles:` section was written (for world-generation errors).
  SourceMark mark;
};

struct VehicleSpec {
  // Collision cylinder radius [m] (paper default "MANTIS": 0.3; stock CF2X: 0.06).
  double collision_radius_m = 0.3;
  // Collision cylinder height [m].
  double collision_height_m = 0.1;
  // Thrust-to-weight ratio (sets the motor speed limit; paper default 5.0; CF2X 2.25).
  double thrust_to_weight = 5.0;
  // Rotor drag as in gym-pybullet-drones.
  bool drag = false;
  // Ground effect as in gym-pybullet-drones.
  bool ground_effect = false;
  // Physics rate [Hz].
  double physics_hz = 240.0;
  // Controller rate [Hz] (must divide physics_hz).
  double control_hz = 48.0;
};

enum class SensorKind { kLidar, kDepth };

struct SensorSpec {
  SensorKind kind = SensorKind::kLidar;
  // Maximum range [m].
  double range_m = 6.0;
  // Scan rate [Hz].
  double rate_hz = 10.0;
  // Mount offset above the body centre [m] (SPOT's runs: 0.4).
  double mount_height_m = 0.4;
  // Lidar: horizontal and vertical ray counts and the elevation half-span [deg].
  int lidar_horizontal_rays = 360;
  int lidar_vertical_rays = 20;
  double lidar_elevation_half_deg = 30.0;
  // Depth camera: field of view [deg] and resolution [px].
  double depth_fov_h_deg = 87.0;
  double depth_fov_v_deg = 58.0;
  int depth_width_px = 160;
  int depth_height_px = 96;
  // Depth camera: yaw follows the direction of motion (pedestrian scenario).
  bool yaw_follows_motion = false;
};

struct TrackerSpec {
  // Obstacles within this range are reported [m].
  double range_m = 6.0;
  // Box side = 2 r + margin [m].
  double box_margin_m = 0.5;
  // Noise: box centre position sigma [m], velocity sigma [m/s], per-scan dropout probability.
  double position_sigma_m = 0.0;
  double velocity_sigma_mps = 0.0;
  double dropout_probability = 0.0;
  // Report only the obstacles the sensor's field of view meets (false: every direction within
  // range, ground truth as a motion-capture system would give it).
  bool in_sensor_view = false;
};

enum class LatencyModel {
  kFixed,     // the new trajectory takes over at t + latency_s (deterministic)
  kMeasured,  // the measured planning time is charged as sim time (not deterministic)
};

struct PlanningSpec {
  // Planning volume z range [m] (SPOT's code: 0.8 to 3.0).
  double z_min_m = 0.8;
  double z_max_m = 3.0;
  // How far the planners' x-y bounds extend beyond the arena [m]. 0 by the comparison's rules: the
  // vehicle flies only where obstacles move (leaving the arena is out_of_bounds whatever this is).
  double xy_margin_m = 0.0;
  LatencyModel latency_model = LatencyModel::kFixed;
  // Fixed latency [s].
  double latency_s = 0.05;
};

// A method option value with where it was written (validated by the method registry in bench/).
struct OptionValue {
  std::variant<double, bool, std::string> value;
  SourceMark mark;
};

struct MethodSpec {
  MethodSpec() = default;
  // A method by name with its options as written and its mark (implicit: `{name, {}, mark}`).
  MethodSpec(std::string name_, std::map<std::string, OptionValue> options_ = {}, SourceMark mark_ = {})
      : name(std::move(name_)), options(std::move(options_)), mark(std::move(mark_)) {}
  // Method name: a registered method, or a variant's own name (the `method` column).
  std::string name;
  // Options for the method's option struct, by field name.
  std::map<std::string, OptionValue> options;
  SourceMark mark;
  // A variant: the registered method it runs (empty: `name` is the registered method).
  std::string base;
  SourceMark base_mark;
  // A variant's display label (empty: the registered method's label, else the name).
  std::string label;
  // A process planner (docs/process-protocol.md): the program and its arguments (empty: not one),
  // where it runs (the scenario file's folder) and its caps as written (speed_mps, accel_mps2).
  // bench/process turns such an entry into a variant of its `process` descriptor.
  std::vector<std::string> command;
  SourceMark command_mark;
  std::string command_dir;
  std::map<std::string, OptionValue> caps;
  // Filled by the command line from the method registry after validation: every option of the
  // method with its resolved value as text (meta.json `resolved_options`; merge compares these).
  std::map<std::string, std::string> resolved;
  // Filled by the command line for a method from a plugin (or a variant of one): the plugin's path
  // as given and its file hash (meta.json `plugin`; --resume and merge compare the hash).
  std::string plugin_path, plugin_hash;
};

struct ScenarioSpec;

// One value of a swept scenario field, as written (key path `section.field`, value text).
struct SweepSetting {
  std::string key;
  std::string value;
  SourceMark mark;
};

// One cell of a parameter sweep: the scenario with some fields set to other values.
struct SweepCell {
  // Name in the `cell` column of trials.csv: the `name` of an explicit cell, or
  // `key=value key=value` of a cartesian one.
  std::string name;
  // What the cell sets (empty: the scenario as written).
  std::vector<SweepSetting> settings;
  // The scenario with the cell's values, validated like the file itself (its campaign has no
  // cells; the runner uses the file's methods, counts, trials and seed for every cell).
  std::shared_ptr<const ScenarioSpec> spec;
};

struct CampaignSpec {
  // Methods to run. Empty with methods_default when the file names none: the command line then
  // runs the registry's paper methods (the five of Table I), marked at methods_mark.
  std::vector<MethodSpec> methods;
  bool methods_default = false;
  SourceMark methods_mark;
  // Planner plugins (`campaign.plugins`), each resolved against the file's folder when relative,
  // with its mark; the command line loads them before it checks the methods.
  std::vector<std::string> plugins;
  std::vector<SourceMark> plugin_marks;
  // Trials per (method, obstacle count) cell.
  int trials = 50;
  // Campaign seed.
  std::uint64_t seed = 1;
  // Where the `campaign:` section was written (0 when absent).
  SourceMark mark;
  // Sweep cells (`campaign.sweep`, cartesian product, or `campaign.cells`, a list of named cells);
  // empty without a sweep. The same worlds (trial seeds) in every cell.
  std::vector<SweepCell> cells;
};

struct ScenarioSpec {
  // Scenario name (used in seeds and CSV rows).
  std::string name = "paper";
  // File it was read from.
  std::string source_file;
  // Arena x-y box (z hi is the world ceiling) [m].
  Aabb arena = {Vec3(0, -8, 0), Vec3(16, 8, 6)};
  // Start and goal [m] (at rest, yaw 0).
  Vec3 start = Vec3(0, 0, 1.5);
  Vec3 goal = Vec3(16, 0, 1.5);
  // Success: within goal_tolerance_m of the goal before time_limit_s, no collision.
  double goal_tolerance_m = 1.0;
  double time_limit_s = 120.0;
  // Below this height the vehicle has hit the ground [m].
  double ground_z_m = 0.1;
  ObstacleSpec obstacles;
  VehicleSpec vehicle;
  SensorSpec sensor;
  TrackerSpec tracker;
  PlanningSpec planning;
  CampaignSpec campaign;
};

}  // namespace spot::scenario
