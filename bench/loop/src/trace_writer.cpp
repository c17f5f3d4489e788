#include "spot/loop/trace_writer.hpp"

#include "spot/loop/json_writer.hpp"

namespace spot::loop {

namespace {

void WriteTrajectory(JsonWriter& j, const PiecewisePolynomial& traj) {
  j.key("trajectory").begin_object();
  j.key("breaks").begin_array();
  for (double b : traj.breaks()) j.value(b);
  j.end_array();
  j.key("coeffs").begin_array();
  for (const auto& c : traj.coeffs()) {
    j.begin_array();  // 3 x (deg + 1), row-major
    for (int r = 0; r < 3; ++r) {
      j.begin_array();
      for (int k = 0; k < c.cols(); ++k) j.value(c(r, k));
      j.end_array();
    }
    j.end_array();
  }
  j.end_array();
  j.end_object();
}

}  // namespace

bool TraceWriter::open(const std::string& path, std::string* error) {
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_) {
    if (error) *error = "cannot open trace file " + path;
    return false;
  }
  return true;
}

void TraceWriter::flush_line() {
  if (!out_.is_open()) return;
  line_ += '\n';
  out_ << line_;
  line_.clear();
}

void TraceWriter::header(const bench::TrialConfig& config, double vehicle_radius_m, double vehicle_height_m,
                         double sensing_range_m) {
  JsonWriter j;
  const WorldDef& w = config.world;
  j.begin_object().field("type", "header");
  j.field("scenario", config.scenario ? config.scenario->name : std::string());
  j.field("method", config.method.name).field("obstacles", config.obstacles).field("trial", config.trial);
  j.field("seed", config.seed);
  j.key("arena").begin_object().field("lo", w.arena.lo).field("hi", w.arena.hi).end_object();
  j.field("start", w.start).field("goal", w.goal);
  j.field("vehicle_radius_m", vehicle_radius_m).field("vehicle_height_m", vehicle_height_m);
  j.field("sensing_range_m", sensing_range_m);
  j.key("cylinders").begin_array();
  for (const CylinderDef& c : w.cylinders) {
    j.begin_object();
    j.key("center_xy").begin_array().value(c.center_xy.x()).value(c.center_xy.y()).end_array();
    j.field("radius_m", c.radius_m).field("height_m", c.height_m);
    j.key("velocity_xy").begin_array().value(c.velocity_xy.x()).value(c.velocity_xy.y()).end_array();
    j.end_object();
  }
  j.end_array().end_object();
  line_ = j.str();
  flush_line();
}

void TraceWriter::state(const sim::RigidBodyState& s, const Vec3& ref) {
  JsonWriter j;
  j.begin_object().field("type", "state").field("t", s.t_s).field("p", s.p).field("v", s.v);
  j.key("q").begin_array().value(s.q.w()).value(s.q.x()).value(s.q.y()).value(s.q.z()).end_array();
  j.key("rpm").begin_array();
  for (double r : s.rpm) j.value(r);
  j.end_array().field("ref", ref).end_object();
  line_ = j.str();
  flush_line();
}

void TraceWriter::tracked(double t_s, const TrackedObstacles& boxes) {
  JsonWriter j;
  j.begin_object().field("type", "tracked").field("t", t_s).key("boxes").begin_array();
  for (const TrackedObstacle& b : boxes)
    j.begin_object().field("id", b.id).field("c", b.center).field("s", b.size).field("v", b.velocity).end_object();
  j.end_array().end_object();
  line_ = j.str();
  flush_line();
}

void TraceWriter::cloud(double t_s, const PointCloud& cloud) {
  JsonWriter j;
  j.begin_object().field("type", "cloud").field("t", t_s).key("points").begin_array();
  for (const Vec3& p : cloud.points) j.value(p);
  j.end_array().key("dynamic").begin_array();
  for (std::size_t i = 0; i < cloud.size(); ++i) j.value(cloud.is_dynamic(i) ? 1 : 0);
  j.end_array().end_object();
  line_ = j.str();
  flush_line();
}

