// Method registry: the methods a run may fly, each one MethodDescriptor (spot/core/
// method_descriptor.hpp) registered by name. An object, not a global: BuiltinMethods() returns one
// holding every method of the benchmark (builtin_methods.cpp, one line per method); plugins add
// theirs (plugin_loader.hpp); tests build their own. A campaign's method spec is either a
// registered name or a variant (`{name: spot-500, base: spot, options: {...}}`): a new name running
// its base's descriptor with other option values. Options written in a scenario file or with
// --set-option are checked here (unknown option, wrong type, out of range) at their FILE:LINE:COL.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "spot/core/dynamic_limits.hpp"
#include "spot/core/method_descriptor.hpp"
#include "spot/core/planner.hpp"
#include "spot/scenario/scenario.hpp"

namespace spot::loop {

// FormatDiagnostic of the message at mark: "FILE:LINE:COL: error: message" (or
// "spotsim: error: message" when the mark has no file).
std::string FormatError(const scenario::SourceMark& mark, const std::string& message);

// Options renamed so that one idea has one name across methods: old name -> new name. The old
// name is refused with a hint.
const std::map<std::string, std::string>& RenamedOptions();

class MethodRegistry {
 public:
  // Register (or replace) a method (built-ins, tests).
  void add(MethodDescriptor descriptor);
  // Register a method that must be new and well formed (plugins): empty when added, else why not
  // (CheckDescriptor's problem, or a name that is already registered).
  std::string add_new(MethodDescriptor descriptor);
  // True when the method is registered.
  bool contains(std::string_view name) const;
  // Registered method names, sorted (bases only for variants, MethodDescriptor::base_only, left out).
  std::vector<std::string> names() const;
  // The descriptor, or null.
  const MethodDescriptor* find(std::string_view name) const;
  // The descriptor a spec runs: its base for a variant, else its own name's; null when unknown.
  const MethodDescriptor* descriptor_of(const scenario::MethodSpec& spec) const;
  // The problem of a spec as a Diagnostic (at the method's, the base's or the option's mark; with
  // a "did you mean" for a mistyped name): unknown method or base, a variant named like a
  // registered method, unknown or renamed option, wrong type, out of range. nullopt when valid.
  std::optional<Diagnostic> check(const scenario::MethodSpec& spec) const;
  // check() as FormatError text; empty when valid.
  std::string validate(const scenario::MethodSpec& spec) const;
  // Every declared option of a valid spec's descriptor, its value set or the default.
  OptionValues resolve(const scenario::MethodSpec& spec) const;
  // The declared caps of a (valid) spec; false when it is unknown or declares none.
  bool caps(const scenario::MethodSpec& spec, DynamicLimits* out) const;
  // Validate and build; on failure returns null and sets *error (never throws).
  std::unique_ptr<Planner> create(const scenario::MethodSpec& spec, std::string* error) const;
  // The display label of a spec: its own label, else its descriptor's, else its name.
  std::string label_of(const scenario::MethodSpec& spec) const;
  // Names of the methods with a paper row, in the paper's row order (the default campaign).
  std::vector<std::string> paper_methods() const;

 private:
  std::map<std::string, MethodDescriptor, std::less<>> entries_;
};

// A descriptor without options nor declared caps (test planners).
MethodDescriptor PlainMethod(std::string name, std::function<std::unique_ptr<Planner>()> make);

// Every method of the benchmark (builtin_methods.cpp).
MethodRegistry BuiltinMethods();

// The trial's PlannerContext: the scenario's vehicle and sensor, the planning bounds and the
// method's caps (null: none declared).
PlannerContext PlannerContextOf(const scenario::ScenarioSpec& scenario, const Aabb& bounds, const DynamicLimits* caps);

}  // namespace spot::loop
