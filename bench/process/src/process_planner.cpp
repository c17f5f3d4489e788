#include "spot/process/process_planner.hpp"

#include <filesystem>
#include <utility>

#include "spot/core/method_descriptor.hpp"

namespace spot::process {

ProcessPlanner::ProcessPlanner(ProcessPlannerOptions options) : options_(std::move(options)) {}

ProcessPlanner::~ProcessPlanner() { Finish(); }

void ProcessPlanner::set_context(const PlannerContext& c) {
  ProcessContext& p = options_.context;
  p.vehicle_radius_m = c.vehicle_radius_m;
  p.vehicle_height_m = c.vehicle_height_m;
  p.sensor_kind = c.sensor == PlannerContext::Sensor::kLidar ? "lidar" : "depth_camera";
  p.sensing_range_m = c.sensing_range_m;
  p.sensor_mount_height_m = c.sensor_mount_height_m;
  p.bounds = c.bounds;
  if (c.has_caps) {
    p.speed_cap_mps = c.max_speed_mps;
    p.accel_cap_mps2 = c.max_accel_mps2;
  }
}

void ProcessPlanner::Finish() {
  if (child_.running()) {
    std::string ignored;
    const std::string bye = EncodeBye();
    Record('>', bye);
    child_.WriteLine(bye, 1.0, &ignored);
    child_.Stop(options_.exit_grace_s);
  }
}

void ProcessPlanner::Record(char direction, const std::string& line) {
  if (options_.transcript_path.empty()) return;
  if (!transcript_.is_open()) transcript_.open(options_.transcript_path, std::ios::app);
  transcript_ << direction << ' ' << line << '\n';
  transcript_.flush();
}

bool ProcessPlanner::Send(const std::string& line) {
  last_request_bytes_ = line.size() + 1;
  Record('>', line);
  std::string error;
  if (child_.WriteLine(line, options_.timeout_s, &error)) return true;
  Fail(error);
  return false;
}

void ProcessPlanner::Fail(const std::string& what) {
  if (failure_.empty()) {
    failure_ = "process planner '" + options_.name + "': " + what;
    child_.Stop(0.2);
    const std::string how = child_.exit_description();
    if (!how.empty()) failure_ += " (the program " + how + ")";
    if (child_.stderr_dropped_bytes() > 0) {
      failure_ += "; " + std::to_string(child_.stderr_dropped_bytes()) + " bytes of its stderr were dropped";
    }
  }
  child_.Stop(0.0);
}

bool ProcessPlanner::Receive(const char* what, std::string* line) {
  const ReadStatus s = child_.ReadLine(options_.timeout_s, options_.max_line_bytes, line);
  switch (s) {
    case ReadStatus::kLine:
      last_reply_bytes_ = line->size() + 1;
      Record('<', *line);
      return true;
    case ReadStatus::kTimeout:
      Fail(std::string("no ") + what + " reply within " + OptionText(OptionScalar(options_.timeout_s)) + " s (timeout_s)");
      return false;
    case ReadStatus::kClosed:
      Fail(std::string("the program closed its output before its ") + what + " reply");
      return false;
    case ReadStatus::kTooLong:
      Fail(std::string("its ") + what + " reply is longer than " + std::to_string(options_.max_line_bytes) +
           " bytes (max_line_bytes)");
      return false;
  }
  return false;
}

void ProcessPlanner::reset(std::uint64_t seed) {
  Finish();
  failure_.clear();
  hello_ = HelloReply{};
  ChildOptions child;
  child.argv = options_.command;
  child.working_dir = options_.working_dir;
  child.stderr_path = options_.stderr_path;
  if (!child.stderr_path.empty() && child.stderr_path.back() == '/') {
    // A folder: one log per trial, named by the method and the trial seed (unique per trial).
    std::error_code ec;
    std::filesystem::create_directories(child.stderr_path, ec);
    child.stderr_path += options_.name + "-" + std::to_string(seed) + ".stderr";
  }
  child.stderr_cap_bytes = options_.stderr_cap_bytes;
  std::string error;
  if (!child_.Start(child, &error)) {
    Fail(error);
    return;
  }
  if (!Send(EncodeHello(options_.name, seed, options_.options_json, options_.context))) return;
  std::string line;
  if (!Receive("hello", &line)) return;
  if (!DecodeHelloReply(line, &hello_, &error)) Fail(error);
}

PlanResult ProcessPlanner::plan(const PlanRequest& request) {
  PlanResult result;
  result.status = PlanStatus::kError;
  if (!failure_.empty()) {
    result.message = failure_;
    return result;
  }
  if (!Send(EncodePlan(request, hello_.wants_cloud))) {
    result.message = failure_;
    return result;
  }
  std::string error;
  std::string line;
  if (!Receive("plan", &line)) {
    result.message = failure_;
    return result;
  }
  if (!DecodePlanReply(line, request, &result, &error)) {
    Fail("invalid plan reply: " + error);
    result = PlanResult{};
    result.status = PlanStatus::kError;
    result.message = failure_;
  }
  return result;
}

}  // namespace spot::process
