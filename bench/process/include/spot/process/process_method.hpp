// The process-planner method (docs/process-protocol.md): a planner in any language, run as a program
// per trial. A scenario file names one as `methods: [{name: my-planner, command: [...], caps:
// {speed_mps, accel_mps2}, options: {...}}]`, which the scenario loader turns into a variant of
// this descriptor (base kProcessMethodName) with these options:
//   method          the variant's name (sent in hello)
//   command         the program and its arguments, a JSON array of strings
//   working_dir     where it runs (the scenario file's folder; relative programs resolve there)
//   speed_mps, accel_mps2   the method's caps (hard, as for every method)
//   period_s        the planning period the loop calls it at
//   timeout_s       wall-clock guard per message (not a budget)
//   max_line_bytes  the longest reply accepted
//   stderr_log      a file its standard error is appended to (empty: discarded; capped at 1 MiB per trial)
//   planner_options the planner's own options, a JSON object, passed in `hello`
#pragma once

#include "spot/core/method_descriptor.hpp"
#include "spot/scenario/scenario.hpp"

namespace spot::process {

// The registered name of the process-planner descriptor (never a row's method name itself: a
// process method is always a named variant of it).
inline constexpr const char* kProcessMethodName = "process";

MethodDescriptor ProcessMethod();

// Turn a process-planner entry (spec->command set: a scenario file's {name, command, caps,
// options} or --planner-cmd) into a variant of ProcessMethod(): base kProcessMethodName, options
// `method`, `command` (a JSON list), `working_dir` (spec->command_dir), the caps as `speed_mps` and
// `accel_mps2`, the loop's own options (period_s, timeout_s, max_line_bytes, stderr_log) as given
// and every other option in `planner_options` (a JSON object). The registry then checks it like
// any variant. A spec without a command is left as it is.
void MakeProcessVariant(scenario::MethodSpec* spec);

}  // namespace spot::process
