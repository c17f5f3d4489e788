// A method of the benchmark as one declaration: its name, its labels, its paper row, its options
// (type, default, unit, range and meaning, once), its caps and its factory. Every method's
// descriptor sits beside its planner (baselines/<m>/src/<m>_method.cpp, planner/spot/src/
// spot_method.cpp); bench/ registers them and derives from them the option validation, `spotsim
// methods`, README's methods list, meta.json's resolved options and the table labels. A plugin
// (README "Add your own planner") hands the same struct to the loop. Planner-side: spot::core only.
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "spot/core/dynamic_limits.hpp"
#include "spot/core/planner.hpp"

namespace spot {

// Type of a method option value.
enum class OptionType { kDouble, kInt, kBool, kString };
// Lower-case name (double, int, bool, string).
const char* to_string(OptionType t);

// One option value (an int option holds an integral double).
using OptionScalar = std::variant<double, bool, std::string>;
// Every declared option of a method by name, resolved (defaults where not set).
using OptionValues = std::map<std::string, OptionScalar>;

// An option value as text: %.6g for numbers, true/false, the string itself.
std::string OptionText(const OptionScalar& v);
// The unit a name's suffix states (_mps3, _mps2, _mps, _deg, _hz, _m, _s; results/SCHEMA.md); "-"
// for none.
std::string UnitOfName(const std::string& name);

// One option a method accepts.
struct OptionDecl {
  // Field name as written in the scenario file.
  std::string name;
  OptionType type = OptionType::kDouble;
  // The method's default.
  OptionScalar default_value = 0.0;
  // The unit (UnitOfName of the name unless given).
  std::string unit = "-";
  // What it means (without unit and default: both are shown from the fields above).
  std::string doc;
  // Closed range of a number (int or double); infinite when unbounded.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

// Empty when `value` is acceptable for `decl` (type, integral for int, finite, within range);
// else what is wrong ("must be int, got ..." / "... is outside [lo, hi]").
std::string CheckOptionValue(const OptionDecl& decl, const OptionScalar& value);

// The paper's Table II means of a method at one obstacle count (successful trials).
struct PaperMeans {
  double length_m = 0.0, replans = 0.0, backups = 0.0, time_s = 0.0;
};

// A method.
struct MethodDescriptor {
  // Name on the command line and in the `method` column (lower case, digits, '-', '_').
  std::string name;
  // Display label (markdown tables, report, figures) and LaTeX label (table --format latex).
  std::string label;
  std::string latex_label;
  // Row in the paper's Table I (1-based; the default campaign runs these in this order); 0: none.
  int paper_row = 0;
  // The paper's Table I success rate [%] by obstacle count (empty: not in the paper).
  std::map<int, double> paper_success_percent;
  // The paper's Table II means by obstacle count (empty: not in Table II).
  std::map<int, PaperMeans> paper_means;
  // Options it accepts.
  std::vector<OptionDecl> options;
  // The caps it declares from its resolved options (the comparison's hard limits: the loop checks
  // every handed-over trajectory against kHandOverTolerance x these). Empty: undeclared (test
  // planners only; then no hand-over check).
  std::function<DynamicLimits(const OptionValues&)> caps;
  // A base for variants only, not a method by itself (the `process` descriptor of the process
  // planners: each is a named variant with its command): MethodRegistry::names() leaves it out and
  // a campaign may not list it by its own name.
  bool base_only = false;
  // Optional check of the resolved options beyond their declared types and ranges (e.g. a process
  // planner's command must name an executable): empty when valid, else the problem, with *option
  // set to the option it concerns (the registry reports it at that option's FILE:LINE:COL).
  std::function<std::string(const OptionValues&, std::string* option)> check;
  // Builds a planner from resolved options (may throw on bad values). Scenario facts reach it
  // through Planner::begin_trial's PlannerContext, never through options.
  std::function<std::unique_ptr<Planner>(const OptionValues&)> factory;
};

// Empty when the descriptor is well formed (a valid name, a factory, unique option names, each
// default of its declared type and within its range, min <= max); else the first problem.
std::string CheckDescriptor(const MethodDescriptor& d);

// The descriptor's defaults overlaid with `set` (assumed checked).
OptionValues ResolveOptions(const MethodDescriptor& d, const OptionValues& set);

// Binds option names to the fields of a method's option struct: one table gives the declared
// options (with the struct's defaults) and the code that copies resolved values in.
template <class Options>
class OptionTable {
 public:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // A floating-point option in [min, max].
  OptionTable& add(std::string name, double Options::*field, std::string doc, double min = -kInf, double max = kInf) {
    push(name, OptionType::kDouble, std::move(doc), min, max, [field](const Options& o) { return OptionScalar(o.*field); },
         [field](const OptionScalar& v, Options* o) { o->*field = std::get<double>(v); });
    return *this;
  }
  // An integer option in [min, max] (written as a number without fraction).
  OptionTable& add(std::string name, int Options::*field, std::string doc, double min = -2e9, double max = 2e9) {
    push(name, OptionType::kInt, std::move(doc), min, max,
         [field](const Options& o) { return OptionScalar(static_cast<double>(o.*field)); },
         [field](const OptionScalar& v, Options* o) { o->*field = static_cast<int>(std::get<double>(v)); });
    return *this;
  }
  // A boolean option.
  OptionTable& add(std::string name, bool Options::*field, std::string doc) {
    push(name, OptionType::kBool, std::move(doc), -kInf, kInf, [field](const Options& o) { return OptionScalar(o.*field); },
         [field](const OptionScalar& v, Options* o) { o->*field = std::get<bool>(v); });
    return *this;
  }
  // A string option.
  OptionTable& add(std::string name, std::string Options::*field, std::string doc) {
    push(name, OptionType::kString, std::move(doc), -kInf, kInf, [field](const Options& o) { return OptionScalar(o.*field); },
         [field](const OptionScalar& v, Options* o) { o->*field = std::get<std::string>(v); });
    return *this;
  }
  // Declared options with their values in `defaults` as default_value.
  std::vector<OptionDecl> decls(const Options& defaults) const {
    std::vector<OptionDecl> out = decls_;
    for (std::size_t i = 0; i < out.size(); ++i) out[i].default_value = get_[i](defaults);
    return out;
  }
  // `defaults` with the (checked) values of `values` copied in.
  Options apply(const OptionValues& values, Options defaults) const {
    for (std::size_t i = 0; i < decls_.size(); ++i) {
      auto it = values.find(decls_[i].name);
      if (it != values.end()) set_[i](it->second, &defaults);
    }
    return defaults;
  }

