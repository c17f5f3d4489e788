// The field table of the scenario spec structs (scenario.hpp): one row per YAML key with its type,
// unit, accepted range, default and meaning. It drives the keys the validator accepts (and the
// sweepable keys), meta.json's `scenario` (bench/campaign/src/meta.cpp), the scenario section of
// results/SCHEMA.md (`spotsim schema --format md`, checked current by a test) and its defaults are
// read from a default ScenarioSpec, so they cannot drift from scenario.hpp.
#pragma once

#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "spot/scenario/scenario.hpp"

namespace spot::scenario {

enum class FieldType { kString, kNumber, kInteger, kBool, kEnum, kPoint, kRange, kCounts };
// As written in the schema: string, number, integer, bool, enum, point [x, y, z], range [lo, hi], list of counts.
const char* to_string(FieldType t);

// A field's value in a spec (points and ranges as lists of numbers).
using FieldValue = std::variant<std::string, double, int, bool, std::vector<double>, std::vector<int>>;

// Where a number, integer or bool field lives in a spec (for the validator to fill it).
using FieldRef = std::variant<std::monostate, double*, int*, bool*>;

struct FieldInfo {
  // Section (`vehicle`, ...; "" for the top level, `arena` for lo/hi) and key.
  std::string section, key;
  FieldType type = FieldType::kNumber;
  std::string unit;   // "-" when none
  std::string range;  // what validation accepts, as text (enums: the names)
  std::string help;
  // The value in a spec.
  std::function<FieldValue(const ScenarioSpec&)> get;
  // Numbers and integers of a section: the walker accepts [lo, hi] (lo excluded when open_lo).
  double lo = 0.0, hi = 0.0;
  bool open_lo = false;
  // Numbers, integers and bools of a section: the field to fill (others: empty, read by hand).
  std::function<FieldRef(ScenarioSpec&)> ref;
  // `section.key` (or `key` at the top level).
  std::string path() const { return section.empty() ? key : section + "." + key; }
};

// Every field, in file order (top level, arena, obstacles, vehicle, sensor, tracker, planning).
const std::vector<FieldInfo>& ScenarioFields();

// The keys a section accepts ("" = top level, which also holds the sections and `campaign`).
std::vector<std::string> SectionKeys(const std::string& section);

// A value as text for docs (%g numbers, [a, b] lists, true/false).
std::string FieldText(const FieldValue& v);

// The generated part of results/SCHEMA.md "Scenario files": one table row per field.
std::string ScenarioSchemaMarkdown();

}  // namespace spot::scenario
