#include "spot/loop/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include "spot/core/dynamic_limits.hpp"
#include "spot/core/rng.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/loop/trace_writer.hpp"
#include "spot/sim/controller.hpp"
#include "spot/sim/sensors.hpp"
#include "spot/sim/tracker.hpp"

namespace spot::bench {

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kSuccess: return "success";
    case Outcome::kCollision: return "collision";
    case Outcome::kTimeout: return "timeout";
    case Outcome::kError: return "error";
    case Outcome::kOutOfBounds: return "out_of_bounds";
  }
  return "unknown";
}

const char* to_string(CollisionWith c) {
  switch (c) {
    case CollisionWith::kNone: return "none";
    case CollisionWith::kDynamic: return "dynamic";
    case CollisionWith::kStatic: return "static";
    case CollisionWith::kGround: return "ground";
  }
  return "unknown";
}

TrialRecord RunTrial(const TrialConfig& config) { return loop::RunTrialWithHooks(config, loop::LoopHooks{}); }

}  // namespace spot::bench

namespace spot::loop {

using bench::CollisionWith;
using bench::Outcome;
using bench::TrialConfig;
using bench::TrialRecord;
using Clock = std::chrono::steady_clock;

// Window of the flown-acceleration measurement [s]: the mean acceleration over 0.1 s (24 physics
// steps at 240 Hz, about five 48 Hz control updates), so that the attitude loop's vibration (the
// velocity ripples by ~1 cm/s at ~10 Hz even on a straight line, 0.2 to 0.4 m/s^2 over a 50 ms
// window) is averaged while a manoeuvre (the reference's acceleration, held for tenths of a second)
// is measured.
constexpr double kAccelWindow_s = 0.1;
// Heading rate limit when the camera's yaw follows the motion [rad/s] (EGO-Planner's and
// SUPER's trajectory servers limit the yaw rate the same way, to pi rad/s).
constexpr double kMaxYawRate_radps = 3.14159265358979323846;
constexpr double kPi = 3.14159265358979323846;

sim::WorldModel MakeWorldModel(const scenario::ScenarioSpec& spec, const WorldDef& world) {
  sim::WorldModel m;
  m.world = world;
  const scenario::VehicleSpec& v = spec.vehicle;
  m.vehicle.collision_radius_m = v.collision_radius_m;
  m.vehicle.collision_height_m = v.collision_height_m;
  m.vehicle.thrust_to_weight = v.thrust_to_weight;
  m.vehicle.drag = v.drag;
  m.vehicle.ground_effect = v.ground_effect;
  m.physics_hz = v.physics_hz;
  m.ground_contact_z_m = spec.ground_z_m;
  return m;
}

namespace {

int StepsPer(double physics_hz, double rate_hz) {
  if (!(rate_hz > 0.0)) return 1;
  return std::max(1, static_cast<int>(std::lround(physics_hz / rate_hz)));
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

CollisionWith ToCollisionWith(sim::ContactKind k) {
  switch (k) {
    case sim::ContactKind::kDynamic: return CollisionWith::kDynamic;
    case sim::ContactKind::kStatic: return CollisionWith::kStatic;
    case sim::ContactKind::kGround: return CollisionWith::kGround;
    case sim::ContactKind::kNone: break;
  }
  return CollisionWith::kNone;
}

bool StateFinite(const sim::RigidBodyState& s) {
  return s.p.allFinite() && s.v.allFinite() && s.w_body.allFinite() && std::isfinite(s.q.w()) &&
         std::isfinite(s.q.x()) && std::isfinite(s.q.y()) && std::isfinite(s.q.z());
}

// One planning call guarded against exceptions and non-finite output.
struct GuardedPlan {
  PlanResult result;
  bool failed = false;
  std::string message;
  double wall_ms = 0.0;
};

GuardedPlan CallPlanner(Planner* planner, const PlanRequest& request) {
  GuardedPlan g;
  const auto t0 = Clock::now();
  try {
    g.result = planner->plan(request);
  } catch (const std::exception& ex) {
    g.failed = true;
    g.message = std::string("planner threw: ") + ex.what();
  } catch (...) {
    g.failed = true;
    g.message = "planner threw an unknown exception";
  }
  g.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (g.failed) return g;
  if (g.result.status == PlanStatus::kError) {
    g.failed = true;
    g.message = "planner error: " + (g.result.message.empty() ? std::string("(no message)") : g.result.message);
  } else if (g.result.status == PlanStatus::kNewTrajectory) {
    if (g.result.trajectory.empty()) {
      g.failed = true;
      g.message = "planner returned an empty trajectory";
    } else if (!g.result.trajectory.all_finite()) {
      g.failed = true;
      g.message = "planner returned a non-finite trajectory";
    }
  }
  return g;
}

}  // namespace

TrialRecord RunTrialWithHooks(const TrialConfig& config, const LoopHooks& hooks) {
  const auto wall_start = Clock::now();
  TrialRecord rec;
  rec.method = config.method.name;
  rec.obstacles = config.obstacles;
  rec.trial = config.trial;
  rec.seed = config.seed;
  rec.cell = config.cell;
  rec.min_clearance_m = std::numeric_limits<double>::infinity();
  auto wall_s = [&] { return std::chrono::duration<double>(Clock::now() - wall_start).count(); };
  if (!config.scenario) {
    rec.outcome = Outcome::kError;
    rec.message = "no scenario given";
    return rec;
  }
  const scenario::ScenarioSpec& spec = *config.scenario;
  rec.scenario = spec.name;

  // --- Planner.
  const MethodRegistry builtin = config.methods ? MethodRegistry{} : BuiltinMethods();
  const MethodRegistry& registry = config.methods ? *config.methods : builtin;
  std::string error;
  std::unique_ptr<Planner> planner = registry.create(config.method, spec, &error);
  if (!planner) {
    rec.outcome = Outcome::kError;
    rec.message = error;
    rec.wall_s = wall_s();
    return rec;
  }
  // The method's declared caps: every handed-over trajectory is checked against them.
  DynamicLimits caps;
  const bool have_caps = registry.caps(config.method, &caps);
  TrajectoryPeaks worst_handover;

  // --- World, controller, sensor, tracker.
  const sim::WorldModel model = MakeWorldModel(spec, config.world);
  sim::RigidBodyState initial;
  initial.p = config.world.start;
  const double hover = model.vehicle.hover_rpm();
  initial.rpm = {hover, hover, hover, hover};
  sim::World world(model, initial);
  sim::DslPidController controller(model.vehicle);
  const double dt = world.dt_s();
  const int control_every = StepsPer(model.physics_hz, spec.vehicle.control_hz);
  const double control_dt = control_every * dt;

  const scenario::SensorSpec& ss = spec.sensor;
  sim::LidarParams lidar;
  lidar.horizontal_rays = ss.lidar_horizontal_rays;
  lidar.vertical_rays = ss.lidar_vertical_rays;
  lidar.elevation_half_deg = ss.lidar_elevation_half_deg;
  lidar.range_m = ss.range_m;
  lidar.mount_height_m = ss.mount_height_m;
  sim::DepthCameraParams camera;
  camera.fov_h_deg = ss.depth_fov_h_deg;
  camera.fov_v_deg = ss.depth_fov_v_deg;
  camera.width_px = ss.depth_width_px;
  camera.height_px = ss.depth_height_px;
  camera.range_m = ss.range_m;
  camera.mount_height_m = ss.mount_height_m;
  camera.yaw_follows_motion = ss.yaw_follows_motion;
  // Bullet's GJK ray cast costs ~3 us per ray-object test (a 7200-ray scan ~15 ms, a trial at
  // 30 obstacles then runs barely faster than real time); the closed-form backend gives the same
  // points to 1 mm (sim/tests/sensors_test.cpp) at ~100x the speed, so trials use it. Contacts
  // and the scene itself stay Bullet's.
  lidar.backend = sim::RayBackend::kAnalytic;
  camera.backend = sim::RayBackend::kAnalytic;
  const int sensor_every = StepsPer(model.physics_hz, ss.rate_hz);
  sim::TrackerParams tracker;
  tracker.range_m = spec.tracker.range_m;
  tracker.box_margin_m = spec.tracker.box_margin_m;
  tracker.position_sigma_m = spec.tracker.position_sigma_m;
  tracker.velocity_sigma_mps = spec.tracker.velocity_sigma_mps;
  tracker.dropout_probability = spec.tracker.dropout_probability;
  Rng root(config.seed);
  Rng tracker_rng = root.split(HashString("tracker"));
  planner->reset(DeriveSeed(config.seed, {HashString("planner")}));

  Aabb bounds;
  bounds.lo = Vec3(spec.arena.lo.x() - spec.planning.xy_margin_m, spec.arena.lo.y() - spec.planning.xy_margin_m,
                   spec.planning.z_min_m);
  bounds.hi = Vec3(spec.arena.hi.x() + spec.planning.xy_margin_m, spec.arena.hi.y() + spec.planning.xy_margin_m,
                   spec.planning.z_max_m);
  const bool measured_latency = spec.planning.latency_model == scenario::LatencyModel::kMeasured;
  const double latency_s = std::max(0.0, spec.planning.latency_s);
  const int plan_every = std::max(1, static_cast<int>(std::lround(planner->period_s() * model.physics_hz)));
  const long max_steps = static_cast<long>(std::ceil(spec.time_limit_s * model.physics_hz - 1e-9));

  TraceWriter trace;
  if (!config.trace_path.empty()) {
    std::string terr;
    if (trace.open(config.trace_path, &terr))
      trace.header(config, model.vehicle.collision_radius_m, model.vehicle.collision_height_m, ss.range_m);
    else
      rec.message = terr;
  }
  constexpr int kCloudEveryScans = 10;

  // --- Loop state.
  PointCloud cloud;
  TrackedObstacles boxes;
  PiecewisePolynomial active, pending;
  double pending_takeover_s = 0.0;
  bool have_pending = false;
  long next_plan_step = 0;
  PlannerMode mode = PlannerMode::kIdle;
  int initial_entries = 0;
  std::vector<double> plan_ms;
  sim::Rpm4 rpm = initial.rpm;
  Vec3 ref_p = initial.p;
  double ref_yaw = 0.0;
  Vec3 last_p = initial.p;
  int scans = 0;
  bool done = false;
  // Flown maxima: speed at every physics step; acceleration as the velocity difference over a
  // sliding window of kAccelWindow physics steps (results/SCHEMA.md, "max_accel_mps2").
  const int accel_window = std::max(1, static_cast<int>(std::lround(kAccelWindow_s * model.physics_hz)));
  const long ring = accel_window + 1;
  std::vector<Vec3> v_ring(static_cast<std::size_t>(ring), initial.v);  // the last `ring` velocities
  long v_count = 1;
  const double arena_margin = model.vehicle.collision_radius_m;

  auto finish = [&](Outcome o, CollisionWith with, std::string msg) {
    rec.outcome = o;
    rec.collision_with = with;
    if (!msg.empty()) rec.message = rec.message.empty() ? msg : msg + "; " + rec.message;
    done = true;
  };
  auto clearance_now = [&] {
    double c = std::numeric_limits<double>::infinity();
    for (const CylinderDef& cyl : model.world.cylinders)
      c = std::min(c, sim::VehicleCylinderClearance(world.vehicle().p, model.vehicle.collision_radius_m,
                                                    model.vehicle.collision_height_m, cyl, model.world.arena,
                                                    world.time_s()));
    return c;
  };
  rec.min_clearance_m = clearance_now();

  for (long k = 0; !done; ++k) {
    const double t = world.time_s();
    // 1. Sensing.
    if (k % sensor_every == 0) {
      if (ss.kind == scenario::SensorKind::kDepth)
        sim::CaptureDepth(world, camera, nullptr, &cloud);
      else
        sim::ScanLidar(world, lidar, &cloud);
      const Vec3 sensor_at = world.vehicle().p + Vec3(0, 0, ss.mount_height_m);
      boxes = sim::TrackGroundTruth(model.world, t, sensor_at, tracker, &tracker_rng);
      sim::SegmentCloud(boxes, &cloud);
      if (trace.is_open()) {
        trace.tracked(t, boxes);
        if (scans % kCloudEveryScans == 0) trace.cloud(t, cloud);
      }
      ++scans;
    }
    // 2. Planning.
    if (k >= next_plan_step && !have_pending) {
      PlanRequest req;
      req.t_now_s = t;
      const sim::RigidBodyState& vs = world.vehicle();
      req.measured.t_s = t;
      req.measured.p = vs.p;
      req.measured.v = vs.v;
      req.measured.yaw_rad = sim::RollPitchYaw(vs.q).z();
      req.latency_s = latency_s;
      if (active.empty()) {
        req.start.t_s = t + latency_s;
        req.start.p = vs.p;
        req.start.yaw_rad = req.measured.yaw_rad;
      } else {
        req.start = active.state(t + latency_s);
        req.start.t_s = t + latency_s;
        req.start.yaw_rad = ref_yaw;
      }
      req.goal = config.world.goal;
      req.cloud = cloud;
      req.obstacles = boxes;
      req.bounds = bounds;
      req.sensing_range_m = ss.range_m;
      req.active = active;
      GuardedPlan g = CallPlanner(planner.get(), req);
      ++rec.plan_calls;
      plan_ms.push_back(g.wall_ms);
      for (PlannerMode m : g.result.mode_switches) {
        if (m == PlannerMode::kInitial) ++initial_entries;
        if (m == PlannerMode::kBackup) ++rec.backups;
        if (trace.is_open()) trace.mode(t, mode, m);
        mode = m;
      }
      if (!g.result.mode_switches.empty() || g.result.mode != mode) mode = g.result.mode;
      if (trace.is_open()) trace.plan(t, g.result);
      if (g.failed) {
        finish(Outcome::kError, CollisionWith::kNone, g.message);
        break;
      }
      next_plan_step = k + plan_every;
      if (g.result.status == PlanStatus::kNewTrajectory) {
        TrajectoryPeaks peaks;
        if (have_caps && !WithinLimits(g.result.trajectory, caps, kHandOverTolerance, &peaks)) {
          ++rec.limit_violations;
          worst_handover.speed_mps = std::max(worst_handover.speed_mps, peaks.speed_mps);
          worst_handover.accel_mps2 = std::max(worst_handover.accel_mps2, peaks.accel_mps2);
        }
        pending = std::move(g.result.trajectory);
        have_pending = true;
        // The new trajectory takes over at its start time; with measured latency not before the
        // planning time has passed on the sim clock (the planner "thought" for that long).
        pending_takeover_s = std::max(pending.t_begin(), t);
        if (measured_latency) {
          pending_takeover_s = std::max(pending_takeover_s, t + 1e-3 * g.wall_ms);
          next_plan_step = std::max(next_plan_step, k + static_cast<long>(std::ceil(1e-3 * g.wall_ms / dt)));
        }
      }
    }
    if (have_pending && t + 1e-12 >= pending_takeover_s) {
      active = std::move(pending);
      pending = PiecewisePolynomial();
      have_pending = false;
    }
    // 3. Control.
    if (k % control_every == 0) {
      sim::TrackingReference ref;
      if (active.empty()) {
        ref.p = config.world.start;
      } else {
        ref.p = active.position(t);
        ref.v = active.velocity(t);
        ref.a = active.acceleration(t);
      }
      if (ss.yaw_follows_motion && ref.v.head<2>().norm() > 0.1) {
        // The heading turns toward the direction of motion at most kMaxYawRate (a step of up to
        // 180 deg whenever a replan reverses the reference saturated the motors: the yaw torque
        // took the thrust margin and the vehicle lost its position and height).
        const double want = std::atan2(ref.v.y(), ref.v.x());
        const double step = std::clamp(std::remainder(want - ref_yaw, 2.0 * kPi), -kMaxYawRate_radps * control_dt,
                                       kMaxYawRate_radps * control_dt);
        ref_yaw = std::remainder(ref_yaw + step, 2.0 * kPi);
      }
      ref.yaw_rad = ref_yaw;
      ref_p = ref.p;
      rpm = controller.compute(world.vehicle(), ref, control_dt);
      if (trace.is_open()) trace.state(world.vehicle(), ref_p);
      if (config.wall_limit_s > 0.0 && wall_s() > config.wall_limit_s) {
        finish(Outcome::kError, CollisionWith::kNone, "wall-clock watchdog fired");
        break;
      }
    }
    // 4. Physics.
    world.step(rpm);
    if (hooks.on_physics_step) hooks.on_physics_step(world, active);
    const sim::RigidBodyState& s = world.vehicle();
    if (!StateFinite(s)) {
      finish(Outcome::kError, CollisionWith::kNone, "simulation diverged (non-finite vehicle state)");
      break;
    }
    rec.path_length_m += (s.p - last_p).norm();
    last_p = s.p;
    rec.min_clearance_m = std::min(rec.min_clearance_m, clearance_now());
    // Flown maxima (a contact's impulse is not flight: that step ends the trial uncounted).
    if (world.contacts().empty()) {
      rec.max_speed_mps = std::max(rec.max_speed_mps, s.v.norm());
      v_ring[static_cast<std::size_t>(v_count % ring)] = s.v;
      ++v_count;
      if (v_count >= ring) {
        const Vec3& old = v_ring[static_cast<std::size_t>((v_count - ring) % ring)];
        rec.max_accel_mps2 = std::max(rec.max_accel_mps2, (s.v - old).norm() / (accel_window * dt));
      }
    }
    // 5. Outcomes.
    if (!world.contacts().empty()) {
      // Prefer an obstacle over the ground when both touch.
      sim::Contact first = world.contacts().front();
      for (const sim::Contact& c : world.contacts())
        if (c.kind != sim::ContactKind::kGround) {
          first = c;
          break;
        }
      std::string msg = first.kind == sim::ContactKind::kGround
                            ? std::string("hit the ground")
                            : "hit obstacle " + std::to_string(first.obstacle);
      finish(Outcome::kCollision, ToCollisionWith(first.kind), msg);
      break;
    }
    if (s.p.x() < spec.arena.lo.x() - arena_margin || s.p.x() > spec.arena.hi.x() + arena_margin ||
        s.p.y() < spec.arena.lo.y() - arena_margin || s.p.y() > spec.arena.hi.y() + arena_margin) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "left the arena at (%.2f, %.2f) (x-y box +- the vehicle radius %.2f m)",
                    s.p.x(), s.p.y(), arena_margin);
      finish(Outcome::kOutOfBounds, CollisionWith::kNone, buf);
      break;
    }
    if ((s.p - config.world.goal).norm() <= spec.goal_tolerance_m) {
      finish(Outcome::kSuccess, CollisionWith::kNone, "");
      break;
    }
    if (k + 1 >= max_steps) {
      finish(Outcome::kTimeout, CollisionWith::kNone, "time limit reached");
      break;
    }
  }
  if (!done) finish(Outcome::kError, CollisionWith::kNone, "loop ended unexpectedly");

  if (rec.limit_violations > 0) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%d handed-over trajectories above %.2fx the caps (%.2f m/s, %.2f m/s^2; peaks %.2f m/s, %.2f m/s^2)",
                  rec.limit_violations, kHandOverTolerance, caps.max_speed_mps, caps.max_accel_mps2,
                  worst_handover.speed_mps, worst_handover.accel_mps2);
    rec.message = rec.message.empty() ? std::string(buf) : rec.message + "; " + buf;
  }
  rec.flight_time_s = world.time_s();
  rec.replans = std::max(0, initial_entries - 1);
  rec.plan_ms_median = Median(plan_ms);
  rec.plan_ms_max = plan_ms.empty() ? 0.0 : *std::max_element(plan_ms.begin(), plan_ms.end());
  rec.wall_s = wall_s();
  if (trace.is_open()) {
    trace.state(world.vehicle(), ref_p);
    trace.outcome(rec);
  }
  return rec;
}

}  // namespace spot::loop
