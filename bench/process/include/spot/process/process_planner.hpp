// A planner that is a separate program speaking the process protocol (docs/process-protocol.md):
// the loop treats it as any other Planner. reset() starts the program and exchanges `hello`;
// plan() sends `plan` and decodes the reply; the destructor sends `bye` and stops the program and
// everything it started. Every failure of the program (cannot start, exits, closes its output, a
// reply that is not valid, no reply within timeout_s) makes plan() return PlanStatus::kError with a
// message naming the problem, and the trial ends `error`.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "spot/core/planner.hpp"
#include "spot/process/child_process.hpp"
#include "spot/process/protocol.hpp"

namespace spot::process {

// Options of a process planner method.
struct ProcessPlannerOptions {
  // Method name (the trials.csv `method`).
  std::string name;
  // Program and arguments (argv[0] resolved as execvp does).
  std::vector<std::string> command;
  // Working directory of the program (empty: the trial's).
  std::string working_dir;
  // The method's options, a JSON object text, passed in `hello`.
  std::string options_json = "{}";
  // What the planner is told about the world (`hello.context`).
  ProcessContext context;
  // Wall-clock guard per message [s]: a program that does not answer within it ends the trial
  // `error`. Not a budget: no answer may depend on it.
  double timeout_s = 60.0;
  // Longest reply line accepted [bytes].
  std::size_t max_line_bytes = std::size_t{16} << 20;
  // Standard error log (empty: discarded; a path ending in '/': a folder holding one log per trial,
  // NAME-SEED.stderr) and how much of it is kept per trial [bytes].
  std::string stderr_path;
  std::size_t stderr_cap_bytes = std::size_t{1} << 20;
  // Every message exchanged is appended to this file, "> " + line for what spotsim sent and
  // "< " + line for what the program answered (empty: none). For debugging a planner.
  std::string transcript_path;
  // Grace for the program to exit after `bye` before its process group is killed [s].
  double exit_grace_s = 1.0;
};

class ProcessPlanner : public Planner {
 public:
  explicit ProcessPlanner(ProcessPlannerOptions options);
  ~ProcessPlanner() override;

  std::string_view name() const override { return options_.name; }
  double period_s() const override { return options_.context.period_s; }
  // The trial's context becomes `hello.context` (vehicle, sensor, bounds, caps).
  void set_context(const PlannerContext& context) override;
  void reset(std::uint64_t seed) override;
  PlanResult plan(const PlanRequest& request) override;

  // Send `bye` and stop the program (also done by the destructor).
  void Finish();
  // The program's process id while it runs (-1 otherwise), for tests.
  pid_t pid() const { return child_.pid(); }
  // The first failure, empty while none.
  const std::string& failure() const { return failure_; }
  // Bytes of the last request and reply (for overhead measurements).
  std::size_t last_request_bytes() const { return last_request_bytes_; }
  std::size_t last_reply_bytes() const { return last_reply_bytes_; }

 private:
  // Record the first failure (with how the program ended, when it did) and stop the program.
  void Fail(const std::string& what);
  // Read one reply line; false after Fail().
  bool Receive(const char* what, std::string* line);
  // Send one message line; false after Fail().
  bool Send(const std::string& line);
  // Append to the transcript (when one is asked for).
  void Record(char direction, const std::string& line);

  ProcessPlannerOptions options_;
  ChildProcess child_;
  HelloReply hello_;
  std::string failure_;
  std::ofstream transcript_;
  std::size_t last_request_bytes_ = 0;
  std::size_t last_reply_bytes_ = 0;
};

}  // namespace spot::process
