#include "spot/scenario/fields.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "spot/scenario/scenario_io.hpp"

namespace spot::scenario {

const char* to_string(FieldType t) {
  switch (t) {
    case FieldType::kString: return "string";
    case FieldType::kNumber: return "number";
    case FieldType::kInteger: return "integer";
    case FieldType::kBool: return "bool";
    case FieldType::kEnum: return "enum";
    case FieldType::kPoint: return "point [x, y, z]";
    case FieldType::kRange: return "range [lo, hi]";
    case FieldType::kCounts: return "list of counts";
  }
  return "?";
}

namespace {

std::vector<double> V(const Vec3& p) { return {p.x(), p.y(), p.z()}; }
std::vector<double> R(const UniformRange& r) { return {r.lo, r.hi}; }

// Rows are `{section, key, type, unit, range, help, getter}`.
#define SPOT_FIELD(section, key, type, unit, range, help, expr) \
  FieldInfo{section, key, FieldType::type, unit, range, help, [](const ScenarioSpec& s) -> FieldValue { return expr; }, 0.0, 0.0, false, nullptr}

// A number, integer or bool of a section: validated by the walker with [lo, hi] (lo excluded when
// open_lo); `note` states a cross-field rule checked by hand (scenario_io.cpp).
#define SPOT_SCALAR(section, key, type, unit, lo, hi, open_lo, note, help, member)                          \
  FieldInfo{section, key, FieldType::type, unit, RangeText(FieldType::type, lo, hi, open_lo, note), help,          \
            [](const ScenarioSpec& s) -> FieldValue { return s.member; }, lo, hi, open_lo,                       \
            [](ScenarioSpec& s) -> FieldRef { return &s.member; }}

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string RangeText(FieldType t, double lo, double hi, bool open_lo, const char* note) {
  std::string r;
  if (t == FieldType::kBool) r = "true, false";
  else if (std::isinf(hi)) r = (open_lo ? "> " : ">= ") + Num(lo);
  else r = (open_lo ? "(" : "[") + Num(lo) + ", " + Num(hi) + "]";
  if (note[0] != '\0') r += std::string(", ") + note;
  return r;
}

std::vector<FieldInfo> MakeFields() {
  return {
      SPOT_FIELD("", "name", kString, "-", "letters, digits, - _ . (required)", "scenario name (seeds the worlds, names the output)", s.name),
      SPOT_FIELD("", "start", kPoint, "m", "inside the arena, above ground_z_m", "start position", V(s.start)),
      SPOT_FIELD("", "goal", kPoint, "m", "inside the arena, above ground_z_m", "goal position", V(s.goal)),
      SPOT_FIELD("", "goal_tolerance_m", kNumber, "m", "> 0", "success within this distance of the goal", s.goal_tolerance_m),
      SPOT_FIELD("", "time_limit_s", kNumber, "s", "> 0", "sim time before a trial is a timeout", s.time_limit_s),
      SPOT_FIELD("", "ground_z_m", kNumber, "m", ">= -1e9", "ground height (below it: a ground collision)", s.ground_z_m),
      SPOT_FIELD("arena", "lo", kPoint, "m", "lo < hi on every axis", "arena box, low corner", V(s.arena.lo)),
      SPOT_FIELD("arena", "hi", kPoint, "m", "lo < hi on every axis", "arena box, high corner", V(s.arena.hi)),
      SPOT_FIELD("obstacles", "counts", kCounts, "-", "non-empty, each in [0, 100000], no repeats", "obstacle counts of the campaign (one cell each)", s.obstacles.counts),
      SPOT_FIELD("obstacles", "diameter_m", kRange, "m", "0 < lo <= hi", "cylinder diameter", R(s.obstacles.diameter_m)),
      SPOT_SCALAR("obstacles", "height_m", kNumber, "m", 0, 1e9, true, "", "cylinder height", obstacles.height_m),
      SPOT_FIELD("obstacles", "velocity_model", kEnum, "-", "speed_heading, per_axis, static", "how a cylinder's velocity is drawn", std::string(to_string(s.obstacles.velocity_model))),
      SPOT_FIELD("obstacles", "speed_mps", kRange, "m/s", "0 <= lo <= hi", "speed range (speed_heading)", R(s.obstacles.speed_mps)),
      SPOT_FIELD("obstacles", "axis_velocity_mps", kRange, "m/s", "lo <= hi", "per-axis velocity range (per_axis)", R(s.obstacles.axis_velocity_mps)),
      SPOT_SCALAR("obstacles", "clear_of_start_goal_m", kNumber, "m", 0, kInf, false, "", "minimum distance from a cylinder's surface to start and goal", obstacles.clear_of_start_goal_m),
      SPOT_SCALAR("obstacles", "min_gap_m", kNumber, "m", 0, kInf, false, "", "minimum gap between two cylinders at spawn (0: not overlapping)", obstacles.min_gap_m),
      SPOT_SCALAR("obstacles", "max_spawn_attempts", kInteger, "-", 1, 100000000, false, "", "rejection-sampling attempts per obstacle before the world is an error", obstacles.max_spawn_attempts),
      SPOT_SCALAR("vehicle", "collision_radius_m", kNumber, "m", 0, 10, true, "", "collision cylinder radius", vehicle.collision_radius_m),
      SPOT_SCALAR("vehicle", "collision_height_m", kNumber, "m", 0, 10, true, "", "collision cylinder height", vehicle.collision_height_m),
      SPOT_SCALAR("vehicle", "thrust_to_weight", kNumber, "-", 1, 100, true, "", "thrust-to-weight ratio (sets the motor speed limit)", vehicle.thrust_to_weight),
      SPOT_SCALAR("vehicle", "drag", kBool, "-", 0, 0, false, "", "rotor drag (gym-pybullet-drones)", vehicle.drag),
      SPOT_SCALAR("vehicle", "ground_effect", kBool, "-", 0, 0, false, "", "ground effect (gym-pybullet-drones)", vehicle.ground_effect),
      SPOT_SCALAR("vehicle", "physics_hz", kNumber, "Hz", 0, 100000, true, "", "physics rate", vehicle.physics_hz),
      SPOT_SCALAR("vehicle", "control_hz", kNumber, "Hz", 0, 100000, true, "divides physics_hz", "controller rate", vehicle.control_hz),
      SPOT_FIELD("sensor", "kind", kEnum, "-", "lidar, depth", "sensor model", std::string(to_string(s.sensor.kind))),
      SPOT_SCALAR("sensor", "range_m", kNumber, "m", 0, 1000, true, "", "maximum range", sensor.range_m),
      SPOT_SCALAR("sensor", "rate_hz", kNumber, "Hz", 0, 100000, true, "divides physics_hz", "scan rate", sensor.rate_hz),
      SPOT_SCALAR("sensor", "mount_height_m", kNumber, "m", -10, 10, false, "", "mount offset above the body centre", sensor.mount_height_m),
      SPOT_SCALAR("sensor", "lidar_horizontal_rays", kInteger, "-", 1, 100000, false, "", "lidar: horizontal ray count", sensor.lidar_horizontal_rays),
      SPOT_SCALAR("sensor", "lidar_vertical_rays", kInteger, "-", 1, 100000, false, "", "lidar: vertical ray count", sensor.lidar_vertical_rays),
      SPOT_SCALAR("sensor", "lidar_elevation_half_deg", kNumber, "deg", 0, 90, true, "", "lidar: elevation half-span", sensor.lidar_elevation_half_deg),
      SPOT_SCALAR("sensor", "depth_fov_h_deg", kNumber, "deg", 0, 179, true, "", "depth camera: horizontal field of view", sensor.depth_fov_h_deg),
      SPOT_SCALAR("sensor", "depth_fov_v_deg", kNumber, "deg", 0, 179, true, "", "depth camera: vertical field of view", sensor.depth_fov_v_deg),
      SPOT_SCALAR("sensor", "depth_width_px", kInteger, "px", 1, 100000, false, "", "depth camera: width", sensor.depth_width_px),
      SPOT_SCALAR("sensor", "depth_height_px", kInteger, "px", 1, 100000, false, "", "depth camera: height", sensor.depth_height_px),
      SPOT_SCALAR("sensor", "yaw_follows_motion", kBool, "-", 0, 0, false, "", "the reference heading turns toward the direction of motion", sensor.yaw_follows_motion),
      SPOT_SCALAR("tracker", "range_m", kNumber, "m", 0, 1000, false, "", "obstacles within this range are reported", tracker.range_m),
      SPOT_SCALAR("tracker", "box_margin_m", kNumber, "m", 0, 100, false, "", "box side = 2 r + margin", tracker.box_margin_m),
      SPOT_SCALAR("tracker", "position_sigma_m", kNumber, "m", 0, 100, false, "", "noise: box centre position sigma", tracker.position_sigma_m),
      SPOT_SCALAR("tracker", "velocity_sigma_mps", kNumber, "m/s", 0, 100, false, "", "noise: velocity sigma", tracker.velocity_sigma_mps),
      SPOT_SCALAR("tracker", "dropout_probability", kNumber, "-", 0, 1, false, "", "noise: per-scan dropout probability", tracker.dropout_probability),
      SPOT_SCALAR("tracker", "in_sensor_view", kBool, "-", 0, 0, false, "", "report only obstacles the same scan returned a point from (the sensor's field of view, beams, range and occlusion; false: every direction, as motion capture)", tracker.in_sensor_view),
      SPOT_SCALAR("planning", "z_min_m", kNumber, "m", -1e9, kInf, false, "below z_max_m", "planning volume, low z", planning.z_min_m),
      SPOT_SCALAR("planning", "z_max_m", kNumber, "m", -1e9, kInf, false, "above z_min_m", "planning volume, high z", planning.z_max_m),
      SPOT_SCALAR("planning", "xy_margin_m", kNumber, "m", 0, kInf, false, "", "how far the planners' x-y bounds extend beyond the arena", planning.xy_margin_m),
      SPOT_FIELD("planning", "latency_model", kEnum, "-", "fixed, measured", "fixed: a new trajectory takes over at t + latency_s; measured: the planning time is charged (not deterministic)", std::string(to_string(s.planning.latency_model))),
      SPOT_SCALAR("planning", "latency_s", kNumber, "s", 0, 10, false, "", "fixed latency", planning.latency_s),
  };
}

#undef SPOT_FIELD
#undef SPOT_SCALAR

}  // namespace

const std::vector<FieldInfo>& ScenarioFields() {
  static const std::vector<FieldInfo> kFields = MakeFields();
  return kFields;
}

std::vector<std::string> SectionKeys(const std::string& section) {
  std::vector<std::string> out;
  if (section == "campaign") return {"methods", "trials", "seed", "sweep", "cells", "plugins"};
  for (const FieldInfo& f : ScenarioFields()) {
    if (section.empty() && !f.section.empty()) {
      if (std::find(out.begin(), out.end(), f.section) == out.end()) out.push_back(f.section);
    } else if (f.section == section) {
      out.push_back(f.key);
    }
  }
  if (section.empty()) out.push_back("campaign");
  return out;
}

std::string FieldText(const FieldValue& v) {
  char buf[32];
  auto num = [&buf](double x) {
    std::snprintf(buf, sizeof buf, "%g", x);
    return std::string(buf);
  };
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* d = std::get_if<double>(&v)) return num(*d);
  if (const auto* i = std::get_if<int>(&v)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  std::string out = "[";
  if (const auto* l = std::get_if<std::vector<double>>(&v))
    for (std::size_t k = 0; k < l->size(); ++k) out += (k ? ", " : "") + num((*l)[k]);
  if (const auto* l = std::get_if<std::vector<int>>(&v))
    for (std::size_t k = 0; k < l->size(); ++k) out += (k ? ", " : "") + std::to_string((*l)[k]);
  return out + "]";
}

std::string ScenarioSchemaMarkdown() {
  const ScenarioSpec defaults;
  std::string o = "| key | type | unit | accepted | default | meaning |\n|---|---|---|---|---|---|\n";
  for (const FieldInfo& f : ScenarioFields()) {
    const std::string def = f.key == "name" ? "-" : FieldText(f.get(defaults));
    o += "| `" + f.path() + "` | " + to_string(f.type) + " | " + f.unit + " | " + f.range + " | " + def + " | " + f.help + " |\n";
  }
  return o;
}

}  // namespace spot::scenario
