#include "spot/loop/method_registry.hpp"

#include <cmath>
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

std::string FormatError(const scenario::SourceMark& mark, const std::string& message) {
  if (mark.file.empty()) return "error: " + message;
  return mark.file + ":" + std::to_string(mark.line) + ":" + std::to_string(mark.column) + ": error: " + message;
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

std::string MethodRegistry::validate(const scenario::MethodSpec& spec) const {
  const MethodEntry* e = find(spec.name);
  if (!e) {
    std::string known;
    for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
    return FormatError(spec.mark, "unknown method '" + spec.name + "' (known: " + known + ")");
  }
  for (const auto& [name, value] : spec.options) {
    const OptionDecl* decl = nullptr;
    for (const OptionDecl& d : e->options)
      if (d.name == name) decl = &d;
    if (!decl) {
      std::string known;
      for (const OptionDecl& d : e->options) known += (known.empty() ? "" : ", ") + d.name;
      return FormatError(value.mark, "unknown option '" + name + "' for method '" + spec.name + "'" +
                                         (known.empty() ? std::string(" (it takes none)") : " (known: " + known + ")"));
    }
    if (!Matches(value, decl->type))
      return FormatError(value.mark, "option '" + name + "' of method '" + spec.name + "' must be " +
                                         to_string(decl->type) + ", got " + HeldType(value));
  }
  return {};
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
