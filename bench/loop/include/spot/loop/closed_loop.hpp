// The closed loop of one trial (bench::RunTrial, declared in spot/bench/trial.hpp):
//   sensor at its rate -> ground-truth tracker + segmentation -> PlanRequest at the planner's
//   period (start = active trajectory at t + latency) -> trajectory to the controller (a new one
//   takes over at its start time) -> controller at 48 Hz -> physics at 240 Hz.
// Outcomes: success (within goal_tolerance_m of the goal before time_limit_s, no collision),
// collision (contact of the collision cylinder, or z < ground_z_m), timeout, error (planner threw,
// returned kError or a non-finite trajectory, the simulation diverged, or the wall-clock
// watchdog fired), out_of_bounds (left the arena's x-y box by more than the collision radius).
// Every failure gets its cause (failure_cause.hpp) and every trial its tracking errors; the
// counters count flights (results/SCHEMA.md "Counters"). The rules, the same for every method: planners get the arena as bounds; each handed-over
// trajectory is checked against kHandOverTolerance x the method's declared caps (count in
// TrialRecord::limit_violations and the message); the flown maxima are measured (max_speed_mps:
// |v| at every physics step; max_accel_mps2: |v(t) - v(t - 0.1 s)| / 0.1 s). Everything but the wall-clock fields is deterministic for a seed with the
// `fixed` latency model.
#pragma once

#include <functional>
#include <vector>

#include "spot/bench/trial.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/loop/loop_observer.hpp"
#include "spot/sim/world.hpp"

namespace spot::loop {

// Optional observers of a running trial (tests, tools); all may be empty.
struct LoopHooks {
  // After every physics step, with the world and the trajectory being tracked (may be empty).
  std::function<void(const sim::World& world, const PiecewisePolynomial& active)> on_physics_step;
};

// The simulator's model for a scenario and a generated world (vehicle, rates, ground rule).
sim::WorldModel MakeWorldModel(const scenario::ScenarioSpec& spec, const WorldDef& world);

// RunTrial with observers.
bench::TrialRecord RunTrialWithHooks(const bench::TrialConfig& config, const LoopHooks& hooks);

// RunTrial with extra observers (not owned; notified after the trace, in order).
bench::TrialRecord RunTrialObserved(const bench::TrialConfig& config, const std::vector<LoopObserver*>& observers);

}  // namespace spot::loop
