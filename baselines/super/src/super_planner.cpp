// The SUPER baseline: map, search, two corridors, exploratory and backup trajectories.
//
// Reasons behind the choices (docs/baselines.md "SUPER" fixes the numbers, not these):
// * Inflation is the robot radius plus half a cell diagonal, so that a segment whose cells are all
//   passable keeps the robot radius from every occupied cell centre, which is what CIRI requires of
//   its seed (otherwise it reports kSeedInCollision on paths A* accepted).
// * The time allocation is a trapezoidal speed profile along the path: by default (free_durations)
//   it only stamps the guide SUPER's optimiser starts its durations from; with free_durations false
//   our corridor optimiser keeps the durations fixed, so the profile has to be feasible by
//   construction.
// * `receding_distance_m` bounds how far along the exploratory trajectory the backup may branch
//   off: the vehicle never commits to more than that before it can come to rest in known space.
// * The sensor origin of a scan is the measured position at capture (back-propagated with the
//   measured velocity from the request time to the cloud stamp) plus the mount height: PlanRequest
//   carries no sensor pose.
#include "spot/super/super_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "spot/core/dynamic_limits.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/minco/traj_opt.hpp"
#include "spot/super/attitude_limits.hpp"
#include "spot/super/backup_optimizer.hpp"
#include "spot/super/exploratory_optimizer.hpp"

namespace spot::super {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Re-timing rounds of the exploratory trajectory (free_durations false): the optimiser keeps the limits with soft
// penalties and fixed durations, so a result above the caps (spot::WithinLimits, 1.05x) is
// optimised again with every duration 1.3x longer, as SUPER's own time optimisation would lengthen
// them. The trapezoid durations are a bang-bang profile's, shorter than any smooth trajectory's:
// the first round already flies them 1.3x longer (in a 30-obstacle super-5 trial, 100 of 100 plan
// calls' optimisations at 1x exceeded the caps, peak acceleration about 8 m/s^2 against 5).
// Rounds at 1.3^1 .. 1.3^6 = 4.8x.
constexpr int kRetimeRounds = 6;
constexpr double kRetimeFactor = 1.3;
// A backup may leave its safe polytope by at most this on its dense sample [m].
constexpr double kBackupContainment_m = 0.02;
// Samples per piece of SUPER's attitude test: its quadrature intervals (`integral_reso`) of the
// exploratory and of the backup trajectory.
constexpr int kExploratoryAttitudeSamples = 15;
constexpr int kBackupAttitudeSamples = 12;

// Split every segment longer than max_len into equal parts.
std::vector<Vec3> SplitLong(const std::vector<Vec3>& path, double max_len) {
  std::vector<Vec3> out;
  if (path.empty()) return out;
  out.push_back(path.front());
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = (path[i] - path[i - 1]).norm();
    const int parts = std::max(1, static_cast<int>(std::ceil(len / max_len - 1e-9)));
    for (int k = 1; k <= parts; ++k) out.push_back(path[i - 1] + (path[i] - path[i - 1]) * (double(k) / parts));
  }
  return out;
}

// Drop consecutive duplicates (zero-length segments).
std::vector<Vec3> Dedupe(const std::vector<Vec3>& path) {
  std::vector<Vec3> out;
  for (const Vec3& p : path)
    if (out.empty() || (p - out.back()).norm() > 1e-3) out.push_back(p);
  return out;
}

// Distance from p to the segment a + s ab, s in [0, 1] (l2 = |ab|^2).
double PointSegmentDistance(const Vec3& a, const Vec3& ab, double l2, const Vec3& p) {
  const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// Minimum distance from the segment a-b to a set of points.
double SegmentClearance(const Vec3& a, const Vec3& b, const std::vector<Vec3>& pts) {
  double best = std::numeric_limits<double>::infinity();
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  for (const Vec3& p : pts) best = std::min(best, PointSegmentDistance(a, ab, l2, p));
  return best;
}

// True when every point lies at least `clearance` from the segment a-b (SegmentClearance >=
// clearance, stopping at the first point closer).
bool SegmentClearOf(const Vec3& a, const Vec3& b, const std::vector<Vec3>& pts, double clearance) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  for (const Vec3& p : pts)
    if (PointSegmentDistance(a, ab, l2, p) < clearance) return false;
  return true;
}

}  // namespace

SuperOptions Super5Options() { return SuperOptions{}; }

SuperOptions Super1Options() {
  SuperOptions o;
  o.name = "super-1";
  o.max_speed_mps = 1.0;
  return o;
}

namespace {
// The trapezoidal speed profile of a path of length `total` flown from v0 to rest.
struct TrapezoidProfile {
  double total = 0.0, v0 = 0.0, vmax = 0.0, amax = 0.0;
  double speed(double s) const {
    const double up = std::sqrt(v0 * v0 + 2.0 * amax * s);
    const double down = std::sqrt(2.0 * amax * std::max(0.0, total - s));
    return std::max(1e-3, std::min({vmax, up, down}));
  }
  // Time to fly [s0, s0 + len] (midpoint rule on kSub steps).
  double time_over(double s0, double len) const {
    constexpr int kSub = 24;
    double t = 0.0;
    for (int k = 0; k < kSub; ++k) t += (len / kSub) / speed(s0 + (k + 0.5) * len / kSub);
    return t;
  }
};
TrapezoidProfile ProfileOf(const std::vector<Vec3>& polyline, double v0_mps, double vmax_mps, double amax_mps2) {
  TrapezoidProfile p;
  for (std::size_t i = 1; i < polyline.size(); ++i) p.total += (polyline[i] - polyline[i - 1]).norm();
  p.v0 = std::min(std::abs(v0_mps), vmax_mps);
  p.vmax = vmax_mps;
  p.amax = amax_mps2;
  return p;
}
}  // namespace

std::vector<double> TrapezoidDurations(const std::vector<Vec3>& polyline, double v0_mps, double vmax_mps,
                                       double amax_mps2) {
  const TrapezoidProfile profile = ProfileOf(polyline, v0_mps, vmax_mps, amax_mps2);
  std::vector<double> durations;
  double s0 = 0.0;
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    const double len = (polyline[i] - polyline[i - 1]).norm();
    durations.push_back(std::max(profile.time_over(s0, len), 0.05));
    s0 += len;
  }
  return durations;
}

void GuideSamples(const std::vector<Vec3>& polyline, double v0_mps, double vmax_mps, double amax_mps2,
                  double spacing_m, std::vector<Vec3>* points, std::vector<double>* stamps_s) {
  points->clear();
  stamps_s->clear();
  if (polyline.empty()) return;
  const TrapezoidProfile profile = ProfileOf(polyline, v0_mps, vmax_mps, amax_mps2);
  points->push_back(polyline.front());
  stamps_s->push_back(0.0);
  double s0 = 0.0, t = 0.0;
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    const Vec3 a = polyline[i - 1], b = polyline[i];
    const double len = (b - a).norm();
    const int steps = std::max(1, static_cast<int>(std::ceil(len / std::max(spacing_m, 1e-3))));
    for (int k = 1; k <= steps; ++k) {
      const double l = len / steps;
      t += profile.time_over(s0 + (k - 1) * l, l);
      points->push_back(a + (b - a) * (static_cast<double>(k) / steps));
      stamps_s->push_back(t);
    }
    s0 += len;
  }
}

