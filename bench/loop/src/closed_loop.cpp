#include "spot/loop/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "spot/bench/median.hpp"
#include "spot/core/dynamic_limits.hpp"
#include "spot/core/rng.hpp"
#include "spot/loop/failure_cause.hpp"
#include "spot/loop/loop_observer.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/loop/trace_writer.hpp"
#include "spot/sim/controller.hpp"
#include "spot/sim/sensors.hpp"
#include "spot/sim/tracker.hpp"

namespace spot::bench {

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

// The scenario's sensor as the simulator's lidar and depth camera, and its tracker. Bullet's GJK
// ray cast costs ~3 us per ray-object test (a 7200-ray scan ~15 ms, a trial at 30 obstacles then
// runs barely faster than real time); the closed-form backend gives the same points to 1 mm
// (sim/tests/sensors_test.cpp) at ~100x the speed, so trials use it. Contacts and the scene itself
// stay Bullet's.
sim::LidarParams LidarParamsOf(const scenario::SensorSpec& s) {
  sim::LidarParams p;
  p.horizontal_rays = s.lidar_horizontal_rays;
  p.vertical_rays = s.lidar_vertical_rays;
  p.elevation_half_deg = s.lidar_elevation_half_deg;
  p.range_m = s.range_m;
  p.mount_height_m = s.mount_height_m;
  p.backend = sim::RayBackend::kAnalytic;
  return p;
}

sim::DepthCameraParams DepthCameraParamsOf(const scenario::SensorSpec& s) {
  sim::DepthCameraParams p;
  p.fov_h_deg = s.depth_fov_h_deg;
  p.fov_v_deg = s.depth_fov_v_deg;
  p.width_px = s.depth_width_px;
  p.height_px = s.depth_height_px;
  p.range_m = s.range_m;
  p.mount_height_m = s.mount_height_m;
  p.yaw_follows_motion = s.yaw_follows_motion;
  p.backend = sim::RayBackend::kAnalytic;
  return p;
}

// The tracker (with tracker.in_sensor_view it reports what the same scan returned points from).
sim::TrackerParams TrackerParamsOf(const scenario::TrackerSpec& t) {
  sim::TrackerParams p;
  p.range_m = t.range_m;
  p.box_margin_m = t.box_margin_m;
  p.position_sigma_m = t.position_sigma_m;
  p.velocity_sigma_mps = t.velocity_sigma_mps;
  p.dropout_probability = t.dropout_probability;
  p.in_view = t.in_sensor_view;
  return p;
}

// The planners' bounds: the arena's x-y box (+ xy_margin_m) and the planning z range.
Aabb PlanningBounds(const scenario::ScenarioSpec& spec) {
  const scenario::PlanningSpec& pl = spec.planning;
  Aabb b;
  b.lo = Vec3(spec.arena.lo.x() - pl.xy_margin_m, spec.arena.lo.y() - pl.xy_margin_m, pl.z_min_m);
  b.hi = Vec3(spec.arena.hi.x() + pl.xy_margin_m, spec.arena.hi.y() + pl.xy_margin_m, pl.z_max_m);
  return b;
}

// Stage "sense": the sensor at its rate, the ground-truth tracker and the segmentation.
class Sensing {
 public:
  Sensing(const scenario::SensorSpec& sensor, const scenario::TrackerSpec& tracker, std::uint64_t seed)
      : sensor_(sensor), lidar_(LidarParamsOf(sensor)), camera_(DepthCameraParamsOf(sensor)),
        tracker_(TrackerParamsOf(tracker)),
        rng_(Rng(seed).split(HashString("tracker"))) {}

  // One scan of `world` at its time, boxes of `truth`'s obstacles near the sensor, the cloud segmented.
  void update(const sim::World& world, const WorldDef& truth, PointCloud* cloud, TrackedObstacles* boxes) {
    if (sensor_.kind == scenario::SensorKind::kDepth)
      sim::CaptureDepth(world, camera_, nullptr, cloud);
    else
      sim::ScanLidar(world, lidar_, cloud);
    const Vec3 sensor_at = world.vehicle().p + Vec3(0, 0, sensor_.mount_height_m);
    *boxes = sim::TrackGroundTruth(truth, world.time_s(), sensor_at, tracker_, &rng_, cloud);
    sim::SegmentCloud(*boxes, cloud);
  }

