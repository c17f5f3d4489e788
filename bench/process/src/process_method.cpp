#include "spot/process/process_method.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "spot/process/process_planner.hpp"
#include "spot/scenario/scenario_io.hpp"

namespace spot::process {

namespace {

using nlohmann::json;

struct ProcessMethodOptions {
  std::string method = "process";
  std::string command = "[]";
  std::string working_dir;
  double speed_mps = 1.0;
  double accel_mps2 = 2.0;
  double period_s = 0.2;
  double timeout_s = 60.0;
  int max_line_bytes = 16 << 20;
  std::string stderr_log;
  std::string planner_options = "{}";
};

// The command as argv, or empty with *error.
std::vector<std::string> Argv(const std::string& text, std::string* error) {
  const json j = json::parse(text, nullptr, false);
  std::vector<std::string> argv;
  if (!j.is_array() || j.empty()) {
    *error = "command must be a non-empty list of strings";
    return {};
  }
  for (const json& a : j) {
    if (!a.is_string() || a.get<std::string>().empty()) {
      *error = "command must be a non-empty list of non-empty strings";
      return {};
    }
    argv.push_back(a.get<std::string>());
  }
  return argv;
}

std::string Check(const OptionValues& v, std::string* option) {
  std::string error;
  const std::vector<std::string> argv = Argv(std::get<std::string>(v.at("command")), &error);
  if (argv.empty()) {
    *option = "command";
    return error;
  }
  if (ResolveProgram(argv.front(), std::get<std::string>(v.at("working_dir")), &error).empty()) {
    *option = "command";
    return "cannot run the command: " + error;
  }
  const json o = json::parse(std::get<std::string>(v.at("planner_options")), nullptr, false);
  if (!o.is_object()) {
    *option = "planner_options";
    return "planner_options must be a JSON object";
  }
  return "";
}

// The options the loop takes; every other option of a process method is the planner's own.
bool IsLoopOption(const std::string& name) {
  return name == "period_s" || name == "timeout_s" || name == "max_line_bytes" || name == "stderr_log";
}

json JsonOf(const scenario::OptionValue& v) {
  if (const double* d = std::get_if<double>(&v.value)) return *d;
  if (const bool* b = std::get_if<bool>(&v.value)) return *b;
  return std::get<std::string>(v.value);
}

}  // namespace

void MakeProcessVariant(scenario::MethodSpec* spec) {
  if (spec->command.empty()) return;
  spec->base = kProcessMethodName;
  spec->base_mark = spec->command_mark;
  json planner_options = json::object();
  SourceMark planner_mark = spec->mark;
  std::map<std::string, scenario::OptionValue> options;
  for (const auto& [name, value] : spec->options) {
    if (IsLoopOption(name)) {
      // The loop's numbers may be written quoted; stderr_log is a path whatever it looks like.
      scenario::OptionValue v = value;
      const std::string* s = std::get_if<std::string>(&value.value);
      if (name == "stderr_log" && !s) v.value = JsonOf(value).dump();
      if (name != "stderr_log" && s) v.value = scenario::TypeOptionScalar(*s, false).value;
      options[name] = v;
    } else {
      planner_options[name] = JsonOf(value);
      planner_mark = value.mark;
    }
  }
  auto text = [](std::string s, const SourceMark& mark) {
    scenario::OptionValue v;
    v.value = std::move(s);
    v.mark = mark;
    return v;
  };
  options["method"] = text(spec->name, spec->mark);
  options["command"] = text(json(spec->command).dump(), spec->command_mark);
  options["working_dir"] = text(spec->command_dir, spec->command_mark);
  options["planner_options"] = text(planner_options.dump(), planner_mark);
  for (const auto& [name, value] : spec->caps) options[name] = value;
  spec->options = std::move(options);
}

MethodDescriptor ProcessMethod() {
  using O = ProcessMethodOptions;
  OptionTable<O> table;
  table.add("method", &O::method, "the method's name, sent in hello (set by the scenario loader)")
      .add("command", &O::command, "the program and its arguments (a JSON list of strings)")
      .add("working_dir", &O::working_dir, "where the program runs (default: the scenario file's folder)")
      .add("speed_mps", &O::speed_mps, "speed cap (hard)", 0.01, 50.0)
      .add("accel_mps2", &O::accel_mps2, "acceleration cap (hard)", 0.01, 100.0)
      .add("period_s", &O::period_s, "planning period", 0.001, 10.0)
      .add("timeout_s", &O::timeout_s, "wall-clock guard per message (not a budget)", 0.01, 1e6)
      .add("max_line_bytes", &O::max_line_bytes, "longest reply line accepted [bytes]", 1024, 1e9)
      .add("stderr_log", &O::stderr_log, "file the program's stderr is appended to; ending in /: a folder of per-trial logs METHOD-SEED.stderr (empty: discarded)")
      .add("planner_options", &O::planner_options, "the planner's own options (a JSON object, sent in hello)");
  MethodLabels labels;
  labels.name = kProcessMethodName;
  labels.label = "process planner";
  MethodDescriptor d = DescribeMethod(
      std::move(labels), std::move(table), O{},
      [](const O& o) {
        ProcessPlannerOptions p;
        std::string error;
        p.name = o.method;
        p.command = Argv(o.command, &error);
        p.working_dir = o.working_dir;
        p.options_json = o.planner_options;
        p.context.period_s = o.period_s;
        p.context.speed_cap_mps = o.speed_mps;
        p.context.accel_cap_mps2 = o.accel_mps2;
        p.timeout_s = o.timeout_s;
        p.max_line_bytes = static_cast<std::size_t>(o.max_line_bytes);
        p.stderr_path = o.stderr_log;
        return std::make_unique<ProcessPlanner>(std::move(p));
      },
      [](const O& o) { return DynamicLimits{o.speed_mps, o.accel_mps2}; });
  d.check = Check;
  d.base_only = true;  // every process method is a named variant with its own command
  return d;
}

}  // namespace spot::process