PiecewisePolynomial TruncateAt(const PiecewisePolynomial& traj, double t_s) {
  if (traj.empty() || t_s >= traj.t_end()) return traj;
  const int k = traj.piece_index(t_s);
  std::vector<double> breaks(traj.breaks().begin(), traj.breaks().begin() + k + 1);
  std::vector<PiecewisePolynomial::Coeffs> coeffs(traj.coeffs().begin(), traj.coeffs().begin() + k + 1);
  if (t_s - breaks.back() < 1e-6) {
    // t falls on a break: drop the piece that would be empty.
    coeffs.pop_back();
    if (coeffs.empty()) return {};
    return PiecewisePolynomial(breaks, coeffs);
  }
  breaks.push_back(t_s);
  return PiecewisePolynomial(breaks, coeffs);
}

namespace {
// Where and when a backup attempt comes to rest: goal = branch.p + dist * dir at branch.t_s + total_s.
struct BackupStop {
  Vec3 dir = Vec3::UnitX();
  double dist_m = 0.0;
  double total_s = 0.4;
};

// The stop of one attempt with the stop time stretched by time_scale (see BackupToRest); `branch`
// lies inside `polytope`.
BackupStop StopOfAttempt(const State& branch, const HPolytope& polytope, double max_accel_mps2, double margin_m,
                         double time_scale) {
  BackupStop stop;
  const double speed = branch.v.norm();
  if (speed <= 0.05) return stop;
  stop.dir = branch.v / speed;
  // Distance to the polytope boundary along the velocity.
  double exit = std::numeric_limits<double>::infinity();
  for (int i = 0; i < polytope.num_faces(); ++i) {
    const Vec3 a = polytope.A.row(i).transpose();
    const double along = a.dot(stop.dir);
    if (along > 1e-12) exit = std::min(exit, (polytope.b[i] - a.dot(branch.p)) / along);
  }
  // A smooth stop from speed v over time T covers about v T / 2; T leaves room for the current
  // acceleration and jerk to unwind (s = 4 keeps them continuous at the branch).
  const double a_along = std::max(0.0, branch.a.dot(stop.dir));
  stop.total_s = time_scale * std::max(0.4, 1.3 * speed / max_accel_mps2 + 0.5 * a_along / max_accel_mps2);
  stop.dist_m = 0.5 * speed * stop.total_s + 0.1 * a_along * stop.total_s * stop.total_s;
  if (stop.dist_m > exit - margin_m) {
    // The polytope's length decides the stop: the time scale no longer matters.
    stop.dist_m = std::max(0.0, exit - margin_m);
    stop.total_s = std::max(0.2, 2.0 * stop.dist_m / speed);
  }
  return stop;
}

// What a failed hand-over check found, for the cycle's message: CheckFlyable stops at the first
// rule broken, so the peaks are given only when the corridor passed and they were sampled.
std::string RefusalDetail(const FlyabilityCheck& fly, double violation_m, double limit_m) {
  if (fly.verdict == Flyability::kLeavesCorridor)
    return "corridor violation " + std::to_string(violation_m) + " m above " + std::to_string(limit_m) + " m";
  return std::string(to_string(fly.verdict)) + ", peaks " + std::to_string(fly.peaks.speed_mps) + " m/s, " +
         std::to_string(fly.peaks.accel_mps2) + " m/s^2, corridor " + std::to_string(violation_m) + " m";
}

// The hand-over check of a backup, either kind: containment on 41 samples over [t0, t0 + span]
// (at most kBackupContainment_m out of the polytope; with `from_branch`, or as far out as the
// branch state it starts from, the rest point within kBackupContainment_m), the caps, and SUPER's
// attitude test on its 12 quadrature intervals per piece (backup_traj_optimizer_s4.cpp). Empty
// when it passes, else why. `from_branch` (SUPER's exploratory optimiser, SuperOptions::
// free_durations): the branch state is the exploratory trajectory's, inside its own corridor and
// committed up to there anyway, and the polytope is CIRI's around the chord from the start to the
// seed, which a curved exploratory trajectory may leave by a few centimetres (SUPER's backup has
// no face test at all).
std::string BackupRefusal(const PiecewisePolynomial& backup, const HPolytope& polytope, double t0_s, double span_s,
                          const DynamicLimits& caps, const std::optional<AttitudeLimits>& attitude,
                          bool from_branch) {
  double violation = -std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 40; ++k)
    violation = std::max(violation, polytope.max_violation(backup.position(t0_s + span_s * k / 40.0)));
  FlyabilityRules rules;
  rules.caps = caps;
  rules.max_corridor_violation_m = kBackupContainment_m;
  if (from_branch) {
    const double at_rest = polytope.max_violation(backup.position(t0_s + span_s));
    if (at_rest > kBackupContainment_m) return "backup at rest outside its polytope (" + std::to_string(at_rest) + " m)";
    rules.max_corridor_violation_m = std::max(kBackupContainment_m, polytope.max_violation(backup.position(t0_s)));
  }
  const FlyabilityCheck fly = CheckFlyable(backup, rules, true, violation);
  if (!fly.ok())
    return "backup refused at hand-over (" + RefusalDetail(fly, violation, rules.max_corridor_violation_m) + ")";
  if (attitude && !WithinAttitudeLimits(SampleAttitude(backup, *attitude, kBackupAttitudeSamples), *attitude))
    return "backup above SUPER's attitude limits";
  return "";
}

// The committed trajectory: the exploratory one up to the branch time t_b, then the backup (the
// backup alone when it branches at the start t0).
PiecewisePolynomial CommitAt(const PiecewisePolynomial& exploratory, double t0_s, double tb_s,
                             const PiecewisePolynomial& backup) {
  return tb_s <= t0_s + 1e-9 ? backup : Concatenate(TruncateAt(exploratory, tb_s), backup);
}