 private:
  const scenario::SensorSpec& sensor_;
  sim::LidarParams lidar_;
  sim::DepthCameraParams camera_;
  sim::TrackerParams tracker_;
  Rng rng_;
};

// The flown maxima: speed at every physics step; acceleration as the velocity difference over a
// sliding window of kAccelWindow_s (results/SCHEMA.md, "max_accel_mps2").
class FlownPeaks {
 public:
  FlownPeaks(double physics_hz, double dt, const Vec3& v0)
      : window_(std::max(1, static_cast<int>(std::lround(kAccelWindow_s * physics_hz)))),
        ring_(window_ + 1),
        dt_(dt),
        v_(static_cast<std::size_t>(ring_), v0) {}

  void add(const Vec3& v, TrialRecord* rec) {
    rec->max_speed_mps = std::max(rec->max_speed_mps, v.norm());
    v_[static_cast<std::size_t>(count_ % ring_)] = v;
    ++count_;
    if (count_ >= ring_) {
      const Vec3& old = v_[static_cast<std::size_t>((count_ - ring_) % ring_)];
      rec->max_accel_mps2 = std::max(rec->max_accel_mps2, (v - old).norm() / (window_ * dt_));
    }
  }

 private:
  int window_;
  long ring_;
  double dt_;
  std::vector<Vec3> v_;  // the last ring_ velocities
  long count_ = 1;
};

// Notifies every observer in order.
class Observers {
 public:
  explicit Observers(std::vector<LoopObserver*> list) : list_(std::move(list)) {}
  template <typename F>
  void notify(F&& f) const {
    for (LoopObserver* o : list_) f(*o);
  }

 private:
  std::vector<LoopObserver*> list_;
};

// LoopHooks as an observer.
class HooksObserver : public LoopObserver {
 public:
  explicit HooksObserver(const LoopHooks& hooks) : hooks_(hooks) {}
  void on_physics_step(const sim::World& world, const PiecewisePolynomial& active) override {
    hooks_.on_physics_step(world, active);
  }

 private:
  const LoopHooks& hooks_;
};

// What a handed-over trajectory is, for the counters.
enum class FlightKind { kOther, kInitialPlan, kBackup };
// A trajectory that ends within this of its takeover is no flight (a braking stop from rest) [s].
constexpr double kMinFlight_s = 1e-6;
// ... or that moves the reference by less than this [m] (and starts slower than this [m/s]).
constexpr double kMinMove_m = 0.01;

// One trial's closed loop once the planner exists: per physics step k, the stages sense (at the
// sensor's rate), plan (at the planner's period, unless a trajectory is pending), hand over,
// control (at control_hz), step (physics and measurements) and judge (the outcome rules).
class ClosedLoop {
 public:
  // The model is MakeWorldModel(*config.scenario, config.world); the planner has been reset.
  ClosedLoop(const TrialConfig& config, const sim::WorldModel& model, Planner* planner, const DynamicLimits* caps,
             Clock::time_point wall_start, const Observers& observers, TrialRecord* rec)
      : config_(config),
        spec_(*config.scenario),
        planner_(planner),
        caps_(caps),
        wall_start_(wall_start),
        observers_(observers),
        rec_(*rec),
        model_(model),
        initial_(InitialState(model_, config.world)),
        world_(model_, initial_),
        controller_(model_.vehicle),
        sensing_(spec_.sensor, spec_.tracker, config.seed),
        bounds_(PlanningBounds(spec_)),
        dt_(world_.dt_s()),
        control_every_(StepsPer(model_.physics_hz, spec_.vehicle.control_hz)),
        control_dt_(control_every_ * dt_),
        sensor_every_(StepsPer(model_.physics_hz, spec_.sensor.rate_hz)),
        latency_s_(std::max(0.0, spec_.planning.latency_s)),
        measured_latency_(spec_.planning.latency_model == scenario::LatencyModel::kMeasured),
        plan_every_(std::max(1, static_cast<int>(std::lround(planner->period_s() * model_.physics_hz)))),
        max_steps_(static_cast<long>(std::ceil(spec_.time_limit_s * model_.physics_hz - 1e-9))),
        arena_margin_(model_.vehicle.collision_radius_m),
        rpm_(initial_.rpm),
        ref_p_(initial_.p),
        last_p_(initial_.p),
        peaks_(model_.physics_hz, dt_, initial_.v) {}

