#include "spot/sim/world.hpp"

#include <algorithm>
#include <cmath>

#include "bullet_scene.hpp"
#include "spot/core/point_cloud.hpp"

namespace spot::sim {

namespace detail {

BulletScene::~BulletScene() {
  // Bodies must leave the world before the world (and its broadphase) goes away.
  if (world) {
    if (vehicle) world->removeRigidBody(vehicle.get());
    for (auto& o : obstacles) world->removeRigidBody(o.get());
    if (ground) world->removeRigidBody(ground.get());
  }
}

}  // namespace detail

namespace {

// Convex margin of the cylinders [m]. Bullet rounds convex edges by the margin; the default 0.04 m
// would bias contacts and ray hits at the rims, so it is kept at a millimetre.
constexpr double kCylinderMargin_m = 1e-3;

btVector3 ToBt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 FromBt(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

std::unique_ptr<btRigidBody> MakeKinematic(btCollisionShape* shape, int user_index) {
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape, btVector3(0, 0, 0));
  auto body = std::make_unique<btRigidBody>(info);
  body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                          btCollisionObject::CF_NO_CONTACT_RESPONSE);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setUserIndex(user_index);
  return body;
}

}  // namespace

const char* to_string(ContactKind k) {
  switch (k) {
    case ContactKind::kNone: return "none";
    case ContactKind::kDynamic: return "dynamic";
    case ContactKind::kStatic: return "static";
    case ContactKind::kGround: return "ground";
  }
  return "unknown";
}

World::World(const WorldModel& model, const RigidBodyState& initial)
    : model_(model), vehicle_(initial), scene_(std::make_unique<detail::BulletScene>()) {
  auto& s = *scene_;
  s.config = std::make_unique<btDefaultCollisionConfiguration>();
  s.dispatcher = std::make_unique<btCollisionDispatcher>(s.config.get());
  s.broadphase = std::make_unique<btDbvtBroadphase>();
  s.solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  s.world = std::make_unique<btDiscreteDynamicsWorld>(s.dispatcher.get(), s.broadphase.get(), s.solver.get(),
                                                      s.config.get());
  s.world->setGravity(btVector3(0, 0, -model_.vehicle.gravity_mps2));

  s.ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), model_.ground_plane_z_m);
  {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, s.ground_shape.get(), btVector3(0, 0, 0));
    s.ground = std::make_unique<btRigidBody>(info);
    s.ground->setUserIndex(kLabelGround);
    s.world->addRigidBody(s.ground.get(), detail::kGroupGround, detail::kGroupVehicle);
  }
  for (std::size_t i = 0; i < model_.world.cylinders.size(); ++i) {
    const CylinderDef& c = model_.world.cylinders[i];
    auto shape = std::make_unique<btCylinderShapeZ>(btVector3(c.radius_m, c.radius_m, 0.5 * c.height_m));
    shape->setMargin(kCylinderMargin_m);
    auto body = MakeKinematic(shape.get(), static_cast<int>(i));
    s.world->addRigidBody(body.get(), detail::kGroupObstacle, detail::kGroupVehicle);
    s.obstacle_shapes.push_back(std::move(shape));
    s.obstacles.push_back(std::move(body));
  }
  const QuadrotorParams& q = model_.vehicle;
  s.vehicle_shape = std::make_unique<btCylinderShapeZ>(
      btVector3(q.collision_radius_m, q.collision_radius_m, 0.5 * q.collision_height_m));
  s.vehicle_shape->setMargin(std::min(kCylinderMargin_m, 0.25 * q.collision_height_m));
  s.vehicle = MakeKinematic(s.vehicle_shape.get(), detail::kVehicleUserIndex);
  s.world->addRigidBody(s.vehicle.get(), detail::kGroupVehicle, detail::kGroupObstacle | detail::kGroupGround);

  place_obstacles(vehicle_.t_s);
  place_vehicle();
  s.world->performDiscreteCollisionDetection();
  collect_contacts();
}

World::~World() = default;