// One backup attempt: the two-piece optimisation to `stop` and its flyability check.
PiecewisePolynomial BackupAttempt(const State& branch, const HPolytope& polytope, const BackupStop& stop,
                                  double max_speed_mps, double max_accel_mps2, double max_jerk_mps3,
                                  LbfgsBackend backend, const std::optional<AttitudeLimits>& attitude) {
  const double dist = stop.dist_m, total_s = stop.total_s;
  const Vec3 dir = stop.dir;
  // The stop starts at branch.v and ends at rest, so its mean acceleration is |v| / T, and no
  // trajectory's acceleration peak lies below its mean: above the caps' hand-over limit (with 1 %
  // for the gap between the sampled peak and the true one) the flyability check below refuses
  // whatever the optimiser returns, so it is not run. Nearly half of the attempts in a 30-obstacle
  // trial are such stops, where the polytope is shorter than the braking distance (the same
  // backups result: results/bench/profile.md, session 8).
  if (branch.v.norm() > 1.01 * kHandOverTolerance * max_accel_mps2 * total_s) return {};
  State goal;
  goal.p = branch.p + dist * dir;
  goal.t_s = branch.t_s + total_s;
  TrajOptOptions topt;
  topt.order = 4;
  topt.max_speed_mps = max_speed_mps;
  topt.max_accel_mps2 = max_accel_mps2;
  topt.max_jerk_mps3 = max_jerk_mps3;
  topt.max_evaluations = 150;
  topt.backend = backend;
  const Corridor corridor = {polytope, polytope};
  const std::vector<double> durations = {0.5 * total_s, 0.5 * total_s};
  const std::vector<Vec3> waypoints = {branch.p + 0.75 * dist * dir};
  TrajOptResult r = OptimizeInCorridor(branch, goal, corridor, durations, waypoints, topt);
  if (r.trajectory.empty()) return {};
  // A backup that brakes harder than the caps, leaves its polytope or fails SUPER's attitude test
  // is no backup.
  if (!BackupRefusal(r.trajectory, polytope, branch.t_s, total_s, DynamicLimits{max_speed_mps, max_accel_mps2},
                     attitude, /*from_branch=*/false)
           .empty())
    return {};
  return r.trajectory;
}
}  // namespace

std::optional<AttitudeLimits> SuperAttitudeLimits(const SuperOptions& o) {
  if (!(o.max_body_rate_radps > 0.0)) return std::nullopt;
  AttitudeLimits limits;
  limits.max_body_rate_radps = o.max_body_rate_radps;
  limits.min_thrust_mps2 = o.min_thrust_mps2;
  limits.max_thrust_mps2 = o.max_thrust_mps2;
  limits.max_accel_mps2 = o.max_accel_mps2;
  return limits;
}

void ApplySuperLimits(const SuperOptions& o, SampledPenaltyOptions* penalties) {
  penalties->max_speed_mps = o.max_speed_mps;
  penalties->max_accel_mps2 = o.max_accel_mps2;
  penalties->attitude = SuperAttitudeLimits(o);
}

JointBackupOptions SuperJointBackupOptions(const SuperOptions& o) {
  JointBackupOptions bo = o.supers_backup ? JointBackupOptions{} : LegacyJointBackupOptions();
  ApplySuperLimits(o, &bo.penalties);
  return bo;
}

PiecewisePolynomial BackupToRest(const State& branch, const HPolytope& polytope, double max_speed_mps,
                                 double max_accel_mps2, double max_jerk_mps3, double margin_m,
                                 LbfgsBackend backend, const std::optional<AttitudeLimits>& attitude) {
  if (!polytope.contains(branch.p, 1e-6)) return {};
  // A longer stop brakes more gently (until the polytope's length limits it): the shortest stop
  // time whose result keeps the acceleration limit wins. Where the polytope's length (or a speed
  // near zero) fixes the stop, a longer scale gives the same problem as the attempt before, and the
  // optimiser is deterministic: that attempt is not repeated (it failed the first time).
  std::optional<BackupStop> previous;
  for (double scale : {1.0, 1.6, 2.5, 4.0}) {
    const BackupStop stop = StopOfAttempt(branch, polytope, max_accel_mps2, margin_m, scale);
    if (previous && stop.dist_m == previous->dist_m && stop.total_s == previous->total_s) continue;
    previous = stop;
    PiecewisePolynomial b =
        BackupAttempt(branch, polytope, stop, max_speed_mps, max_accel_mps2, max_jerk_mps3, backend, attitude);
    if (!b.empty()) return b;
  }
  return {};
}

SuperPlanner::SuperPlanner(SuperOptions options) : options_(std::move(options)) {
  const std::optional<LbfgsBackend> backend = LbfgsBackendNamed(options_.optimizer);
  if (!backend) throw std::invalid_argument("SUPER: unknown optimizer '" + options_.optimizer + "'");
  backend_ = *backend;
}
SuperPlanner::~SuperPlanner() = default;

void SuperPlanner::set_context(const PlannerContext& context) {
  options_.robot_radius_m = context.vehicle_radius_m;
  options_.sensor_mount_height_m = context.sensor_mount_height_m;
  options_.sensor_range_m = context.sensing_range_m;
  options_.no_return.enabled = context.sensor == PlannerContext::Sensor::kLidar;
  options_.safe_corridor_in_sight = context.sensor == PlannerContext::Sensor::kDepth;
  options_.no_return.horizontal_rays = context.lidar_horizontal_rays;
  options_.no_return.vertical_rays = context.lidar_vertical_rays;
  options_.no_return.elevation_half_deg = context.lidar_elevation_half_deg;
  map_.reset();  // the map's inflation and ray range follow the context
  ++map_version_;
  beam_directions_.clear();
}

void SuperPlanner::reset(std::uint64_t /*seed*/) {
  // SUPER is deterministic: no random numbers.
  map_.reset();
  ++map_version_;
  last_plan_.reset();
  last_stamp_s_ = -1e300;
  mode_ = PlannerMode::kIdle;
}

void SuperPlanner::integrate(const PointCloud& cloud, const Vec3& sensor_origin, const Aabb& bounds) {
  if (!map_) {
    OccupancyMapOptions mo;
    mo.resolution_m = options_.resolution_m;
    mo.inflation_radius_m = options_.robot_radius_m + 0.5 * std::sqrt(3.0) * options_.resolution_m;
    mo.max_ray_range_m = options_.sensor_range_m;
    Aabb extent = bounds;
    extent.lo -= Vec3(options_.map_margin_m, options_.map_margin_m, 0.5);
    extent.hi += Vec3(options_.map_margin_m, options_.map_margin_m, 0.5);
    map_ = std::make_unique<OccupancyMap>(extent, mo);
  }
  std::vector<Vec3> free_rays;
  const NoReturnModel& nr = options_.no_return;
  if (nr.enabled && nr.horizontal_rays > 0 && nr.vertical_rays > 1) {
    const int H = nr.horizontal_rays, V = nr.vertical_rays;
    const double half = nr.elevation_half_deg * kPi / 180.0;
    const double az_step = 2.0 * kPi / H, el_step = 2.0 * half / (V - 1);
    if (beam_directions_.size() != static_cast<std::size_t>(H) * V) {
      // The pattern's unit directions do not change between scans: computed once per context.
      beam_directions_.clear();
      for (int v = 0; v < V; ++v)
        for (int h = 0; h < H; ++h) {
          const double az = h * az_step, el = -half + v * el_step;
          beam_directions_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        }
    }
    std::vector<char> returned(static_cast<std::size_t>(H) * V, 0);
    for (const Vec3& p : cloud.points) {
      const Vec3 d = p - sensor_origin;
      const double az = std::atan2(d.y(), d.x());
      const double el = std::atan2(d.z(), std::hypot(d.x(), d.y()));
      int h = static_cast<int>(std::lround(az / az_step)) % H;
      if (h < 0) h += H;
      const int v = static_cast<int>(std::lround((el + half) / el_step));
      if (v >= 0 && v < V) returned[static_cast<std::size_t>(v) * H + h] = 1;
    }
    free_rays.reserve(returned.size());
    for (std::size_t b = 0; b < returned.size(); ++b)
      if (!returned[b]) free_rays.push_back(sensor_origin + options_.sensor_range_m * beam_directions_[b]);
  }
  map_->integrate_scan(sensor_origin, cloud.points, free_rays);
  ++map_version_;
}