  // Run to an outcome and complete the record.
  void run() {
    rec_.min_clearance_m = clearance_now();
    for (long k = 0; !done_; ++k) tick(k);
    summarize();
  }

 private:
  static sim::RigidBodyState InitialState(const sim::WorldModel& model, const WorldDef& world) {
    sim::RigidBodyState s;
    s.p = world.start;
    const double hover = model.vehicle.hover_rpm();
    s.rpm = {hover, hover, hover, hover};
    return s;
  }

  double wall_s() const { return std::chrono::duration<double>(Clock::now() - wall_start_).count(); }

  void finish(Outcome o, CollisionWith with, const std::string& msg) {
    rec_.outcome = o;
    rec_.collision_with = with;
    if (rec_.failure_cause == bench::FailureCause::kNone) rec_.failure_cause = bench::CauseOfOutcome(o);
    if (!msg.empty()) rec_.message = rec_.message.empty() ? msg : msg + "; " + rec_.message;
    done_ = true;
  }

  // The body's clearance now (at its attitude, as the contact test sees it), exact where it could
  // lower the flight's minimum so far (below_m); elsewhere a lower bound at least below_m.
  double clearance_now(double below_m = std::numeric_limits<double>::infinity()) const {
    double c = std::numeric_limits<double>::infinity();
    for (const CylinderDef& cyl : model_.world.cylinders)
      c = std::min(c, sim::VehicleCylinderClearance(world_.vehicle(), model_.vehicle.collision_radius_m,
                                                    model_.vehicle.collision_height_m, cyl, model_.world.arena,
                                                    world_.time_s(), std::min(c, below_m)));
    return c;
  }

  // One physics step of the loop; every stage that ends the trial (finish) ends the step too.
  void tick(long k) {
    const double t = world_.time_s();
    if (k % sensor_every_ == 0) sense(t);
    if (k >= next_plan_step_ && !have_pending_) {
      plan(k, t);
      if (done_) return;
    }
    hand_over(t);
    if (k % control_every_ == 0) {
      control(t);
      if (done_) return;
    }
    step();
    if (done_) return;
    judge(k);
  }

  // Stage "sense".
  void sense(double t) {
    sensing_.update(world_, model_.world, &cloud_, &boxes_);
    observers_.notify([&](LoopObserver& o) { o.on_sense(t, cloud_, boxes_); });
  }

  // What the planner is told at t: its measured state, the start (the active trajectory at
  // t + latency), the goal, the segmented cloud, the boxes, the bounds and the sensing range.
  PlanRequest make_request(double t) const {
    PlanRequest req;
    req.t_now_s = t;
    const sim::RigidBodyState& vs = world_.vehicle();
    req.measured.t_s = t;
    req.measured.p = vs.p;
    req.measured.v = vs.v;
    req.measured.yaw_rad = sim::RollPitchYaw(vs.q).z();
    req.latency_s = latency_s_;
    if (active_.empty()) {
      req.start.t_s = t + latency_s_;
      req.start.p = vs.p;
      req.start.yaw_rad = req.measured.yaw_rad;
    } else {
      req.start = active_.state(t + latency_s_);
      req.start.t_s = t + latency_s_;
      req.start.yaw_rad = ref_yaw_;
    }
    req.goal = config_.world.goal;
    req.cloud = cloud_;
    req.obstacles = boxes_;
    req.bounds = bounds_;
    req.sensing_range_m = spec_.sensor.range_m;
    req.active = active_;
    return req;
  }

