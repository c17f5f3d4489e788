// The simulated world: a Bullet (double precision) collision world holding the ground plane, the
// kinematic obstacle cylinders and the vehicle's collision cylinder, stepped at a fixed rate.
//
// Model (immutable after construction): WorldModel. State (mutable): the vehicle's RigidBodyState
// and the clock. Obstacles follow spot::CylinderCenterAt exactly (spot/world/world_def.hpp);
// they are placed in the Bullet world at every step as kinematic bodies. The vehicle's 6-DoF
// dynamics are integrated by StepQuadrotor (RK4, CF2X inertia) and its collision cylinder is moved
// to the new pose before Bullet's collision detection runs, so contacts refer to the state at the
// end of the step. Bullet headers stay inside sim/src.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "spot/sim/quadrotor.hpp"
#include "spot/world/world_def.hpp"

namespace spot::sim {

namespace detail {
struct BulletScene;
}

// Everything fixed about one simulated world.
struct WorldModel {
  // Arena and obstacles (t = 0 state; motion is closed form).
  WorldDef world;
  // Vehicle constants (its collision cylinder included).
  QuadrotorParams vehicle;
  // Physics rate [Hz].
  double physics_hz = 240.0;
  // Height of the ground plane [m].
  double ground_plane_z_m = 0.0;
  // Below this height of the centre the vehicle counts as hitting the ground [m] (scenario: 0.1).
  double ground_contact_z_m = 0.1;
};

// What the vehicle's collision shape touches.
enum class ContactKind { kNone, kDynamic, kStatic, kGround };
// Lower-case name (none, dynamic, static, ground).
const char* to_string(ContactKind k);

// One contact of the vehicle after a step.
struct Contact {
  // Kind of the other body.
  ContactKind kind = ContactKind::kNone;
  // Obstacle index, or kLabelGround.
  int obstacle = -1;
  // Penetration depth [m] (>= 0; 0 for the z threshold rule).
  double depth_m = 0.0;
};

// A closest-hit ray query result.
struct RayHit {
  // True when the segment hit something.
  bool hit = false;
  // Hit point, world frame [m].
  Vec3 point = Vec3::Zero();
  // Distance from the ray origin [m].
  double distance_m = 0.0;
  // Obstacle index or kLabelGround.
  int label = -1;
};

// The Bullet world and the vehicle in it. Not copyable; one per trial.
class World {
 public:
  // Build the Bullet scene and place the vehicle at `initial` (its t_s is the start time).
  World(const WorldModel& model, const RigidBodyState& initial);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // The model this world was built from.
  const WorldModel& model() const { return model_; }
  // Vehicle state now.
  const RigidBodyState& vehicle() const { return vehicle_; }
  // Simulation time now [s].
  double time_s() const { return vehicle_.t_s; }
  // Physics step [s].
  double dt_s() const { return 1.0 / model_.physics_hz; }
  // Number of obstacles.
  int num_obstacles() const { return static_cast<int>(model_.world.cylinders.size()); }

  // One physics step with the rotor speeds held: integrate the vehicle, move the obstacles to the
  // new time, run Bullet's collision detection and collect the vehicle's contacts.
  void step(const Rpm4& rpm);
  // Contacts found by the last step (empty when none), plus the z < ground_contact_z_m rule.
  const std::vector<Contact>& contacts() const { return contacts_; }
  // Overwrite the vehicle state (tests); obstacles are re-placed at its time.
  void set_vehicle(const RigidBodyState& s);

  // Obstacle i's centre (x, y) as placed in the Bullet world [m].
  Vec2 obstacle_center_bullet(int i) const;
  // Obstacle i's velocity (x, y) from the closed form at the current time [m/s].
  Vec2 obstacle_velocity(int i) const;
  // Closest hit of the segment from -> to against obstacles and ground (Bullet ray test).
  RayHit cast_ray(const Vec3& from, const Vec3& to) const;

  // Bullet internals, for the sensors in sim/src.
  const detail::BulletScene& scene() const { return *scene_; }

 private:
  void place_obstacles(double t_s);
  void place_vehicle();
  void collect_contacts();

  WorldModel model_;
  RigidBodyState vehicle_;
  std::unique_ptr<detail::BulletScene> scene_;
  std::vector<Contact> contacts_;
};

// Exact clearance between the vehicle's collision cylinder (centre p, taken upright) and the
// surface of cylinder c at time t (negative: penetration) [m]; closed form for two vertical
// cylinders. Tilt changes the truth by at most r (1 - cos tilt) + (h / 2) sin tilt.
double VehicleCylinderClearance(const Vec3& p, double radius_m, double height_m, const CylinderDef& c,
                                const Aabb& arena, double t_s);
// The same clearance for the body at its attitude s.q (the body the contact test uses): the
// horizontal separation is the signed distance between the obstacle's disc and the projection of
// the tilted vehicle cylinder, max over horizontal unit w of w.(c - p) - R - h(w), with the
// cylinder's support h(w) = r sqrt(1 - (u.w)^2) + (h / 2)|u.w| (u the body axis), searched over
// the half circle facing the obstacle (a scan, then golden section: to about 1e-9 rad); the vertical
// extent is the tilted cylinder's. Upright (u = z) it equals the closed form above. When the
// bound along w = (c - p) / |c - p| alone (a lower bound of the result) is at least
// `exact_below`, that bound is returned without the search (a caller after a minimum passes its
// running minimum). [m]
double VehicleCylinderClearance(const RigidBodyState& s, double radius_m, double height_m, const CylinderDef& c,
                                const Aabb& arena, double t_s,
                                double exact_below = std::numeric_limits<double>::infinity());
// Height of the lowest point of the (tilted) vehicle cylinder above the plane z = ground_z [m].
double VehicleGroundClearance(const RigidBodyState& s, double radius_m, double height_m, double ground_z_m);

}  // namespace spot::sim
