// A recorded trial's sequence of plan requests (what the loop handed the planner at each call, and
// what the trial's planner answered), in a compact binary file, for replays through a fresh
// planner (bench/micro/replay_bench.cpp, the replay test). The file holds requests only, nothing
// of any planner's internals, so a recording replays on any build whose PlanRequest it fills.
//
// File: the magic "SPOTREQ" + version byte 1, the payload's size (uint64), then the payload
// deflated by zlib. Payload (little-endian, doubles bit-exact, so a replay sees exactly the
// request the trial's planner saw): the trial (scenario, method, obstacles, trial, seeds), the
// PlannerContext, the distinct clouds and active trajectories (consecutive requests share a cloud
// until the next scan and an active trajectory until the next hand-over: each is stored once and
// referenced by index), then one record per call. Arrays of doubles are stored byte-plane by
// byte-plane (all first bytes, then all second bytes, ...), which deflates far better.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "spot/core/planner.hpp"

namespace spot::trace {

// One planning call of the recorded trial.
struct RecordedCall {
  PlanRequest request;
  // What the trial's own planner answered (for reference: a replay on another build may differ).
  PlanStatus status = PlanStatus::kNoSolution;
  PlannerMode mode_after = PlannerMode::kIdle;
  std::int64_t work = 0;
  // Wall time of the call in the trial [ms] (not deterministic).
  double wall_ms = 0.0;
};

// A recorded trial.
struct RequestRecording {
  std::string scenario;
  std::string method;
  int obstacles = 0;
  int trial = 0;
  // The trial's seed and the seed its planner's begin_trial was given.
  std::uint64_t trial_seed = 0;
  std::uint64_t planner_seed = 0;
  // The context the planner's begin_trial was given.
  PlannerContext context;
  // True when the recording stops before the trial's last call (a prefix of the trial).
  bool truncated = false;
  std::vector<RecordedCall> calls;
};

// The file's bytes.
std::string EncodeRequestRecording(const RequestRecording& recording);
// Parse file bytes; false with *error on a wrong magic, a damaged or truncated payload (never
// throws, never reads out of bounds).
bool DecodeRequestRecording(const std::string& bytes, RequestRecording* out, std::string* error);
// Write / read a file; false with *error ("PATH: ...") when it cannot be written, read or parsed.
bool WriteRequestRecording(const std::string& path, const RequestRecording& recording, std::string* error);
bool ReadRequestRecording(const std::string& path, RequestRecording* out, std::string* error);

}  // namespace spot::trace