  // Stage "plan": one guarded planning call; a new trajectory is checked against the caps and
  // becomes pending.
  void plan(long k, double t) {
    PlanRequest req = make_request(t);
    observers_.notify([&](LoopObserver& o) { o.on_request(req); });
    GuardedPlan g = CallPlanner(planner_, req);
    ++rec_.plan_calls;
    // The last plan's inputs, for the failure cause (the request's copies, moved: no second copy).
    plan_t_s_ = t;
    plan_boxes_ = std::move(req.obstacles);
    plan_cloud_ = std::move(req.cloud);
    have_plan_inputs_ = true;
    plan_ms_.push_back(g.wall_ms);
    const PlannerMode mode_before = mode_;
    for (PlannerMode m : g.result.mode_switches) {
      observers_.notify([&](LoopObserver& o) { o.on_mode(t, mode_, m); });
      mode_ = m;
    }
    // A planner that ends in another mode than its listed switches say (or lists none) still
    // changed mode: the record keeps every entry (results/SCHEMA.md, `mode` lines).
    if (g.result.mode != mode_) {
      observers_.notify([&](LoopObserver& o) { o.on_mode(t, mode_, g.result.mode); });
      mode_ = g.result.mode;
    }
    const FlightKind kind = KindOf(g.result, mode_before);
    observers_.notify([&](LoopObserver& o) { o.on_plan(t, g.result); });
    if (g.failed) {
      finish(Outcome::kError, CollisionWith::kNone, g.message);
      return;
    }
    next_plan_step_ = k + plan_every_;
    if (g.result.status == PlanStatus::kNewTrajectory) {
      accept(k, t, std::move(g.result.trajectory), g.wall_ms);
      pending_kind_ = kind;
    } else if (g.result.mode == PlannerMode::kBackup) {
      // Entering Backup while keeping the trajectory (SUPER: past the branch point the committed
      // trajectory's tail is the backup): a backup flight when that tail still moves the vehicle.
      if (!in_backup_flight_ && !active_.empty() && t < active_.t_end() - kMinFlight_s &&
          (active_.position(active_.t_end()) - active_.position(t)).norm() > kMinMove_m)
        start_backup_flight();
    } else {
      in_backup_flight_ = false;
    }
  }

  // What a handed-over trajectory is, from the call that produced it (results/SCHEMA.md "replans",
  // "backups"): a backup when the call ended in Backup mode; an Initial plan when it ended flying
  // toward the goal (Initial or Incremental) after entering Initial or coming from a mode that
  // awaited a path (Idle, Initial, Hover, Backup); anything else (braking, an Incremental rebuild).
  static FlightKind KindOf(const PlanResult& r, PlannerMode before) {
    if (r.status != PlanStatus::kNewTrajectory) return FlightKind::kOther;
    if (r.mode == PlannerMode::kBackup) return FlightKind::kBackup;
    if (r.mode != PlannerMode::kIncremental && r.mode != PlannerMode::kInitial) return FlightKind::kOther;
    const bool entered_initial =
        std::find(r.mode_switches.begin(), r.mode_switches.end(), PlannerMode::kInitial) != r.mode_switches.end();
    const bool awaited = before == PlannerMode::kIdle || before == PlannerMode::kInitial ||
                         before == PlannerMode::kHover || before == PlannerMode::kBackup;
    return entered_initial || awaited ? FlightKind::kInitialPlan : FlightKind::kOther;
  }

  void start_backup_flight() {
    ++rec_.backups;
    in_backup_flight_ = true;
  }

  // Counters at the moment a trajectory takes over: a backup flight begins when a backup
  // trajectory that still moves is flown outside a backup flight (Backup -> Backup replans
  // continue the same flight); an Initial plan flown counts (the first is the plan, not a replan).
  void count_flight(double t) {
    const bool moves = active_.t_end() > t + kMinFlight_s &&
                       ((active_.position(active_.t_end()) - active_.position(t)).norm() > kMinMove_m ||
                        active_.velocity(t).norm() > kMinMove_m);
    if (pending_kind_ == FlightKind::kBackup) {
      if (moves && !in_backup_flight_) start_backup_flight();
      return;
    }
    in_backup_flight_ = false;
    if (pending_kind_ == FlightKind::kInitialPlan) ++initial_plans_flown_;
  }

