// Request recording and replay (request_replay.hpp).
#include "request_replay.hpp"

#include <ctime>
#include <exception>

namespace spot::bench_micro {
namespace {

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

void RequestRecorder::on_begin(std::uint64_t planner_seed, const PlannerContext& context) {
  out_->planner_seed = planner_seed;
  out_->context = context;
}

void RequestRecorder::on_request(const PlanRequest& request) {
  recording_call_ = max_calls_ == 0 || out_->calls.size() < max_calls_;
  if (!recording_call_) {
    out_->truncated = true;
    return;
  }
  trace::RecordedCall call;
  call.request = request;
  out_->calls.push_back(std::move(call));
  call_start_ = std::chrono::steady_clock::now();
}

void RequestRecorder::on_plan(double /*t_s*/, const PlanResult& result) {
  if (!recording_call_) return;
  trace::RecordedCall& call = out_->calls.back();
  call.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - call_start_).count();
  call.status = result.status;
  call.mode_after = result.mode;
  call.work = result.work;
}

PlannerMode CallMode(PlannerMode mode_before) {
  return mode_before == PlannerMode::kIdle ? PlannerMode::kInitial : mode_before;
}

std::unique_ptr<Planner> FreshPlanner(const trace::RequestRecording& recording, const loop::MethodRegistry& methods,
                                      std::string* error) {
  scenario::MethodSpec spec;
  spec.name = recording.method;
  std::unique_ptr<Planner> planner = methods.create(spec, error);
  if (planner) planner->begin_trial(recording.planner_seed, recording.context);
  return planner;
}

std::vector<ReplayedCall> Replay(const trace::RequestRecording& recording, Planner* planner, bool keep_results) {
  std::vector<ReplayedCall> out;
  out.reserve(recording.calls.size());
  PlannerMode mode = PlannerMode::kIdle;
  for (const trace::RecordedCall& call : recording.calls) {
    ReplayedCall r;
    r.mode = CallMode(mode);
    const double t0 = ThreadCpuMs();
    try {
      r.result = planner->plan(call.request);
    } catch (const std::exception& e) {
      r.result = PlanResult{};
      r.result.status = PlanStatus::kError;
      r.result.mode = mode;
      r.result.message = std::string("planner threw: ") + e.what();
    }
    r.cpu_ms = ThreadCpuMs() - t0;
    mode = r.result.mode;
    if (!keep_results) r.result = PlanResult{};
    out.push_back(std::move(r));
  }
  return out;
}

std::string ReplayRecordingPath(const std::string& source_dir, const std::string& method) {
  return source_dir + "/bench/micro/data/replay/" + method + ".spotreq";
}

const std::vector<std::string>& ReplayMethods() {
  static const std::vector<std::string> kMethods = {"spot", "sogm", "super-5"};
  return kMethods;
}

}  // namespace spot::bench_micro