 private:
  void push(std::string name, OptionType type, std::string doc, double min, double max,
            std::function<OptionScalar(const Options&)> get, std::function<void(const OptionScalar&, Options*)> set) {
    OptionDecl d;
    d.unit = UnitOfName(name);
    d.name = std::move(name);
    d.type = type;
    d.doc = std::move(doc);
    d.min = min;
    d.max = max;
    decls_.push_back(std::move(d));
    get_.push_back(std::move(get));
    set_.push_back(std::move(set));
  }
  std::vector<OptionDecl> decls_;
  std::vector<std::function<OptionScalar(const Options&)>> get_;
  std::vector<std::function<void(const OptionScalar&, Options*)>> set_;
};

// The labels and paper row of a descriptor (the part that is neither options nor code).
struct MethodLabels {
  std::string name, label, latex_label;
  int paper_row = 0;
  std::map<int, double> paper_success_percent;
};

// A descriptor from an option table, the option struct's defaults, a maker (const Options&) ->
// unique_ptr<Planner> and `caps_of` (const Options&) -> DynamicLimits, both from the same
// resolved options. A null caps_of: no declared caps (tests only).
template <class T>
struct NonDeduced {
  using type = T;
};
template <class Options, class Maker>
MethodDescriptor DescribeMethod(MethodLabels labels, OptionTable<Options> table, Options defaults, Maker maker,
                                typename NonDeduced<std::function<DynamicLimits(const Options&)>>::type caps_of) {
  MethodDescriptor d;
  d.name = std::move(labels.name);
  d.label = labels.label.empty() ? d.name : std::move(labels.label);
  d.latex_label = labels.latex_label.empty() ? d.label : std::move(labels.latex_label);
  d.paper_row = labels.paper_row;
  d.paper_success_percent = std::move(labels.paper_success_percent);
  d.options = table.decls(defaults);
  if (caps_of) {
    d.caps = [table, defaults, caps_of](const OptionValues& v) { return caps_of(table.apply(v, defaults)); };
  }
  d.factory = [table = std::move(table), defaults = std::move(defaults),
               maker = std::move(maker)](const OptionValues& v) -> std::unique_ptr<Planner> {
    return maker(table.apply(v, defaults));
  };
  return d;
}

}  // namespace spot
