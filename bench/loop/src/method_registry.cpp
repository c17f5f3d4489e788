#include "spot/loop/method_registry.hpp"

#include "spot/scenario/scenario_io.hpp"

#include <cmath>
#include <cstdio>
#include <exception>

namespace spot::loop {

const char* to_string(OptionType t) {
  switch (t) {
    case OptionType::kDouble: return "double";
    case OptionType::kInt: return "int";
    case OptionType::kBool: return "bool";
    case OptionType::kString: return "string";
  }
  return "unknown";
}

std::string UnitOfName(const std::string& name) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_mps3", "m/s^3"}, {"_mps2", "m/s^2"}, {"_mps", "m/s"}, {"_deg", "deg"}, {"_hz", "Hz"}, {"_m", "m"}, {"_s", "s"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::string s = suffix;
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) return unit;
  }
  return "-";
}

std::string OptionText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string FormatError(const scenario::SourceMark& mark, const std::string& message) {
  return FormatDiagnostic(Diagnostic{mark, "", message});
}

void MethodRegistry::add(MethodEntry entry) {
  std::string key = entry.name;
  entries_[key] = std::move(entry);
}

bool MethodRegistry::contains(std::string_view name) const { return entries_.find(name) != entries_.end(); }

std::vector<std::string> MethodRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& kv : entries_) out.push_back(kv.first);
  return out;
}

const MethodEntry* MethodRegistry::find(std::string_view name) const {
  auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

namespace {

// Which variant alternative a value holds, as an option type (numbers are doubles until checked).
bool Matches(const scenario::OptionValue& v, OptionType t) {
  switch (t) {
    case OptionType::kDouble: return std::holds_alternative<double>(v.value);
    case OptionType::kInt: {
      if (!std::holds_alternative<double>(v.value)) return false;
      const double x = std::get<double>(v.value);
      return std::isfinite(x) && std::floor(x) == x && std::abs(x) < 2e9;
    }
    case OptionType::kBool: return std::holds_alternative<bool>(v.value);
    case OptionType::kString: return std::holds_alternative<std::string>(v.value);
  }
  return false;
}

const char* HeldType(const scenario::OptionValue& v) {
  if (std::holds_alternative<double>(v.value)) return "number";
  if (std::holds_alternative<bool>(v.value)) return "bool";
  return "string";
}

}  // namespace

std::optional<Diagnostic> MethodRegistry::check(const scenario::MethodSpec& spec) const {
  const MethodEntry* e = find(spec.name);
  if (!e) {
    std::string known;
    for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
    std::string msg = "unknown method '" + spec.name + "'";
    const std::string s = scenario::SuggestClosest(spec.name, names());
    if (!s.empty()) msg += "; did you mean '" + s + "'?";
    return Diagnostic{spec.mark, "", msg + " (known: " + known + ")"};
  }
  for (const auto& [name, value] : spec.options) {
    const OptionDecl* decl = nullptr;
    for (const OptionDecl& d : e->options)
      if (d.name == name) decl = &d;
    if (!decl) {
      std::string known;
      std::vector<std::string> option_names;
      for (const OptionDecl& d : e->options) {
        known += (known.empty() ? "" : ", ") + d.name;
        option_names.push_back(d.name);
      }
      std::string msg = "unknown option '" + name + "' for method '" + spec.name + "'";
      const std::string s = scenario::SuggestClosest(name, option_names);
      if (!s.empty()) msg += "; did you mean '" + s + "'?";
      return Diagnostic{value.mark, "", msg + (known.empty() ? std::string(" (it takes none)") : " (known: " + known + ")")};
    }
    if (!Matches(value, decl->type))
      return Diagnostic{value.mark, "", "option '" + name + "' of method '" + spec.name + "' must be " +
                                            to_string(decl->type) + ", got " + HeldType(value)};
  }
  return std::nullopt;
}

std::string MethodRegistry::validate(const scenario::MethodSpec& spec) const {
  const std::optional<Diagnostic> d = check(spec);
  return d ? FormatDiagnostic(*d) : std::string();
}

bool MethodRegistry::caps(const scenario::MethodSpec& spec, DynamicLimits* out) const {
  const MethodEntry* e = find(spec.name);
  if (!e || !e->caps || !validate(spec).empty()) return false;
  *out = e->caps(spec);
  return true;
}

std::unique_ptr<Planner> MethodRegistry::create(const scenario::MethodSpec& spec,
                                                const scenario::ScenarioSpec& scenario, std::string* error) const {
  std::string msg = validate(spec);
  if (!msg.empty()) {
    if (error) *error = msg;
    return nullptr;
  }
  try {
    std::unique_ptr<Planner> p = find(spec.name)->factory(spec, scenario);
    if (!p && error) *error = FormatError(spec.mark, "method '" + spec.name + "' could not be built");
    return p;
  } catch (const std::exception& ex) {
    if (error) *error = FormatError(spec.mark, "method '" + spec.name + "': " + ex.what());
  } catch (...) {
    if (error) *error = FormatError(spec.mark, "method '" + spec.name + "': unknown exception");
  }
  return nullptr;
}

}  // namespace spot::loop
