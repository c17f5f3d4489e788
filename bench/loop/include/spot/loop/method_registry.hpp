// Method registry: method name -> planner factory plus the typed options it accepts. An object, not
// a global: BuiltinMethods() returns one holding every method of the benchmark; tests build their
// own (a planner that throws, one that returns NaN). Options written in a scenario file are checked
// here (unknown option, wrong type) with the option's FILE:LINE:COL.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "spot/core/dynamic_limits.hpp"
#include "spot/core/planner.hpp"
#include "spot/scenario/scenario.hpp"

namespace spot::loop {

// Type of a method option value.
enum class OptionType { kDouble, kInt, kBool, kString };
// Lower-case name (double, int, bool, string).
const char* to_string(OptionType t);

// One option a method accepts.
struct OptionDecl {
  // Field name as written in the scenario file.
  std::string name;
  OptionType type = OptionType::kDouble;
  // What it means, with its unit and default.
  std::string doc;
  // The unit, from the name's suffix (_m, _s, _mps, _mps2, _mps3, _deg, _hz); "-" when none.
  std::string unit = "-";
  // The method's default value as text (filled by MakeMethod from its default options).
  std::string default_value;
};

// The unit a name's suffix states (results/SCHEMA.md conventions); "-" for none.
std::string UnitOfName(const std::string& name);
// An option value as text for listings: %g for numbers, true/false, the string itself.
std::string OptionText(double v);

// Builds a planner for a validated method spec in a scenario.
using PlannerFactory =
    std::function<std::unique_ptr<Planner>(const scenario::MethodSpec&, const scenario::ScenarioSpec&)>;

// A method's speed and acceleration caps for a validated method spec (its options may change them).
using CapsFunction = std::function<DynamicLimits(const scenario::MethodSpec&)>;

// A registered method.
struct MethodEntry {
  // Name on the command line (spot, super-5, straight, ...).
  std::string name;
  // Options it accepts.
  std::vector<OptionDecl> options;
  // Planner factory (may throw on bad values; create() turns that into an error message).
  PlannerFactory factory;
  // The caps the method declares (the comparison's hard limits: the loop checks every handed-over
  // trajectory against kHandOverTolerance x these and measures the flown maxima against them).
  // Empty: undeclared (test planners only; no hand-over check).
  CapsFunction caps;
};

// FormatDiagnostic of the message at mark: "FILE:LINE:COL: error: message" (or
// "spotsim: error: message" when the mark has no file).
std::string FormatError(const scenario::SourceMark& mark, const std::string& message);

class MethodRegistry {
 public:
  // Register (or replace) a method.
  void add(MethodEntry entry);
  // True when the method is registered.
  bool contains(std::string_view name) const;
  // Registered names, sorted.
  std::vector<std::string> names() const;
  // The entry, or null.
  const MethodEntry* find(std::string_view name) const;
  // Empty when the spec is valid; else the first problem as FormatError text (unknown method,
  // unknown option, wrong type).
  std::string validate(const scenario::MethodSpec& spec) const;
  // The same problem as a Diagnostic (at the method's or the option's mark; with a "did you mean"
  // for a mistyped method or option name); nullopt when the spec is valid.
  std::optional<Diagnostic> check(const scenario::MethodSpec& spec) const;
  // The declared caps of a (valid) spec; false when the method is unknown or declares none.
  bool caps(const scenario::MethodSpec& spec, DynamicLimits* out) const;
  // Validate and build; on failure returns null and sets *error (never throws).
  std::unique_ptr<Planner> create(const scenario::MethodSpec& spec, const scenario::ScenarioSpec& scenario,
                                  std::string* error) const;

