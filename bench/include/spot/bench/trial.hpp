// One closed-loop trial: its configuration and the record it produces (one row of trials.csv).
// The campaign runner calls RunTrial for every (method, obstacle count, trial) cell; RunTrial never
// throws for what a planner does (exceptions and NaN become outcome kError with a message).
#pragma once

#include <cstdint>
#include <string>

#include "spot/scenario/scenario.hpp"
#include "spot/world/world_def.hpp"

namespace spot::loop {
class MethodRegistry;
}

namespace spot::bench {

// kOutOfBounds: the vehicle left the arena's x-y box by more than its collision radius (the
// region obstacles move in is the region every method may fly).
enum class Outcome { kSuccess, kCollision, kTimeout, kError, kOutOfBounds };

enum class CollisionWith { kNone, kDynamic, kStatic, kGround };

// Names as in results/SCHEMA.md (trials.csv's outcome and collision_with columns). Inline here so
// that the loop and the CSV code share them without the CSV library linking the loop.
inline const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kSuccess: return "success";
    case Outcome::kCollision: return "collision";
    case Outcome::kTimeout: return "timeout";
    case Outcome::kError: return "error";
    case Outcome::kOutOfBounds: return "out_of_bounds";
  }
  return "error";
}

inline const char* to_string(CollisionWith c) {
  switch (c) {
    case CollisionWith::kNone: return "none";
    case CollisionWith::kDynamic: return "dynamic";
    case CollisionWith::kStatic: return "static";
    case CollisionWith::kGround: return "ground";
  }
  return "none";
}

// Why a trial failed (results/SCHEMA.md "failure_cause"; kNone on success), attributed by the loop
// from what it flew (spot/loop/failure_cause.hpp).
enum class FailureCause { kNone, kPlanner, kTracking, kPrediction, kPerception, kDeadlock, kBounds, kError };

inline const char* to_string(FailureCause c) {
  switch (c) {
    case FailureCause::kNone: return "";
    case FailureCause::kPlanner: return "planner";
    case FailureCause::kTracking: return "tracking";
    case FailureCause::kPrediction: return "prediction";
    case FailureCause::kPerception: return "perception";
    case FailureCause::kDeadlock: return "deadlock";
    case FailureCause::kBounds: return "bounds";
    case FailureCause::kError: return "error";
  }
  return "error";
}

// Every cause of a failure, in the order tables and the report list them (kNone excluded).
inline constexpr FailureCause kFailureCauses[] = {FailureCause::kPlanner,    FailureCause::kTracking,
                                                  FailureCause::kPrediction, FailureCause::kPerception,
                                                  FailureCause::kDeadlock,   FailureCause::kBounds,
                                                  FailureCause::kError};

// The cause an outcome implies without further evidence: timeout -> deadlock, out_of_bounds ->
// bounds, error -> error, collision -> planner (the loop refines a collision's cause), success -> none.
inline FailureCause CauseOfOutcome(Outcome o) {
  switch (o) {
    case Outcome::kSuccess: return FailureCause::kNone;
    case Outcome::kCollision: return FailureCause::kPlanner;
    case Outcome::kTimeout: return FailureCause::kDeadlock;
    case Outcome::kError: return FailureCause::kError;
    case Outcome::kOutOfBounds: return FailureCause::kBounds;
  }
  return FailureCause::kError;
}

struct TrialConfig {
  // The scenario (not owned; outlives the trial).
  const scenario::ScenarioSpec* scenario = nullptr;
  // Method to fly, with its options.
  scenario::MethodSpec method;
  // Obstacle count of this cell.
  int obstacles = 10;
  // Trial index within the cell.
  int trial = 0;
  // Trial seed: DeriveSeed(campaign seed, {HashString(scenario name), obstacles, trial});
  // never depends on the method, jobs or shard.
  std::uint64_t seed = 0;
  // The generated world (from scenario::GenerateWorld(spec, obstacles, seed)).
  WorldDef world;
  // Write a JSONL trace to this path when non-empty (results/SCHEMA.md, "Trace files").
  std::string trace_path;
  // Watchdog on wall time [s] (0: none); exceeding it ends the trial with kError.
  double wall_limit_s = 0.0;
  // Methods to build the planner from (not owned); null = loop::BuiltinMethods().
  const loop::MethodRegistry* methods = nullptr;
  // Sweep cell name (empty without a sweep); copied into the record.
  std::string cell;
};

// One row of trials.csv (see results/SCHEMA.md for each column).
struct TrialRecord {
  std::string scenario;
  std::string method;
  int obstacles = 0;
  int trial = 0;
  std::uint64_t seed = 0;
  Outcome outcome = Outcome::kError;
  CollisionWith collision_with = CollisionWith::kNone;
  double path_length_m = 0.0;
  double flight_time_s = 0.0;
  int replans = 0;
  int backups = 0;
  double min_clearance_m = 0.0;
  int plan_calls = 0;
  double plan_ms_median = 0.0;
  double plan_ms_max = 0.0;
  double wall_s = 0.0;
  std::string message;
  // Flown maxima measured by the loop (results/SCHEMA.md): |v| [m/s] and |a| [m/s^2] of the body.
  double max_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;
  // Sweep cell (empty without a sweep).
  std::string cell;
  // Why the trial failed (kNone on success; the evidence is in message).
  FailureCause failure_cause = FailureCause::kNone;
  // Distance of the body from the reference at every control update while a reference is flown:
  // maximum and root mean square [m].
  double max_tracking_error_m = 0.0;
  double rms_tracking_error_m = 0.0;
  // Handed-over trajectories above kHandOverTolerance x the method's caps (not a CSV column: the
  // message names the count when it is not zero).
  int limit_violations = 0;
};

// Fly one trial. Thread-safe with respect to other trials (no shared mutable state).
TrialRecord RunTrial(const TrialConfig& config);

}  // namespace spot::bench