namespace {

// The planning stages of SuperPlanner::plan_once (super_planner.hpp, steps 2 to 6). Each returns
// false with *reason set when the cycle has to give up; `work` (may be null) counts A* expansions
// and optimiser calls.

// Cells whose centre leaves the planning volume, or lies within the inflation of an obstacle.
struct Passability {
  const OccupancyMap& map;
  const Aabb& bounds;
  bool blocked(const Index3& c) const {
    if (!map.in_map(c) || map.inflated(c)) return true;
    return !bounds.contains(map.center_of(c));
  }
};

// CIRI options of both corridors.
CorridorOptions SuperCorridorOptions(const SuperOptions& o, const Aabb& bounds) {
  CorridorOptions co;
  co.robot_radius_m = o.robot_radius_m;
  co.iterations = o.ciri_iterations;
  co.box_margin_m = o.corridor_bound_m;
  co.clip_to_bounds = true;
  co.bounds = bounds;
  return o.codes_ciri ? WithCodesCiri(co) : co;
}

// The hand-over rules: the caps and the exploratory trajectory's corridor tolerance.
FlyabilityRules SuperRules(const SuperOptions& o) {
  FlyabilityRules rules;
  rules.caps = DynamicLimits{o.max_speed_mps, o.max_accel_mps2};
  rules.max_corridor_violation_m = o.max_corridor_violation_m;
  return rules;
}

// Step 2a: SUPER's guide path (super_planner.cpp:414 and 501-586 in SUPER's code): the samples of the last
// committed trajectory from the replan time on (every resolution / vmax seconds, skipping those
// within 0.8 cells of the last kept), up to the first one in an inflated cell or outside the volume;
// unless every sample was clear, the tail farther than receding_distance_m from the start is
// dropped. Empty without a last plan, once its trajectory has ended, or for a start off it.
std::vector<Vec3> GuidePrefix(const OccupancyMap& map, const SuperOptions& o, const State& start, const Aabb& bounds,
                              const PiecewisePolynomial& committed) {
  std::vector<Vec3> guide;
  if (committed.empty() || !(start.t_s < committed.t_end())) return guide;
  const double res = map.resolution();
  // SUPER replans from its committed trajectory's state; a start off that trajectory (a request
  // that does not continue it, e.g. one replayed from another flight) has nothing to reuse.
  if ((committed.position(start.t_s) - start.p).norm() > res) return guide;
  const Passability pass{map, bounds};
  auto blocked = [&](const Vec3& p) { return pass.blocked(map.index_of(p)); };
  const double dt = res / o.max_speed_mps;
  bool whole_free = true;
  Vec3 last = committed.position(start.t_s);
  for (double t = start.t_s + dt; t < committed.t_end(); t += dt) {
    const Vec3 p = committed.position(t);
    if ((p - last).norm() < 0.8 * res) continue;
    if (blocked(p)) {
      whole_free = false;
      break;
    }
    guide.push_back(p);
    last = p;
  }
  const double split = whole_free ? std::numeric_limits<double>::infinity() : o.receding_distance_m;
  while (!guide.empty() && (blocked(guide.back()) || (guide.back() - start.p).norm() > split)) guide.pop_back();
  return guide;
}

double PolylineLength(const std::vector<Vec3>& path) {
  double len = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  return len;
}

// A* from `from` to the local goal (the goal, or the point `horizon_m` toward it, kept inside the
// volume); appends the path's cells after from's own to *raw.
bool SearchRest(const OccupancyMap& map, const SuperOptions& o, const Vec3& from, const Vec3& goal,
                double horizon_m, const Aabb& bounds, std::uint64_t map_version, GridAStarWorkspace* workspace,
                std::optional<GridSearchMemo>* memo, std::vector<Vec3>* raw, std::string* reason, std::int64_t* work) {
  const double res = map.resolution();
  const Passability pass{map, bounds};
  auto blocked = [&](const Index3& c) { return pass.blocked(c); };
  Vec3 local_goal = goal;
  const Vec3 to_goal = goal - from;
  if (to_goal.norm() > horizon_m) local_goal = from + to_goal * (horizon_m / to_goal.norm());
  for (int k = 0; k < 3; ++k) local_goal[k] = std::clamp(local_goal[k], bounds.lo[k] + res, bounds.hi[k] - res);
  GridAStarOptions ao;
  ao.max_expansions = o.astar_max_expansions;
  ao.max_radius_cells = static_cast<int>(std::ceil((horizon_m + 2.0) / res));
  // Passable cells are in the map with their centres in the bounds.
  Index3 box_lo = map.index_of(bounds.lo), box_hi = map.index_of(bounds.hi);
  for (int k = 0; k < 3; ++k) {
    box_lo[k] = std::max(box_lo[k], 0);
    box_hi[k] = std::min(box_hi[k], map.dims()[k] - 1);
  }
  ao.passable_box = std::make_pair(box_lo, box_hi);
  Index3 s_cell = map.index_of(from);
  const Index3 g_cell = map.index_of(local_goal);
  // SUPER's escape (its PathSearch, super_planner.cpp:1110-1146, and Astar::escapePathSearch): a
  // start in an occupied cell fails; a start inside the inflation searches, through cells not
  // occupied (and, by our rules, inside the volume), for the nearest cell outside it, and A* starts
  // there.
  if (o.escape_search && map.in_map(s_cell) && pass.blocked(s_cell)) {
    if (map.state(s_cell) == CellState::kOccupied) {
      *reason = "start cell is occupied";
      return false;
    }
    // The start's own cell may lie at the volume's edge (its centre outside): it is where the
    // vehicle is, so only its occupancy counts.
    const Index3 start_cell = s_cell;
    auto wall = [&](const Index3& c) {
      return !map.in_map(c) || map.state(c) == CellState::kOccupied ||
             (c != start_cell && !bounds.contains(map.center_of(c)));
    };
    auto clear = [&](const Index3& c) { return !pass.blocked(c); };
    const GridSearchResult es = EscapeSearch(s_cell, wall, clear, ao, workspace);
    if (work) *work += es.expansions;
    if (es.status != GridSearchStatus::kSuccess) {
      *reason = "escape search: no cell outside the inflated map within reach";
      return false;
    }
    // The escape's cells after the start's own come first in the path (a failed cycle drops it).
    for (std::size_t i = 1; i < es.cells.size(); ++i) raw->push_back(map.center_of(es.cells[i]));
    s_cell = es.cells.back();
    // The escape ended in the local goal's cell: SUPER's A* from there reaches the goal at once
    // (REACH_GOAL with the one cell), so the path is the escape's.
    if (s_cell == g_cell) return true;
  }
  // The search depends on the map, the two cells, the radius and the volume only (every other
  // option is fixed).
  const bool repeat = *memo && (*memo)->map_version == map_version && (*memo)->start == s_cell &&
                      (*memo)->goal == g_cell && (*memo)->max_radius_cells == ao.max_radius_cells &&
                      (*memo)->bounds.lo == bounds.lo && (*memo)->bounds.hi == bounds.hi;
  if (!repeat)
    *memo = GridSearchMemo{map_version, s_cell, g_cell, ao.max_radius_cells, bounds,
                           GridAStar(s_cell, g_cell, blocked, ao, workspace)};
  const GridSearchResult& search = (*memo)->result;
  // The work count is the search's whether it ran now or was repeated (it is an output column).
  if (work) *work += search.expansions;
  if (search.status == GridSearchStatus::kStartBlocked) {
    *reason = "start cell is inside the inflated map";
    return false;
  }
  if (search.status == GridSearchStatus::kNoPath || search.cells.size() < 2) {
    *reason = "A*: no path";
    return false;
  }
  for (std::size_t i = 1; i < search.cells.size(); ++i) raw->push_back(map.center_of(search.cells[i]));
  return true;
}

// Step 2b: the start, the guide, then (SUPER's code, super_planner.cpp:591-698) for what the guide
// leaves of the planning horizon, if more than two cells: the goal when the guide ends within five
// cells of it, else A* from the guide's end to the local goal (the goal, or the point that far toward
// it). Then greedy line-of-sight shortcuts (consecutive cells stay passable along each segment) and
// segments of at most segment_max_length_m. Without a guide this is A* from the start over the whole
// horizon.
bool SearchPath(const OccupancyMap& map, const SuperOptions& o, const State& start, const Vec3& goal,
                const std::vector<Vec3>& guide, const Aabb& bounds, std::uint64_t map_version,
                GridAStarWorkspace* workspace, std::optional<GridSearchMemo>* memo, std::vector<Vec3>* path,
                std::string* reason, std::int64_t* work) {
  const double res = map.resolution();
  const Passability pass{map, bounds};
  std::vector<Vec3> raw;
  raw.push_back(start.p);
  raw.insert(raw.end(), guide.begin(), guide.end());
  const Vec3 from = raw.back();
  const double horizon = o.planning_horizon_m - PolylineLength(raw);
  if (horizon > 2.0 * res) {
    if (!guide.empty() && (from - goal).norm() < 5.0 * res) {
      raw.push_back(goal);
    } else if (!SearchRest(map, o, from, goal, horizon, bounds, map_version, workspace, memo, &raw, reason, work)) {
      return false;
    }
  }
  const Index3 s_cell = map.index_of(start.p);
  auto line_free = [&](const Vec3& a, const Vec3& b) {
    bool free = true;
    TraverseSegment(a, b, map.origin(), res, [&](const Index3& c) {
      if (c != s_cell && pass.blocked(c)) free = false;
      return free;
    });
    return free;
  };
  std::vector<Vec3> shortcut = {raw.front()};
  std::size_t i = 0;
  while (i + 1 < raw.size()) {
    std::size_t j = i + 1;
    while (j + 1 < raw.size() && line_free(raw[i], raw[j + 1])) ++j;
    shortcut.push_back(raw[j]);
    i = j;
  }
  *path = Dedupe(SplitLong(shortcut, o.segment_max_length_m));
  if (path->size() < 2) {
    *reason = "path too short";
    return false;
  }
  return true;
}

// Step 3a: the exploratory corridor (unknown = free), one polytope per path segment; the path is
// cut at the first segment that fails (the first failing is a failed cycle).
//
// With the escape search (SuperOptions::escape_search), as SUPER's SearchPolytopeOnPath
// (corridor_generator.cpp:55-86): the path's points inside the inflated map at its start get no CIRI
// polytope; one box around the start, of half-side 1.2 times the distance to the first point
// outside (its GenerateEmptyPolytope: no obstacle is asked), stands for them (clipped to the volume
// by our rules, and repeated once per such segment, so the fixed-duration optimiser still has one
// polytope per piece). *shifted_start is that first point, where SUPER's backup polytope starts.
bool ExploratoryCorridor(const OccupancyMap& map, const CorridorOptions& co, bool skip_inflated_start,
                         std::vector<Vec3>* path, Corridor* corridor, std::optional<Vec3>* shifted_start,
                         std::string* reason) {
  std::size_t first = 0;
  if (skip_inflated_start) {
    while (first < path->size() && map.inflated(map.index_of((*path)[first]))) ++first;
    if (first == path->size()) {
      *reason = "exploratory corridor: the path never leaves the inflated map";
      return false;
    }
    if (first > 0) {
      const Vec3 p0 = path->front();
      CorridorOptions box_options = co;
      box_options.box_margin_m = 1.2 * ((*path)[first] - p0).norm();
      const HPolytope box = HPolytope::FromAabb(SeedBox(p0, p0, box_options));
      for (std::size_t k = 0; k < first; ++k) corridor->push_back(box);
      *shifted_start = (*path)[first];
    }
  }
  for (std::size_t k = first; k + 1 < path->size(); ++k) {
    const Vec3 a = (*path)[k], b = (*path)[k + 1];
    const Aabb box = SeedBox(a, b, co);
    const PolytopeResult pr = BuildPolytope(a, b, map.occupied_centers(box), box, co);
    if (pr.status != CorridorStatus::kSuccess) {
      if (k == first) {
        *reason = std::string("exploratory corridor: ") + to_string(pr.status);
        return false;
      }
      path->resize(k + 1);
      break;
    }
    corridor->push_back(pr.polytope);
  }
  return true;
}

// SUPER's exploratory optimiser (free_durations): one optimisation of durations and waypoints from
// the guide's stamps, SUPER's acceptance, then the hand-over rules of every method.
bool SupersExploratory(const SuperOptions& o, double resolution_m, const State& start, const std::vector<Vec3>& path,
                       Corridor* corridor, PiecewisePolynomial* out, std::string* reason, std::int64_t* work) {
  // SUPER's SimplifySFC first: the plan records the corridor the pieces are bound to.
  if (!SimplifyCorridor(start.p, path.back(), corridor)) {
    *reason = "exploratory corridor: no polytope holds the start or the goal";
    return false;
  }
  ExploratoryProblem pr;
  pr.start = start;
  pr.goal = path.back();
  pr.corridor = *corridor;
  GuideSamples(path, start.v.norm(), o.max_speed_mps, o.max_accel_mps2, resolution_m, &pr.guide_path,
               &pr.guide_stamps_s);
  ExploratoryOptions eo;
  ApplySuperLimits(o, &eo.penalties);
  ExploratoryResult r = OptimizeExploratory(pr, eo);
  if (work) *work += r.evaluations;
  if (!r.ok) {
    *reason = "exploratory trajectory optimisation failed (" + r.message + ")";
    return false;
  }
  const FlyabilityCheck fly = CheckFlyable(r.trajectory, SuperRules(o), true, r.peaks.face_m);
  if (!fly.ok()) {
    *reason = "exploratory trajectory refused at hand-over (" +
              RefusalDetail(fly, r.peaks.face_m, SuperRules(o).max_corridor_violation_m) + ")";
    return false;
  }
  *out = std::move(r.trajectory);
  return true;
}

// Step 3b: the exploratory trajectory, minimum snap ending at rest at the path's end. The limits
// are soft in the optimiser and the durations fixed: a result that fails the flyability check is
// retried with longer durations (kRetimeRounds).
bool ExploratoryTrajectory(const SuperOptions& o, LbfgsBackend backend, const State& start, const std::vector<Vec3>& path,
                           const Corridor& corridor, PiecewisePolynomial* out, std::string* reason,
                           std::int64_t* work) {
  TrajOptOptions topt;
  topt.order = 4;
  topt.max_speed_mps = o.max_speed_mps;
  topt.max_accel_mps2 = o.max_accel_mps2;
  topt.max_jerk_mps3 = o.max_jerk_mps3;
  topt.max_evaluations = o.traj_max_evaluations;
  topt.observer = o.trajopt_observer;
  topt.backend = backend;
  State tail;
  tail.p = path.back();
  std::vector<double> durations = TrapezoidDurations(path, start.v.norm(), o.max_speed_mps, o.max_accel_mps2);
  const std::vector<Vec3> interior(path.begin() + 1, path.end() - 1);
  const FlyabilityRules rules = SuperRules(o);
  const std::optional<AttitudeLimits> attitude = SuperAttitudeLimits(o);
  std::string last_reason;
  for (int attempt = 0; attempt < kRetimeRounds; ++attempt) {
    for (double& d : durations) d *= kRetimeFactor;  // round k flies them 1.3^(k+1) longer
    TrajOptResult traj = OptimizeInCorridor(start, tail, corridor, durations, interior, topt);
    last_reason = std::string(to_string(traj.status)) + ", corridor violation " +
                  std::to_string(traj.max_corridor_violation_m) + " m";
    if (work) *work += traj.evaluations;
    const bool solver_ok = traj.status != TrajOptStatus::kInvalidInput && traj.status != TrajOptStatus::kNoVertices &&
                           traj.status != TrajOptStatus::kNumericalFailure;
    const FlyabilityCheck fly = CheckFlyable(traj.trajectory, rules, solver_ok, traj.max_corridor_violation_m);
    if (fly.ok()) {
      // SUPER's exploratory optimiser rejects a result above its attitude limits
      // (exp_traj_optimizer_s4.cpp); ours, with fixed durations, re-times it like one above the caps.
      const std::optional<AttitudePeaks> peaks =
          attitude ? std::optional(SampleAttitude(traj.trajectory, *attitude, kExploratoryAttitudeSamples))
                   : std::nullopt;
      if (!peaks || WithinAttitudeLimits(*peaks, *attitude)) {
        *out = std::move(traj.trajectory);
        return true;
      }
      last_reason = "body rate " + std::to_string(peaks->max_body_rate_radps) + " rad/s or thrust out of its interval";
    }
    if (fly.verdict == Flyability::kAboveCaps)
      last_reason = "peaks " + std::to_string(fly.peaks.speed_mps) + " m/s, " + std::to_string(fly.peaks.accel_mps2) + " m/s^2";
  }
  *reason = "exploratory trajectory optimisation failed (" + last_reason + ")";
  return false;
}

// True when the segment from `from` to `to` crosses no inflated cell other than from's own (the
// line of sight of SUPER's backup seed, docs/baselines.md "SUPER's safe corridor and the sensor").
bool InSight(const OccupancyMap& map, const Vec3& from, const Vec3& to) {
  const Index3 from_cell = map.index_of(from);
  bool clear = true;
  TraverseSegment(from, to, map.origin(), map.resolution(), [&](const Index3& c) {
    if (c != from_cell && map.inflated(c)) clear = false;
    return clear;
  });
  return clear;
}

// The cells that bound SUPER's safe space in `box` (the sensor's reading, docs/baselines.md "SUPER's
// safe corridor and the sensor"): occupied and unknown-boundary cells, or with
// safe_corridor_in_sight (the depth camera) occupied cells only.
std::vector<Vec3> SafeObstacles(const OccupancyMap& map, const SuperOptions& o, const Aabb& box) {
  return o.safe_corridor_in_sight ? map.occupied_centers(box) : map.occupied_and_unknown_boundary_centers(box);
}

// Step 4: the safe corridor along the first safe_corridor_length_m of the path. By default from
// known-free space only: a segment that meets unknown space is cut to its clear prefix and ends the
// corridor. With safe_corridor_in_sight (the depth camera) from occupied cells only, cut where the
// path leaves the line of sight of its start.
Corridor SafeCorridor(const OccupancyMap& map, const SuperOptions& o, const CorridorOptions& co,
                      const std::vector<Vec3>& path) {
  const double r = o.robot_radius_m;
  Corridor safe;
  double covered = 0.0;
  for (std::size_t k = 0; k + 1 < path.size() && covered < o.safe_corridor_length_m; ++k) {
    const Vec3 a = path[k];
    Vec3 b = path[k + 1];
    const Aabb box = SeedBox(a, b, co);
    const std::vector<Vec3> pts = SafeObstacles(map, o, box);
    auto unsafe = [&](const Vec3& q) {
      return o.safe_corridor_in_sight ? !InSight(map, path.front(), q) : SegmentClearance(q, q, pts) < r + 1e-3;
    };
    bool truncated = false;
    if (o.safe_corridor_in_sight ? unsafe(b) : SegmentClearance(a, b, pts) < r + 1e-3) {
      const double len = (b - a).norm();
      const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
      int last_ok = -1;
      for (int s = 0; s <= steps; ++s) {
        const Vec3 q = a + (b - a) * (double(s) / steps);
        if (unsafe(q)) break;
        last_ok = s;
      }
      if (last_ok < 0) break;
      b = a + (b - a) * (double(last_ok) / steps);
      truncated = true;
    }
    const PolytopeResult pr = BuildPolytope(a, b, pts, SeedBox(a, b, co), co);
    if (pr.status != CorridorStatus::kSuccess) break;
    safe.push_back(pr.polytope);
    covered += (b - a).norm();
    if (truncated) break;
  }
  return safe;
}

// Sampling step of the branch-point scan [s].
constexpr double kBranchScanStep_s = 0.05;

// Step 5a: the samples (time, safe polytope index) of the exploratory trajectory from t0 while it
// stays in the safe corridor (moving on to the next polytope when it enters it) and within the
// receding distance.
std::vector<std::pair<double, int>> SafePrefix(const SuperPlan& plan, double t0, double receding_distance_m) {
  const double t1 = plan.exploratory.t_end();
  const int n_safe = static_cast<int>(plan.safe_corridor.size());
  std::vector<std::pair<double, int>> inside;
  int k = 0;
  double travelled = 0.0;
  Vec3 prev = plan.exploratory.position(t0);
  for (double t = t0; t <= t1 + 1e-9; t += kBranchScanStep_s) {
    const Vec3 p = plan.exploratory.position(t);
    travelled += (p - prev).norm();
    prev = p;
    if (travelled > receding_distance_m) break;
    while (k < n_safe && !plan.safe_corridor[k].contains(p, 1e-6)) {
      if (k + 1 < n_safe && plan.safe_corridor[k + 1].contains(p, 1e-6)) ++k;
      else { k = -1; break; }
    }
    if (k < 0) break;
    inside.push_back({t, k});
  }
  return inside;
}

// Steps 5b and 6: the latest branch time whose backup comes to rest in known-free space, and the
// committed exploratory[t0, t_b] + backup (or the whole exploratory trajectory when it is
// known-safe and ends at rest).
bool CommitWithBackup(const SuperOptions& o, LbfgsBackend backend, double t0, SuperPlan* plan, std::string* reason, std::int64_t* work) {
  const double t1 = plan->exploratory.t_end();
  const std::vector<std::pair<double, int>> inside = SafePrefix(*plan, t0, o.receding_distance_m);
  if (inside.empty()) {
    *reason = "start lies outside the safe corridor";
    return false;
  }
  const double t_in = inside.back().first;
  if (t_in + kBranchScanStep_s > t1 && plan->safe_corridor[inside.back().second].contains(plan->exploratory.position(t1), 1e-6)) {
    plan->branch_time_s = t1;
    plan->committed = plan->exploratory;
    plan->backup_polytope = plan->safe_corridor[inside.back().second];
    return true;
  }
  // Branch points from the latest backwards (at most 9 tries, the start always last).
  const int n = static_cast<int>(inside.size());
  const int stride = std::max(1, n / 8);
  std::vector<int> candidates;
  for (int idx = n - 1; idx > 0; idx -= stride) candidates.push_back(idx);
  candidates.push_back(0);
  const FlyabilityRules rules = SuperRules(o);
  const std::optional<AttitudeLimits> attitude = SuperAttitudeLimits(o);
  for (int idx : candidates) {
    const double tb = inside[idx].first;
    const HPolytope& poly = plan->safe_corridor[inside[idx].second];
    State branch = plan->exploratory.state(tb);
    branch.t_s = tb;
    PiecewisePolynomial backup =
        BackupToRest(branch, poly, o.max_speed_mps, o.max_accel_mps2, o.max_jerk_mps3, 0.05, backend, attitude);
    if (work) *work += 1;
    if (backup.empty()) continue;
    PiecewisePolynomial committed = CommitAt(plan->exploratory, t0, tb, backup);
    // The pair is handed over as one trajectory: it keeps the caps as a whole.
    if (!CheckFlyable(committed, rules).ok()) continue;
    plan->branch_time_s = tb;
    plan->backup = backup;
    plan->backup_polytope = poly;
    plan->committed = std::move(committed);
    return true;
  }
  *reason = "no backup trajectory comes to rest in known-free space";
  return false;
}

// Steps 4 to 6 as SUPER's code does them (`joint_backup`; its generateBackupTrajectory,
// super_planner.cpp:827-1030): the exploratory trajectory is sampled from t0 every resolution /
// vmax seconds (samples within 0.8 cells of the last kept skipped) up to the first sample the
// vehicle does not see along a clear line of at most safe_corridor_length_m; seen to its end, it is
// committed whole. Otherwise the seed is the sample a robot radius before the unseen one, the one
// safe polytope is CIRI around the line from the start to the seed, te the last sample from the
// unseen one on that is still inside it, and SUPER's backup optimiser (backup_optimizer.hpp) picks
// ts in [t0, te], the duration and the rest point from SUPER's heuristic ts = max((t0 + te) / 2,
// te - |v(te)| / amax), rest point p(te). A backup that fails the hand-over checks fails the cycle,
// as SUPER's does. "Seen" and the polytope's obstacles follow the sensor (SafeCorridor). The
// optimiser runs SUPER's L-BFGS settings whatever SuperOptions::optimizer says
// (JointBackupSolverSettings: NLopt cannot solve these problems).
bool CommitWithJointBackup(const OccupancyMap& map, const SuperOptions& o, const CorridorOptions& co,
                           const State& start, SuperPlan* plan, std::string* reason, std::int64_t* work) {
  const PiecewisePolynomial& exp = plan->exploratory;
  const double t0 = start.t_s, t_end = exp.t_end();
  const double res = map.resolution(), r = o.robot_radius_m;
  const Vec3 from = start.p;
  // The obstacles that bound what is seen and the safe polytope: SafeObstacles.
  auto obstacles = [&](const Aabb& box) { return SafeObstacles(map, o, box); };
  auto seen = [&](const Vec3& to) {
    if ((to - from).norm() > o.safe_corridor_length_m) return false;
    if (o.safe_corridor_in_sight) return InSight(map, from, to);
    Aabb box;
    box.lo = from.cwiseMin(to).array() - (r + res);
    box.hi = from.cwiseMax(to).array() + (r + res);
    return SegmentClearOf(from, to, obstacles(box), r + 1e-3);
  };
  // The polytope's line starts at the vehicle, or (the escape search) where the path leaves the
  // inflated map (SUPER's shifted_sfc_start_pt_, super_planner.cpp:919); what is seen is seen from
  // the vehicle.
  auto polytope_along = [&](const Vec3& to, HPolytope* out, const Vec3& line_from) {
    const Aabb box = SeedBox(line_from, to, co);
    Aabb grown = box;
    grown.lo.array() -= r;
    grown.hi.array() += r;
    const PolytopeResult pr = BuildPolytope(line_from, to, obstacles(grown), box, co);
    if (pr.status != CorridorStatus::kSuccess) {
      *reason = std::string("backup polytope: ") + to_string(pr.status);
      return false;
    }
    *out = pr.polytope;
    return true;
  };
  auto commit_whole = [&]() {
    plan->branch_time_s = t_end;
    plan->committed = exp;
    // The polytope only describes the plan (traces): without one, none is recorded (an empty
    // HPolytope would contain every point).
    HPolytope poly;
    if (polytope_along(exp.position(t_end), &poly, from)) {
      plan->backup_polytope = poly;
      plan->safe_corridor = {poly};
    }
    return true;
  };
  if (t0 > t_end - 0.01) return commit_whole();
  const double dt = res / o.max_speed_mps;
  std::vector<std::pair<double, Vec3>> samples;
  Vec3 last = exp.position(t0);
  bool all_seen = true;
  double t_unseen = t0;
  for (double t = t0; t < t_end; t += dt) {
    const Vec3 p = exp.position(t);
    if ((p - last).norm() < 0.8 * res) continue;
    last = p;
    samples.push_back({t, p});
    if (!seen(p)) {
      all_seen = false;
      t_unseen = t;
      break;
    }
  }
  if (all_seen) return commit_whole();
  // The seed: a robot radius back from the unseen sample.
  const Vec3 unseen = samples.back().second;
  double t_seed = t_unseen;
  while (t_seed > t0) {
    t_seed -= dt;
    if ((exp.position(t_seed) - unseen).norm() > r) break;
  }
  t_seed = std::max(t0, t_seed);
  HPolytope poly;
  if (!polytope_along(exp.position(t_seed), &poly, plan->shifted_start.value_or(from))) return false;
  plan->safe_corridor = {poly};
  // te: the samples go on from the unseen one while the last of them is inside the polytope.
  double t = samples.back().first + dt;
  last = samples.back().second;
  while (poly.contains(samples.back().second, 1e-6) && t < t_end) {
    const Vec3 p = exp.position(t);
    if ((p - last).norm() >= 0.8 * res) {
      samples.push_back({t, p});
      last = p;
    }
    t += dt;
  }
  samples.pop_back();
  if (samples.empty() || !(samples.back().first > t0 + 1e-6)) {
    *reason = "no exploratory sample inside the backup polytope";
    return false;
  }
  const JointBackupProblem problem = SupersBackupProblem(exp, t0, samples.back().first, poly, o.max_accel_mps2);
  const JointBackupOptions bo = SuperJointBackupOptions(o);
  const JointBackupResult r_opt = OptimizeJointBackup(problem, bo);
  if (work) *work += 1;
  if (!r_opt.ok) {
    *reason = "backup optimisation failed (" + r_opt.message + ")";
    return false;
  }
  const PiecewisePolynomial& backup = r_opt.trajectory;
  // The hand-over checks of every backup, then the caps of exploratory + backup as one trajectory.
  const std::string refusal = BackupRefusal(backup, poly, backup.t_begin(), backup.duration(),
                                            DynamicLimits{o.max_speed_mps, o.max_accel_mps2}, bo.penalties.attitude,
                                            /*from_branch=*/o.free_durations);
  if (!refusal.empty()) {
    *reason = refusal;
    return false;
  }
  const double tb = r_opt.branch_s;
  PiecewisePolynomial committed = CommitAt(exp, t0, tb, backup);
  if (!CheckFlyable(committed, SuperRules(o)).ok()) {
    *reason = "exploratory + backup above the caps";
    return false;
  }
  plan->branch_time_s = tb;
  plan->backup = backup;
  plan->backup_polytope = poly;
  plan->committed = std::move(committed);
  return true;
}

}  // namespace