 private:
  std::map<std::string, MethodEntry, std::less<>> entries_;
};

// Every method of the benchmark (straight, and the others as they land: see builtin_methods.cpp).
MethodRegistry BuiltinMethods();

// Binds option names to the fields of a method's option struct: one table gives both the declared
// options (for validation) and the code that copies the values in.
template <class Options>
class OptionTable {
 public:
  // A floating-point option.
  OptionTable& add(std::string name, double Options::*field, std::string doc) {
    decls_.push_back({name, OptionType::kDouble, std::move(doc), UnitOfName(name), {}});
    show_.push_back([field](const Options& o) { return OptionText(o.*field); });
    setters_.emplace(std::move(name), [field](const scenario::OptionValue& v, Options* o) {
      o->*field = std::get<double>(v.value);
    });
    return *this;
  }
  // An integer option (written as a number without fraction).
  OptionTable& add(std::string name, int Options::*field, std::string doc) {
    decls_.push_back({name, OptionType::kInt, std::move(doc), UnitOfName(name), {}});
    show_.push_back([field](const Options& o) { return std::to_string(o.*field); });
    setters_.emplace(std::move(name), [field](const scenario::OptionValue& v, Options* o) {
      o->*field = static_cast<int>(std::get<double>(v.value));
    });
    return *this;
  }
  // A boolean option.
  OptionTable& add(std::string name, bool Options::*field, std::string doc) {
    decls_.push_back({name, OptionType::kBool, std::move(doc), UnitOfName(name), {}});
    show_.push_back([field](const Options& o) { return std::string(o.*field ? "true" : "false"); });
    setters_.emplace(std::move(name), [field](const scenario::OptionValue& v, Options* o) {
      o->*field = std::get<bool>(v.value);
    });
    return *this;
  }
  // A string option.
  OptionTable& add(std::string name, std::string Options::*field, std::string doc) {
    decls_.push_back({name, OptionType::kString, std::move(doc), UnitOfName(name), {}});
    show_.push_back([field](const Options& o) { return o.*field; });
    setters_.emplace(std::move(name), [field](const scenario::OptionValue& v, Options* o) {
      o->*field = std::get<std::string>(v.value);
    });
    return *this;
  }
  // Declared options.
  const std::vector<OptionDecl>& decls() const { return decls_; }
  // Declared options with their values in `o` as default_value.
  std::vector<OptionDecl> decls_with_defaults(const Options& o) const {
    std::vector<OptionDecl> out = decls_;
    for (std::size_t i = 0; i < out.size(); ++i) out[i].default_value = show_[i](o);
    return out;
  }
  // Copy the (validated) option values of spec into *options.
  void apply(const scenario::MethodSpec& spec, Options* options) const {
    for (const auto& [name, value] : spec.options) {
      auto it = setters_.find(name);
      if (it != setters_.end()) it->second(value, options);
    }
  }

 private:
  std::vector<OptionDecl> decls_;
  std::vector<std::function<std::string(const Options&)>> show_;
  std::map<std::string, std::function<void(const scenario::OptionValue&, Options*)>> setters_;
};

// A method entry from an option table and a maker (const Options&, const ScenarioSpec&) ->
// unique_ptr<Planner>: start from `defaults`, apply the spec's options, build. `caps_of`
// (const Options&) -> DynamicLimits declares the caps from the same resolved options.
template <class Options, class Maker, class CapsOf>
MethodEntry MakeMethod(std::string name, OptionTable<Options> table, Options defaults, Maker maker, CapsOf caps_of) {
  MethodEntry e;
  e.name = std::move(name);
  e.options = table.decls_with_defaults(defaults);
  e.caps = [table, defaults, caps_of](const scenario::MethodSpec& spec) -> DynamicLimits {
    Options o = defaults;
    table.apply(spec, &o);
    return caps_of(o);
  };
  e.factory = [table = std::move(table), defaults = std::move(defaults), maker = std::move(maker)](
                  const scenario::MethodSpec& spec, const scenario::ScenarioSpec& sc) -> std::unique_ptr<Planner> {
    Options o = defaults;
    table.apply(spec, &o);
    return maker(o, sc);
  };
  return e;
}

// The same without declared caps (tests only).
template <class Options, class Maker>
MethodEntry MakeMethod(std::string name, OptionTable<Options> table, Options defaults, Maker maker) {
  MethodEntry e = MakeMethod(std::move(name), std::move(table), std::move(defaults), std::move(maker),
                             [](const Options&) { return DynamicLimits{}; });
  e.caps = nullptr;
  return e;
}

}  // namespace spot::loop