  void accept(long k, double t, PiecewisePolynomial trajectory, double plan_wall_ms) {
    TrajectoryPeaks peaks;
    if (caps_ && !WithinLimits(trajectory, *caps_, kHandOverTolerance, &peaks)) {
      ++rec_.limit_violations;
      worst_handover_.speed_mps = std::max(worst_handover_.speed_mps, peaks.speed_mps);
      worst_handover_.accel_mps2 = std::max(worst_handover_.accel_mps2, peaks.accel_mps2);
    }
    pending_ = std::move(trajectory);
    have_pending_ = true;
    // The new trajectory takes over at its start time; with measured latency not before the
    // planning time has passed on the sim clock (the planner "thought" for that long).
    pending_takeover_s_ = std::max(pending_.t_begin(), t);
    if (measured_latency_) {
      pending_takeover_s_ = std::max(pending_takeover_s_, t + 1e-3 * plan_wall_ms);
      next_plan_step_ = std::max(next_plan_step_, k + static_cast<long>(std::ceil(1e-3 * plan_wall_ms / dt_)));
    }
  }

  // Stage "hand over": the pending trajectory replaces the active one at its takeover time.
  void hand_over(double t) {
    if (have_pending_ && t + 1e-12 >= pending_takeover_s_) {
      active_ = std::move(pending_);
      pending_ = PiecewisePolynomial();
      have_pending_ = false;
      count_flight(t);
    }
  }

  // Stage "control": the reference from the active trajectory (hover at the start without one),
  // the heading, the controller's motor speeds; and the wall-clock watchdog.
  void control(double t) {
    sim::TrackingReference ref;
    if (active_.empty()) {
      ref.p = config_.world.start;
    } else {
      ref.p = active_.position(t);
      ref.v = active_.velocity(t);
      ref.a = active_.acceleration(t);
    }
    if (spec_.sensor.yaw_follows_motion && ref.v.head<2>().norm() > 0.1) {
      // The heading turns toward the direction of motion at most kMaxYawRate (a step of up to
      // 180 deg whenever a replan reverses the reference saturated the motors: the yaw torque
      // took the thrust margin and the vehicle lost its position and height).
      const double want = std::atan2(ref.v.y(), ref.v.x());
      const double step = std::clamp(std::remainder(want - ref_yaw_, 2.0 * kPi), -kMaxYawRate_radps * control_dt_,
                                     kMaxYawRate_radps * control_dt_);
      ref_yaw_ = std::remainder(ref_yaw_ + step, 2.0 * kPi);
    }
    ref.yaw_rad = ref_yaw_;
    ref_p_ = ref.p;
    if (!active_.empty()) {
      const double err = (world_.vehicle().p - ref.p).norm();
      rec_.max_tracking_error_m = std::max(rec_.max_tracking_error_m, err);
      tracking_sq_sum_ += err * err;
      ++tracking_samples_;
    }
    rpm_ = controller_.compute(world_.vehicle(), ref, control_dt_);
    observers_.notify([&](LoopObserver& o) { o.on_control(world_.vehicle(), ref_p_); });
    if (config_.wall_limit_s > 0.0 && wall_s() > config_.wall_limit_s)
      finish(Outcome::kError, CollisionWith::kNone, "wall-clock watchdog fired");
  }

  // Stage "step": physics, then the measurements (path length, clearance, flown maxima).
  void step() {
    world_.step(rpm_);
    observers_.notify([&](LoopObserver& o) { o.on_physics_step(world_, active_); });
    const sim::RigidBodyState& s = world_.vehicle();
    if (!StateFinite(s)) {
      finish(Outcome::kError, CollisionWith::kNone, "simulation diverged (non-finite vehicle state)");
      return;
    }
    rec_.path_length_m += (s.p - last_p_).norm();
    last_p_ = s.p;
    rec_.min_clearance_m = std::min(rec_.min_clearance_m, clearance_now(rec_.min_clearance_m));
    // A contact's impulse is not flight: that step ends the trial uncounted.
    if (world_.contacts().empty()) peaks_.add(s.v, &rec_);
  }

