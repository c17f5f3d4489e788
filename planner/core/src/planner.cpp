#include "spot/core/planner.hpp"

namespace spot {

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kNewTrajectory: return "new_trajectory";
    case PlanStatus::kKeepTrajectory: return "keep_trajectory";
    case PlanStatus::kNoSolution: return "no_solution";
    case PlanStatus::kError: return "error";
  }
  return "unknown";
}

const char* to_string(PlannerMode m) {
  switch (m) {
    case PlannerMode::kIdle: return "idle";
    case PlannerMode::kInitial: return "initial";
    case PlannerMode::kIncremental: return "incremental";
    case PlannerMode::kBackup: return "backup";
    case PlannerMode::kHover: return "hover";
    case PlannerMode::kGoalReached: return "goal_reached";
  }
  return "unknown";
}

}  // namespace spot