void World::place_obstacles(double t_s) {
  for (std::size_t i = 0; i < model_.world.cylinders.size(); ++i) {
    const CylinderDef& c = model_.world.cylinders[i];
    const Vec2 xy = CylinderCenterAt(c, model_.world.arena, t_s);
    btTransform tf;
    tf.setIdentity();
    tf.setOrigin(btVector3(xy.x(), xy.y(), 0.5 * c.height_m));
    scene_->obstacles[i]->setWorldTransform(tf);
  }
}

void World::place_vehicle() {
  btTransform tf;
  tf.setOrigin(ToBt(vehicle_.p));
  tf.setRotation(btQuaternion(vehicle_.q.x(), vehicle_.q.y(), vehicle_.q.z(), vehicle_.q.w()));
  scene_->vehicle->setWorldTransform(tf);
}

void World::step(const Rpm4& rpm) {
  const double dt = dt_s();
  StepQuadrotor(model_.vehicle, rpm, dt, &vehicle_);
  place_obstacles(vehicle_.t_s);
  place_vehicle();
  // Fixed step, no sub-stepping or interpolation: Bullet records the kinematic velocities from the
  // transform change and runs broadphase plus narrowphase on the poses at the end of the step.
  scene_->world->stepSimulation(dt, 0, dt);
  collect_contacts();
}

void World::set_vehicle(const RigidBodyState& s) {
  vehicle_ = s;
  place_obstacles(vehicle_.t_s);
  place_vehicle();
  scene_->world->performDiscreteCollisionDetection();
  collect_contacts();
}

void World::collect_contacts() {
  contacts_.clear();
  btDispatcher* d = scene_->world->getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* man = d->getManifoldByIndexInternal(m);
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    const btCollisionObject* other = nullptr;
    if (a == scene_->vehicle.get()) other = b;
    else if (b == scene_->vehicle.get()) other = a;
    if (!other) continue;
    double depth = -1.0;
    for (int k = 0; k < man->getNumContacts(); ++k) {
      const double dist = man->getContactPoint(k).getDistance();
      if (dist <= 0.0) depth = std::max(depth, -dist);
    }
    if (depth < 0.0) continue;
    Contact c;
    c.obstacle = other->getUserIndex();
    c.depth_m = depth;
    if (c.obstacle == kLabelGround) {
      c.kind = ContactKind::kGround;
    } else {
      const CylinderDef& cyl = model_.world.cylinders[static_cast<std::size_t>(c.obstacle)];
      c.kind = cyl.velocity_xy.squaredNorm() > 0.0 ? ContactKind::kDynamic : ContactKind::kStatic;
    }
    contacts_.push_back(c);
  }
  // Sort for a deterministic order whatever the manifold pool does.
  std::sort(contacts_.begin(), contacts_.end(), [](const Contact& x, const Contact& y) { return x.obstacle < y.obstacle; });
  if (vehicle_.p.z() < model_.ground_contact_z_m) {
    const bool have_ground =
        std::any_of(contacts_.begin(), contacts_.end(), [](const Contact& c) { return c.kind == ContactKind::kGround; });
    if (!have_ground) contacts_.push_back(Contact{ContactKind::kGround, kLabelGround, 0.0});
  }
}

Vec2 World::obstacle_center_bullet(int i) const {
  const btVector3 o = scene_->obstacles[static_cast<std::size_t>(i)]->getWorldTransform().getOrigin();
  return Vec2(o.x(), o.y());
}

Vec2 World::obstacle_velocity(int i) const {
  return CylinderVelocityAt(model_.world.cylinders[static_cast<std::size_t>(i)], model_.world.arena, vehicle_.t_s);
}

RayHit World::cast_ray(const Vec3& from, const Vec3& to) const {
  btCollisionWorld::ClosestRayResultCallback cb(ToBt(from), ToBt(to));
  cb.m_collisionFilterGroup = detail::kGroupVehicle;
  cb.m_collisionFilterMask = detail::kGroupObstacle | detail::kGroupGround;
  scene_->world->rayTest(ToBt(from), ToBt(to), cb);
  RayHit h;
  if (!cb.hasHit()) return h;
  h.hit = true;
  h.point = FromBt(cb.m_hitPointWorld);
  h.distance_m = cb.m_closestHitFraction * (to - from).norm();
  h.label = cb.m_collisionObject->getUserIndex();
  return h;
}