  // The cause of a collision from the reference flown now and the last plan's inputs.
  Attribution attribute(const sim::Contact& c) const {
    CollisionEvidence e;
    e.ground = c.kind == sim::ContactKind::kGround;
    e.obstacle = e.ground ? -1 : c.obstacle;
    e.t_s = world_.time_s();
    e.have_reference = !active_.empty();
    if (e.have_reference) e.reference_p = active_.position(e.t_s);
    e.world = &model_.world;
    e.vehicle_radius_m = model_.vehicle.collision_radius_m;
    e.vehicle_height_m = model_.vehicle.collision_height_m;
    e.ground_z_m = model_.ground_contact_z_m;
    if (have_plan_inputs_) {
      e.t_plan_s = plan_t_s_;
      e.t_scan_s = plan_cloud_.stamp_s;
      e.boxes = &plan_boxes_;
      e.cloud = &plan_cloud_;
    }
    return AttributeCollision(e);
  }

  // Stage "judge": collision, out of bounds, success, timeout (in this order).
  void judge(long k) {
    const sim::RigidBodyState& s = world_.vehicle();
    if (!world_.contacts().empty()) {
      // Prefer an obstacle over the ground when both touch.
      sim::Contact first = world_.contacts().front();
      for (const sim::Contact& c : world_.contacts())
        if (c.kind != sim::ContactKind::kGround) {
          first = c;
          break;
        }
      std::string msg = first.kind == sim::ContactKind::kGround ? std::string("hit the ground")
                                                                : "hit obstacle " + std::to_string(first.obstacle);
      const Attribution cause = attribute(first);
      rec_.failure_cause = cause.cause;
      finish(Outcome::kCollision, ToCollisionWith(first.kind), msg + "; " + cause.evidence);
      return;
    }
    if (s.p.x() < spec_.arena.lo.x() - arena_margin_ || s.p.x() > spec_.arena.hi.x() + arena_margin_ ||
        s.p.y() < spec_.arena.lo.y() - arena_margin_ || s.p.y() > spec_.arena.hi.y() + arena_margin_) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "left the arena at (%.2f, %.2f) (x-y box +- the vehicle radius %.2f m)",
                    s.p.x(), s.p.y(), arena_margin_);
      finish(Outcome::kOutOfBounds, CollisionWith::kNone, buf);
      return;
    }
    if ((s.p - config_.world.goal).norm() <= spec_.goal_tolerance_m) {
      finish(Outcome::kSuccess, CollisionWith::kNone, "");
      return;
    }
    if (k + 1 >= max_steps_) finish(Outcome::kTimeout, CollisionWith::kNone, "time limit reached");
  }

  // The record's totals, then the observers' on_finish.
  void summarize() {
    if (rec_.limit_violations > 0) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "%d handed-over trajectories above %.2fx the caps (%.2f m/s, %.2f m/s^2; peaks %.2f m/s, %.2f m/s^2)",
                    rec_.limit_violations, kHandOverTolerance, caps_->max_speed_mps, caps_->max_accel_mps2,
                    worst_handover_.speed_mps, worst_handover_.accel_mps2);
      rec_.message = rec_.message.empty() ? std::string(buf) : rec_.message + "; " + buf;
    }
    rec_.flight_time_s = world_.time_s();
    rec_.replans = std::max(0, initial_plans_flown_ - 1);
    rec_.rms_tracking_error_m = tracking_samples_ > 0 ? std::sqrt(tracking_sq_sum_ / tracking_samples_) : 0.0;
    rec_.plan_ms_median = bench::Median(plan_ms_);
    rec_.plan_ms_max = plan_ms_.empty() ? 0.0 : *std::max_element(plan_ms_.begin(), plan_ms_.end());
    rec_.wall_s = wall_s();
    observers_.notify([&](LoopObserver& o) { o.on_finish(world_.vehicle(), ref_p_, rec_); });
  }

  // Fixed for the trial.
  const TrialConfig& config_;
  const scenario::ScenarioSpec& spec_;
  Planner* planner_;
  const DynamicLimits* caps_;  // null: the method declares none
  Clock::time_point wall_start_;
  const Observers& observers_;
  TrialRecord& rec_;
  const sim::WorldModel& model_;
  const sim::RigidBodyState initial_;
  sim::World world_;
  sim::DslPidController controller_;
  Sensing sensing_;
  const Aabb bounds_;
  const double dt_;
  const int control_every_;
  const double control_dt_;
  const int sensor_every_;
  const double latency_s_;
  const bool measured_latency_;
  const int plan_every_;
  const long max_steps_;
  const double arena_margin_;
  // Loop state.
  PointCloud cloud_;
  TrackedObstacles boxes_;
  PiecewisePolynomial active_, pending_;
  double pending_takeover_s_ = 0.0;
  bool have_pending_ = false;
  long next_plan_step_ = 0;
  PlannerMode mode_ = PlannerMode::kIdle;
  FlightKind pending_kind_ = FlightKind::kOther;
  bool in_backup_flight_ = false;
  int initial_plans_flown_ = 0;
  double tracking_sq_sum_ = 0.0;
  long tracking_samples_ = 0;
  double plan_t_s_ = 0.0;
  TrackedObstacles plan_boxes_;
  PointCloud plan_cloud_;
  bool have_plan_inputs_ = false;
  std::vector<double> plan_ms_;
  TrajectoryPeaks worst_handover_;
  sim::Rpm4 rpm_;
  Vec3 ref_p_;
  double ref_yaw_ = 0.0;
  Vec3 last_p_;
  FlownPeaks peaks_;
  bool done_ = false;
};

