#include "spot/loop/failure_cause.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "spot/sim/world.hpp"

namespace spot::loop {

using bench::FailureCause;

namespace {

template <typename... Args>
std::string Fmt(const char* fmt, Args... args) {
  char buf[240];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// Clearance of the vehicle cylinder at p from a vertical cylinder of radius r whose axis is at c
// (horizontal surface distance minus the vehicle radius; the obstacles span the flight heights).
double ClearanceFromAxis(const Vec3& p, const Vec2& c, double r, double vehicle_radius_m) {
  return (p.head<2>() - c).norm() - r - vehicle_radius_m;
}

}  // namespace

Attribution AttributeCollision(const CollisionEvidence& e) {
  Attribution a;
  if (!e.have_reference || !e.world) {
    a.cause = FailureCause::kPlanner;
    a.evidence = "cause planner: no reference flown";
    return a;
  }
  if (e.ground || e.obstacle < 0 || e.obstacle >= static_cast<int>(e.world->cylinders.size())) {
    const double above = e.reference_p.z() - 0.5 * e.vehicle_height_m - e.ground_z_m;
    a.cause = above > 0.0 ? FailureCause::kTracking : FailureCause::kPlanner;
    a.evidence = Fmt("cause %s: the reference was %.2f m above the ground at t=%.2f", bench::to_string(a.cause), above,
                     e.t_s);
    return a;
  }
  const CylinderDef& cyl = e.world->cylinders[static_cast<std::size_t>(e.obstacle)];
  const double true_clear = sim::VehicleCylinderClearance(e.reference_p, e.vehicle_radius_m, e.vehicle_height_m, cyl,
                                                          e.world->arena, e.t_s);
  const std::string who = "obstacle " + std::to_string(e.obstacle);
  if (true_clear > 0.0) {
    a.cause = FailureCause::kTracking;
    a.evidence = Fmt("cause tracking: the reference was %.2f m clear of %s at t=%.2f, the body was not", true_clear,
                     who.c_str(), e.t_s);
    return a;
  }
  const bool is_static = cyl.velocity_xy.squaredNorm() == 0.0;
  // Was the obstacle perceived at the last plan?
  const TrackedObstacle* box = nullptr;
  if (e.boxes)
    for (const TrackedObstacle& b : *e.boxes)
      if (b.id == e.obstacle) box = &b;
  if (is_static) {
    bool seen = false;
    if (e.cloud) {
      const Vec2 c = CylinderCenterAt(cyl, e.world->arena, e.t_plan_s);
      for (const Vec3& q : e.cloud->points)
        if ((q.head<2>() - c).norm() < cyl.radius_m + 0.15 && q.z() <= cyl.height_m) seen = true;
    }
    if (!seen) {
      a.cause = FailureCause::kPerception;
      a.evidence = "cause perception: " + who + Fmt(" (static) had no point in the cloud of the last plan (t=%.2f); hit at t=%.2f", e.t_plan_s, e.t_s);
      return a;
    }
    a.cause = FailureCause::kPlanner;
    a.evidence = "cause planner: the reference came within the vehicle radius of " + who +
                 Fmt(" (static, in the cloud) at t=%.2f (clearance %.2f m)", e.t_s, true_clear);
    return a;
  }
  if (!box) {
    a.cause = FailureCause::kPerception;
    a.evidence = "cause perception: " + who + Fmt(" was not tracked at the last plan (t=%.2f); hit at t=%.2f", e.t_plan_s, e.t_s);
    return a;
  }
  // The motion the tracker reported: the box centre at its velocity since the scan it was measured
  // at (not since the plan: the box is that scan's, up to a scan period older).
  const Vec3 predicted = box->center + (e.t_s - e.t_scan_s) * box->velocity;
  const double predicted_clear = ClearanceFromAxis(e.reference_p, predicted.head<2>(), cyl.radius_m, e.vehicle_radius_m);
  if (predicted_clear > 0.0) {
    a.cause = FailureCause::kPrediction;
    a.evidence = Fmt("cause prediction: the reference was %.2f m clear of %s's motion as tracked at the scan of t=%.2f (last plan t=%.2f), %.2f m into the true one at t=%.2f",
                     predicted_clear, who.c_str(), e.t_scan_s, e.t_plan_s, -true_clear, e.t_s);
    return a;
  }
  a.cause = FailureCause::kPlanner;
  a.evidence = "cause planner: the reference came within the vehicle radius of " + who +
               Fmt("'s tracked motion at t=%.2f (%.2f m, true %.2f m)", e.t_s, predicted_clear, true_clear);
  return a;
}

}  // namespace spot::loop