double VehicleCylinderClearance(const Vec3& p, double radius_m, double height_m, const CylinderDef& c,
                                const Aabb& arena, double t_s) {
  const Vec2 centre = CylinderCenterAt(c, arena, t_s);
  const double d_h = (p.head<2>() - centre).norm() - radius_m - c.radius_m;
  const double z_lo = p.z() - 0.5 * height_m, z_hi = p.z() + 0.5 * height_m;
  const double d_v = std::max(z_lo - c.height_m, 0.0 - z_hi);
  if (d_h <= 0.0 && d_v <= 0.0) return std::max(d_h, d_v);
  const double a = std::max(d_h, 0.0), b = std::max(d_v, 0.0);
  return std::sqrt(a * a + b * b);
}

double VehicleCylinderClearance(const RigidBodyState& s, double radius_m, double height_m, const CylinderDef& c,
                                const Aabb& arena, double t_s, double exact_below) {
  const Vec2 centre = CylinderCenterAt(c, arena, t_s);
  const Vec3 u = s.q.toRotationMatrix().col(2);
  const Vec2 d = centre - s.p.head<2>();
  // Separation along the horizontal unit direction at angle th (a lower bound of the signed
  // distance for every th; its maximum is the signed distance).
  const auto along = [&](double th) {
    const double wx = std::cos(th), wy = std::sin(th);
    const double uw = u.x() * wx + u.y() * wy;
    return wx * d.x() + wy * d.y() - c.radius_m - radius_m * std::sqrt(std::max(0.0, 1.0 - uw * uw)) -
           0.5 * height_m * std::abs(uw);
  };
  const double th0 = d.squaredNorm() > 0.0 ? std::atan2(d.y(), d.x()) : 0.0;
  double d_h = along(th0);
  const double uz = std::abs(u.z());
  const double half_z = 0.5 * height_m * uz + radius_m * std::sqrt(std::max(0.0, 1.0 - uz * uz));
  const double d_v = std::max(s.p.z() - half_z - c.height_m, 0.0 - (s.p.z() + half_z));
  const auto combine = [&](double dh) {
    if (dh <= 0.0 && d_v <= 0.0) return std::max(dh, d_v);
    const double a = std::max(dh, 0.0), b = std::max(d_v, 0.0);
    return std::sqrt(a * a + b * b);
  };
  if (!(combine(d_h) < exact_below)) return combine(d_h);
  // A scan of the half circle facing the obstacle, then golden section around the best sample.
  constexpr int kScan = 16;
  constexpr double kHalf = 1.5707963267948966;
  const double step = 2.0 * kHalf / kScan;
  double best_th = th0;
  for (int k = 0; k <= kScan; ++k) {
    const double th = th0 - kHalf + step * k;
    const double v = along(th);
    if (v > d_h) { d_h = v; best_th = th; }
  }
  constexpr double kInvPhi = 0.6180339887498949;
  double a = best_th - step, b = best_th + step;
  double x1 = b - kInvPhi * (b - a), x2 = a + kInvPhi * (b - a);
  double f1 = along(x1), f2 = along(x2);
  for (int it = 0; it < 40 && b - a > 1e-9; ++it) {
    if (f1 >= f2) {
      b = x2; x2 = x1; f2 = f1; x1 = b - kInvPhi * (b - a); f1 = along(x1);
    } else {
      a = x1; x1 = x2; f1 = f2; x2 = a + kInvPhi * (b - a); f2 = along(x2);
    }
  }
  d_h = std::max({d_h, f1, f2});
  return combine(d_h);
}

double VehicleGroundClearance(const RigidBodyState& s, double radius_m, double height_m, double ground_z_m) {
  // Lowest point of a cylinder with axis u: centre - (h/2)|u_z| - r sqrt(1 - u_z^2).
  const double uz = std::abs(s.q.toRotationMatrix()(2, 2));
  return s.p.z() - 0.5 * height_m * uz - radius_m * std::sqrt(std::max(0.0, 1.0 - uz * uz)) - ground_z_m;
}

}  // namespace spot::sim