std::optional<SuperPlan> SuperPlanner::plan_once(const State& start, const Vec3& goal, const Aabb& bounds,
                                                 std::string* why, std::int64_t* work) const {
  std::string reason = "no map yet";
  auto fail = [&]() {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!map_) return fail();
  const OccupancyMap& map = *map_;
  const CorridorOptions co = SuperCorridorOptions(options_, bounds);
  SuperPlan plan;
  if (options_.reuse_guide_path && last_plan_)
    plan.guide = GuidePrefix(map, options_, start, bounds, last_plan_->committed);
  if (!SearchPath(map, options_, start, goal, plan.guide, bounds, map_version_, &astar_workspace_, &search_memo_, &plan.path,
                  &reason, work)) return fail();
  if (!ExploratoryCorridor(map, co, options_.escape_search, &plan.path, &plan.exploratory_corridor, &plan.shifted_start,
                           &reason))
    return fail();
  const bool exploratory_ok =
      options_.free_durations
          ? SupersExploratory(options_, map.resolution(), start, plan.path, &plan.exploratory_corridor, &plan.exploratory,
                              &reason, work)
          : ExploratoryTrajectory(options_, backend_, start, plan.path, plan.exploratory_corridor, &plan.exploratory,
                                  &reason, work);
  if (!exploratory_ok)
    return fail();
  if (options_.joint_backup) {
    if (!CommitWithJointBackup(map, options_, co, start, &plan, &reason, work)) return fail();
    return plan;
  }
  plan.safe_corridor = SafeCorridor(map, options_, co, plan.path);
  if (plan.safe_corridor.empty()) {
    reason = "no known-free polytope at the start";
    return fail();
  }
  if (!CommitWithBackup(options_, backend_, start.t_s, &plan, &reason, work)) return fail();
  return plan;
}

