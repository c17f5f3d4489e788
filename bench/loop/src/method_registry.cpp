#include "spot/loop/method_registry.hpp"

#include "spot/scenario/scenario_io.hpp"

#include <algorithm>
#include <exception>

namespace spot::loop {

std::string FormatError(const scenario::SourceMark& mark, const std::string& message) {
  return FormatDiagnostic(Diagnostic{mark, "", message});
}

const std::map<std::string, std::string>& RenamedOptions() {
  // SUPER's and SOGM's planning period had their own name before the descriptors (issue 20).
  static const std::map<std::string, std::string> kRenamed = {{"replan_period_s", "period_s"}};
  return kRenamed;
}

void MethodRegistry::add(MethodDescriptor descriptor) {
  std::string key = descriptor.name;
  entries_[key] = std::move(descriptor);
}

std::string MethodRegistry::add_new(MethodDescriptor descriptor) {
  const std::string bad = CheckDescriptor(descriptor);
  if (!bad.empty()) return bad;
  if (contains(descriptor.name)) return "method '" + descriptor.name + "' is already registered (a built-in or another plugin)";
  add(std::move(descriptor));
  return "";
}

bool MethodRegistry::contains(std::string_view name) const { return entries_.find(name) != entries_.end(); }

std::vector<std::string> MethodRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& kv : entries_)
    if (!kv.second.base_only) out.push_back(kv.first);
  return out;
}

