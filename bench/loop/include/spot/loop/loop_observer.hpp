// Observers of a running closed-loop trial. The loop notifies every observer at fixed points of
// each stage (sense, plan, control, step) and once at the end; an observer never changes the
// trial. The trace writer (TraceObserver, trace_writer.hpp) and the test hooks (LoopHooks) are
// observers; a tool can add its own through RunTrialObserved (closed_loop.hpp).
#pragma once

#include <cstdint>

#include "spot/bench/trial.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/point_cloud.hpp"
#include "spot/core/tracked_obstacle.hpp"
#include "spot/sim/world.hpp"

namespace spot::loop {

class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  // Once, before the first stage: the seed and the context the planner's begin_trial was given.
  virtual void on_begin(std::uint64_t /*planner_seed*/, const PlannerContext& /*context*/) {}
  // After a sensor update at sim time t: the segmented cloud and the tracked boxes.
  virtual void on_sense(double /*t_s*/, const PointCloud& /*cloud*/, const TrackedObstacles& /*boxes*/) {}
  // A mode switch reported by the planning call at t (in the order the planner reported them).
  virtual void on_mode(double /*t_s*/, PlannerMode /*from*/, PlannerMode /*to*/) {}
  // Before every planning call: the request the planner is about to get.
  virtual void on_request(const PlanRequest& /*request*/) {}
  // After every planning call at t (also a failed one, before the trial ends with kError).
  virtual void on_plan(double /*t_s*/, const PlanResult& /*result*/) {}
  // After every control update: the vehicle state and the reference position it now tracks.
  virtual void on_control(const sim::RigidBodyState& /*state*/, const Vec3& /*ref_p*/) {}
  // After every physics step, with the world and the trajectory being tracked (may be empty).
  virtual void on_physics_step(const sim::World& /*world*/, const PiecewisePolynomial& /*active*/) {}
  // Once, when the record is complete: the final state, the last reference and the record.
  virtual void on_finish(const sim::RigidBodyState& /*state*/, const Vec3& /*ref_p*/,
                         const bench::TrialRecord& /*record*/) {}
};

}  // namespace spot::loop