TrialRecord FirstRecord(const TrialConfig& config) {
  TrialRecord rec;
  rec.method = config.method.name;
  rec.obstacles = config.obstacles;
  rec.trial = config.trial;
  rec.seed = config.seed;
  rec.cell = config.cell;
  rec.min_clearance_m = std::numeric_limits<double>::infinity();
  if (config.scenario) rec.scenario = config.scenario->name;
  return rec;
}

}  // namespace

TrialRecord RunTrialObserved(const TrialConfig& config, const std::vector<LoopObserver*>& observers) {
  const auto wall_start = Clock::now();
  TrialRecord rec = FirstRecord(config);
  auto wall_s = [&] { return std::chrono::duration<double>(Clock::now() - wall_start).count(); };
  if (!config.scenario) {
    rec.outcome = Outcome::kError;
    rec.message = "no scenario given";
    return rec;
  }
  const MethodRegistry builtin = config.methods ? MethodRegistry{} : BuiltinMethods();
  const MethodRegistry& registry = config.methods ? *config.methods : builtin;
  std::string error;
  std::unique_ptr<Planner> planner = registry.create(config.method, &error);
  if (!planner) {
    rec.outcome = Outcome::kError;
    rec.message = error;
    rec.wall_s = wall_s();
    return rec;
  }
  // The method's declared caps: every handed-over trajectory is checked against them.
  DynamicLimits caps;
  const bool have_caps = registry.caps(config.method, &caps);

  const std::uint64_t planner_seed = DeriveSeed(config.seed, {HashString("planner")});
  const PlannerContext context =
      PlannerContextOf(*config.scenario, PlanningBounds(*config.scenario), have_caps ? &caps : nullptr);
  planner->begin_trial(planner_seed, context);

  const sim::WorldModel model = MakeWorldModel(*config.scenario, config.world);
  TraceObserver trace;
  std::vector<LoopObserver*> list;
  if (!config.trace_path.empty()) {
    std::string trace_error;
    if (trace.open(config, model, &trace_error))
      list.push_back(&trace);
    else
      rec.message = trace_error;
  }
  list.insert(list.end(), observers.begin(), observers.end());
  const Observers notify(std::move(list));
  notify.notify([&](LoopObserver& o) { o.on_begin(planner_seed, context); });
  ClosedLoop(config, model, planner.get(), have_caps ? &caps : nullptr, wall_start, notify, &rec).run();
  return rec;
}

TrialRecord RunTrialWithHooks(const TrialConfig& config, const LoopHooks& hooks) {
  if (!hooks.on_physics_step) return RunTrialObserved(config, {});
  HooksObserver on_step(hooks);
  return RunTrialObserved(config, {&on_step});
}

}  // namespace spot::loop