const MethodDescriptor* MethodRegistry::find(std::string_view name) const {
  auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

const MethodDescriptor* MethodRegistry::descriptor_of(const scenario::MethodSpec& spec) const {
  return find(spec.base.empty() ? spec.name : spec.base);
}

namespace {

std::string JoinNames(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// "unknown method 'x'; did you mean 'y'? (known: ...)".
std::string UnknownMethod(const char* what, const std::string& name, const std::vector<std::string>& known) {
  std::string msg = std::string("unknown ") + what + " '" + name + "'";
  const std::string s = scenario::SuggestClosest(name, known);
  if (!s.empty()) msg += "; did you mean '" + s + "'?";
  return msg + " (known: " + JoinNames(known) + ")";
}

}  // namespace

std::optional<Diagnostic> MethodRegistry::check(const scenario::MethodSpec& spec) const {
  const bool variant = !spec.base.empty();
  if (variant && contains(spec.name))
    return Diagnostic{spec.mark, "", "variant name '" + spec.name + "' is a registered method; give the variant its own name"};
  const MethodDescriptor* e = descriptor_of(spec);
  if (!e) {
    if (variant) return Diagnostic{spec.base_mark, "", UnknownMethod("base method", spec.base, names())};
    return Diagnostic{spec.mark, "", UnknownMethod("method", spec.name, names())};
  }
  if (!variant && e->base_only)
    return Diagnostic{spec.mark, "", "'" + spec.name + "' is not a method by itself but the base of variants (" +
                                         e->label + "s: {name, command, caps} in a scenario file, or --planner-cmd)"};
  for (const auto& [name, value] : spec.options) {
    const OptionDecl* decl = nullptr;
    for (const OptionDecl& d : e->options)
      if (d.name == name) decl = &d;
    if (!decl) {
      std::vector<std::string> option_names;
      for (const OptionDecl& d : e->options) option_names.push_back(d.name);
      std::string msg = "unknown option '" + name + "' for method '" + e->name + "'";
      const auto renamed = RenamedOptions().find(name);
      if (renamed != RenamedOptions().end() &&
          std::find(option_names.begin(), option_names.end(), renamed->second) != option_names.end()) {
        return Diagnostic{value.mark, "", msg + ": it was renamed '" + renamed->second + "' (one name across methods)"};
      }
      const std::string s = scenario::SuggestClosest(name, option_names);
      if (!s.empty()) msg += "; did you mean '" + s + "'?";
      return Diagnostic{value.mark, "",
                        msg + (option_names.empty() ? std::string(" (it takes none)") : " (known: " + JoinNames(option_names) + ")")};
    }
    const std::string bad = CheckOptionValue(*decl, value.value);
    if (!bad.empty()) return Diagnostic{value.mark, "", "option '" + name + "' of method '" + spec.name + "' " + bad};
  }
  if (e->check) {
    std::string option;
    const std::string bad = e->check(resolve(spec), &option);
    if (!bad.empty()) {
      const auto it = spec.options.find(option);
      return Diagnostic{it != spec.options.end() ? it->second.mark : spec.mark, "", "method '" + spec.name + "': " + bad};
    }
  }
  return std::nullopt;
}

std::string MethodRegistry::validate(const scenario::MethodSpec& spec) const {
  const std::optional<Diagnostic> d = check(spec);
  return d ? FormatDiagnostic(*d) : std::string();
}

OptionValues MethodRegistry::resolve(const scenario::MethodSpec& spec) const {
  const MethodDescriptor* e = descriptor_of(spec);
  if (!e) return {};
  OptionValues set;
  for (const auto& [name, value] : spec.options) set[name] = value.value;
  return ResolveOptions(*e, set);
}

bool MethodRegistry::caps(const scenario::MethodSpec& spec, DynamicLimits* out) const {
  const MethodDescriptor* e = descriptor_of(spec);
  if (!e || !e->caps || check(spec)) return false;
  *out = e->caps(resolve(spec));
  return true;
}

std::unique_ptr<Planner> MethodRegistry::create(const scenario::MethodSpec& spec, std::string* error) const {
  std::string msg = validate(spec);
  if (!msg.empty()) {
    if (error) *error = msg;
    return nullptr;
  }
  try {
    std::unique_ptr<Planner> p = descriptor_of(spec)->factory(resolve(spec));
    if (!p && error) *error = FormatError(spec.mark, "method '" + spec.name + "' could not be built");
    return p;
  } catch (const std::exception& ex) {
    if (error) *error = FormatError(spec.mark, "method '" + spec.name + "': " + ex.what());
  } catch (...) {
    if (error) *error = FormatError(spec.mark, "method '" + spec.name + "': unknown exception");
  }
  return nullptr;
}

std::string MethodRegistry::label_of(const scenario::MethodSpec& spec) const {
  if (!spec.label.empty()) return spec.label;
  if (spec.base.empty()) {
    if (const MethodDescriptor* e = find(spec.name)) return e->label;
  }
  return spec.name;
}

std::vector<std::string> MethodRegistry::paper_methods() const {
  std::vector<const MethodDescriptor*> rows;
  for (const auto& kv : entries_)
    if (kv.second.paper_row > 0) rows.push_back(&kv.second);
  std::stable_sort(rows.begin(), rows.end(),
                   [](const MethodDescriptor* a, const MethodDescriptor* b) { return a->paper_row < b->paper_row; });
  std::vector<std::string> out;
  for (const MethodDescriptor* d : rows) out.push_back(d->name);
  return out;
}

MethodDescriptor PlainMethod(std::string name, std::function<std::unique_ptr<Planner>()> make) {
  MethodDescriptor d;
  d.name = std::move(name);
  d.label = d.name;
  d.latex_label = d.name;
  d.factory = [make = std::move(make)](const OptionValues&) { return make(); };
  return d;
}

PlannerContext PlannerContextOf(const scenario::ScenarioSpec& s, const Aabb& bounds, const DynamicLimits* caps) {
  PlannerContext c;
  c.vehicle_radius_m = s.vehicle.collision_radius_m;
  c.vehicle_height_m = s.vehicle.collision_height_m;
  c.sensor = s.sensor.kind == scenario::SensorKind::kLidar ? PlannerContext::Sensor::kLidar : PlannerContext::Sensor::kDepth;
  c.sensor_mount_height_m = s.sensor.mount_height_m;
  c.sensing_range_m = s.sensor.range_m;
  c.lidar_horizontal_rays = s.sensor.lidar_horizontal_rays;
  c.lidar_vertical_rays = s.sensor.lidar_vertical_rays;
  c.lidar_elevation_half_deg = s.sensor.lidar_elevation_half_deg;
  c.depth_fov_h_deg = s.sensor.depth_fov_h_deg;
  c.depth_fov_v_deg = s.sensor.depth_fov_v_deg;
  c.bounds = bounds;
  c.goal_tolerance_m = s.goal_tolerance_m;
  c.has_caps = caps != nullptr;
  if (caps) {
    c.max_speed_mps = caps->max_speed_mps;
    c.max_accel_mps2 = caps->max_accel_mps2;
  }
  return c;
}

}  // namespace spot::loop