void TraceWriter::mode(double t_s, PlannerMode from, PlannerMode to) {
  JsonWriter j;
  j.begin_object().field("type", "mode").field("t", t_s).field("from", to_string(from)).field("to", to_string(to));
  j.end_object();
  line_ = j.str();
  flush_line();
}

void TraceWriter::plan(double t_s, const PlanResult& r) {
  JsonWriter j;
  j.begin_object().field("type", "plan").field("t", t_s).field("status", to_string(r.status));
  j.field("mode", to_string(r.mode)).field("work", static_cast<std::int64_t>(r.work)).field("message", r.message);
  if (r.status == PlanStatus::kNewTrajectory) WriteTrajectory(j, r.trajectory);
  j.key("path").begin_array();
  for (const PathNode& n : r.path) j.begin_array().value(n.p.x()).value(n.p.y()).value(n.p.z()).value(n.t_s).end_array();
  j.end_array().key("corridor").begin_array();
  for (const HPolytope& h : r.corridor) {
    j.begin_object().key("A").begin_array();
    for (int f = 0; f < h.num_faces(); ++f) j.begin_array().value(h.A(f, 0)).value(h.A(f, 1)).value(h.A(f, 2)).end_array();
    j.end_array().key("b").begin_array();
    for (int f = 0; f < h.num_faces(); ++f) j.value(h.b(f));
    j.end_array().field("t0", h.t_begin_s).field("t1", h.t_end_s).end_object();
  }
  j.end_array().end_object();
  line_ = j.str();
  flush_line();
}

void TraceWriter::outcome(const bench::TrialRecord& r) {
  JsonWriter j;
  j.begin_object().field("type", "outcome").field("scenario", r.scenario).field("method", r.method);
  j.field("obstacles", r.obstacles).field("trial", r.trial).field("seed", r.seed);
  j.field("outcome", bench::to_string(r.outcome)).field("collision_with", bench::to_string(r.collision_with));
  j.field("path_length_m", r.path_length_m).field("flight_time_s", r.flight_time_s);
  j.field("replans", r.replans).field("backups", r.backups).field("min_clearance_m", r.min_clearance_m);
  j.field("failure_cause", r.outcome == bench::Outcome::kSuccess ? "" : bench::to_string(r.failure_cause))
      .field("max_tracking_error_m", r.max_tracking_error_m)
      .field("rms_tracking_error_m", r.rms_tracking_error_m);
  j.field("plan_calls", r.plan_calls).field("plan_ms_median", r.plan_ms_median).field("plan_ms_max", r.plan_ms_max);
  j.field("wall_s", r.wall_s).field("message", r.message).end_object();
  line_ = j.str();
  flush_line();
  out_.flush();
}

bool TraceObserver::open(const bench::TrialConfig& config, const sim::WorldModel& model, std::string* error) {
  if (!writer_.open(config.trace_path, error)) return false;
  writer_.header(config, model.vehicle.collision_radius_m, model.vehicle.collision_height_m,
                 config.scenario->sensor.range_m);
  return true;
}

void TraceObserver::on_sense(double t_s, const PointCloud& cloud, const TrackedObstacles& boxes) {
  writer_.tracked(t_s, boxes);
  if (scans_ % kCloudEveryScans == 0) writer_.cloud(t_s, cloud);
  ++scans_;
}

void TraceObserver::on_mode(double t_s, PlannerMode from, PlannerMode to) { writer_.mode(t_s, from, to); }

void TraceObserver::on_plan(double t_s, const PlanResult& result) { writer_.plan(t_s, result); }

void TraceObserver::on_control(const sim::RigidBodyState& state, const Vec3& ref_p) { writer_.state(state, ref_p); }

void TraceObserver::on_finish(const sim::RigidBodyState& state, const Vec3& ref_p, const bench::TrialRecord& record) {
  writer_.state(state, ref_p);
  writer_.outcome(record);
}

}  // namespace spot::loop