PlanResult SuperPlanner::plan(const PlanRequest& request) {
  PlanResult result;
  auto enter = [&](PlannerMode m) {
    if (m != mode_) result.mode_switches.push_back(m);
    mode_ = m;
  };
  if (mode_ == PlannerMode::kIdle) enter(PlannerMode::kInitial);
  // Fuse the newest scan once.
  if (!request.cloud.points.empty() && request.cloud.stamp_s > last_stamp_s_) {
    const double age = std::max(0.0, request.t_now_s - request.cloud.stamp_s);
    const Vec3 origin = request.measured.p - request.measured.v * age + Vec3(0, 0, options_.sensor_mount_height_m);
    integrate(request.cloud, origin, request.bounds);
    // The body volume and the lidar's blind cone right around it (below the lowest beam, down to
    // body level: mount height x tan(90 deg - elevation half-span)) hold no obstacle while the
    // vehicle is there; without this the vehicle would sit in unknown space forever.
    double self_r = options_.robot_radius_m;
    if (options_.no_return.enabled)
      self_r = std::max(self_r, options_.sensor_mount_height_m *
                                    std::tan(kPi / 2 - options_.no_return.elevation_half_deg * kPi / 180.0));
    map_->clear_sphere(request.measured.p - request.measured.v * age, self_r);
    ++map_version_;
    last_stamp_s_ = request.cloud.stamp_s;
  }
  if ((request.measured.p - request.goal).norm() < options_.goal_reached_m && request.measured.v.norm() < 0.2) {
    enter(PlannerMode::kGoalReached);
    result.status = PlanStatus::kKeepTrajectory;
    result.mode = mode_;
    return result;
  }
  if (!map_) {
    // No scan yet: a map over the volume with nothing seen (everything unknown).
    integrate(PointCloud{}, request.measured.p + Vec3(0, 0, options_.sensor_mount_height_m), request.bounds);
  }
  std::string why;
  std::optional<SuperPlan> plan = plan_once(request.start, request.goal, request.bounds, &why, &result.work);
  if (plan) {
    result.status = PlanStatus::kNewTrajectory;
    result.trajectory = plan->committed;
    for (const Vec3& p : plan->path) result.path.push_back({p, 0.0});
    result.corridor = plan->exploratory_corridor;
    HPolytope bp = plan->backup_polytope;
    bp.t_begin_s = plan->branch_time_s;
    if (bp.num_faces() > 0) result.corridor.push_back(bp);
    result.message = plan->branch_time_s < plan->exploratory.t_end() ? "exploratory + backup" : "exploratory (known-free)";
    last_plan_ = std::move(plan);
    enter(PlannerMode::kIncremental);
  } else {
    result.status = PlanStatus::kNoSolution;
    result.message = why;
    // Flying past the branch point means flying the backup.
    if (last_plan_ && request.t_now_s >= last_plan_->branch_time_s) {
      enter(request.t_now_s >= last_plan_->committed.t_end() ? PlannerMode::kHover : PlannerMode::kBackup);
    }
  }
  result.mode = mode_;
  return result;
}

}  // namespace spot::super
