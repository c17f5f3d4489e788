// Recording a trial's plan requests from the loop, and replaying them through a fresh planner
// (bench/micro/replay_bench.cpp, tests/replay_test.cpp, spot_record_requests).
//
// The replay is open loop: every request is the recorded one (the old flight's measured state,
// start, cloud, boxes and active trajectory), whatever the fresh planner answered before. A
// planner that answers as the recorded one did sees exactly the trial's inputs; one that answers
// differently is measured on the old flight's states, not on the flight its answers would give.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "spot/core/planner.hpp"
#include "spot/loop/loop_observer.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/trace/request_recording.hpp"

namespace spot::bench_micro {

// A loop observer that records the trial's requests (the first max_calls; 0: all) and what the
// trial's planner answered.
class RequestRecorder : public loop::LoopObserver {
 public:
  explicit RequestRecorder(trace::RequestRecording* out, std::size_t max_calls = 0) : out_(out), max_calls_(max_calls) {}
  void on_begin(std::uint64_t planner_seed, const PlannerContext& context) override;
  void on_request(const PlanRequest& request) override;
  void on_plan(double t_s, const PlanResult& result) override;

 private:
  trace::RequestRecording* out_;
  std::size_t max_calls_;
  bool recording_call_ = false;
  std::chrono::steady_clock::time_point call_start_;
};

// The mode a call ran in: the planner's mode when it was called (the previous call's mode after;
// idle before the first call counts as initial).
PlannerMode CallMode(PlannerMode mode_before);

// One replayed call.
struct ReplayedCall {
  PlannerMode mode = PlannerMode::kInitial;  // CallMode of the mode before the call
  double cpu_ms = 0.0;                       // thread CPU time of plan()
  PlanResult result;
};

// A planner of the recording's method (its defaults) after begin_trial with the recorded seed and
// context; null with *error when the method is unknown or cannot be built.
std::unique_ptr<Planner> FreshPlanner(const trace::RequestRecording& recording, const loop::MethodRegistry& methods,
                                      std::string* error);

// Every recorded request through `planner`, in order. With keep_results false the results are
// dropped (only mode and time kept). A call that throws is recorded as a kError result.
std::vector<ReplayedCall> Replay(const trace::RequestRecording& recording, Planner* planner, bool keep_results);

// The checked-in recordings: bench/micro/data/replay/<method>.spotreq under source_dir, each a real
// 30-obstacle trial of scenarios/paper.yaml, made by
//   spot_record_requests scenarios/paper.yaml spot    .../spot.spotreq              (trial 0, first 59 of 118 calls: 2 MB)
//   spot_record_requests scenarios/paper.yaml sogm    .../sogm.spotreq              (trial 0, all 34 calls)
//   spot_record_requests scenarios/paper.yaml super-5 .../super-5.spotreq --trial 1 (all 100 calls; trial 0
//                                                                                    collides after 3.5 s)
std::string ReplayRecordingPath(const std::string& source_dir, const std::string& method);
// The methods with a checked-in recording (spot, sogm, super-5).
const std::vector<std::string>& ReplayMethods();

}  // namespace spot::bench_micro
