#include "spot/sim/quadrotor.hpp"

#include <algorithm>
#include <cmath>

namespace spot::sim {

double QuadrotorParams::hover_rpm() const { return std::sqrt(weight_n() / (4.0 * kf)); }

double QuadrotorParams::max_rpm() const {
  return std::sqrt(thrust_to_weight * weight_n() / (4.0 * kf));
}

QuadrotorParams Cf2xStockParams() {
  QuadrotorParams p;
  p.thrust_to_weight = 2.25;
  p.collision_radius_m = 0.06;
  p.collision_height_m = 0.025;
  return p;
}

QuadrotorParams MantisParams() { return QuadrotorParams{}; }

Rpm4 ClampRpm(const QuadrotorParams& params, const Rpm4& rpm) {
  const double hi = params.max_rpm();
  Rpm4 out;
  for (int i = 0; i < 4; ++i) out[i] = std::clamp(std::isfinite(rpm[i]) ? rpm[i] : 0.0, 0.0, hi);
  return out;
}

BodyWrench ComputeWrench(const QuadrotorParams& params, const RigidBodyState& state, const Rpm4& rpm) {
  BodyWrench w;
  const Mat3 R = state.q.toRotationMatrix();
  double rotor_sum_rad_s = 0.0;
  // Ground effect only while roughly upright (gym-pybullet-drones: |roll|, |pitch| < pi/2); the
  // body z axis pointing up is the same condition without Euler angles.
  const bool upright = R(2, 2) > 0.0;
  for (int i = 0; i < 4; ++i) {
    const double w2 = rpm[i] * rpm[i];
    double f = params.kf * w2;
    if (params.ground_effect && upright) {
      const Vec3 rotor_world = state.p + R * Vec3(params.rotor_xy_m[i].x(), params.rotor_xy_m[i].y(), 0.0);
      const double h = std::max(rotor_world.z() - params.ground_z_m, params.ground_effect_clip_m);
      const double ratio = params.prop_radius_m / (4.0 * h);
      f += params.kf * w2 * params.ground_effect_coeff * ratio * ratio;
    }
    w.force_body.z() += f;
    // r x (0, 0, f) = (y f, -x f, 0).
    w.torque_body.x() += params.rotor_xy_m[i].y() * f;
    w.torque_body.y() -= params.rotor_xy_m[i].x() * f;
    rotor_sum_rad_s += rpm[i] * 2.0 * M_PI / 60.0;
  }
  w.torque_body.z() = params.km * (-rpm[0] * rpm[0] + rpm[1] * rpm[1] - rpm[2] * rpm[2] + rpm[3] * rpm[3]);
  if (params.drag) {
    // Body-frame drag: -sum(w) diag(k) R^T v (BaseAviary._drag applies it in the link frame).
    const Vec3 v_body = R.transpose() * state.v;
    w.force_body -= rotor_sum_rad_s * params.drag_coeff.cwiseProduct(v_body);
  }
  return w;
}

namespace {

// Time derivative of the rigid-body state (p, v, q, w) packed in a small struct.
struct Deriv {
  Vec3 dp, dv;
  Eigen::Vector4d dq;  // (w, x, y, z)
  Vec3 dw;
};

Deriv Derivative(const QuadrotorParams& params, const RigidBodyState& s, const Rpm4& rpm) {
  const BodyWrench wr = ComputeWrench(params, s, rpm);
  Deriv d;
  d.dp = s.v;
  d.dv = s.q.toRotationMatrix() * wr.force_body / params.mass_kg - Vec3(0, 0, params.gravity_mps2);
  // q_dot = 0.5 q (x) (0, w).
  const Quat omega(0.0, s.w_body.x(), s.w_body.y(), s.w_body.z());
  const Quat qd = s.q * omega;
  d.dq = 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z());
  const Vec3& I = params.inertia_kgm2;
  const Vec3 Iw = I.cwiseProduct(s.w_body);
  d.dw = (wr.torque_body - s.w_body.cross(Iw)).cwiseQuotient(I);
  return d;
}

RigidBodyState Advance(const RigidBodyState& s, const Deriv& d, double h) {
  RigidBodyState o = s;
  o.p = s.p + h * d.dp;
  o.v = s.v + h * d.dv;
  o.q = Quat(s.q.w() + h * d.dq[0], s.q.x() + h * d.dq[1], s.q.y() + h * d.dq[2], s.q.z() + h * d.dq[3]);
  o.q.normalize();
  o.w_body = s.w_body + h * d.dw;
  return o;
}

}  // namespace

void StepQuadrotor(const QuadrotorParams& params, const Rpm4& rpm_cmd, double dt_s, RigidBodyState* state) {
  const Rpm4 rpm = ClampRpm(params, rpm_cmd);
  const RigidBodyState& s0 = *state;
  const Deriv k1 = Derivative(params, s0, rpm);
  const Deriv k2 = Derivative(params, Advance(s0, k1, 0.5 * dt_s), rpm);
  const Deriv k3 = Derivative(params, Advance(s0, k2, 0.5 * dt_s), rpm);
  const Deriv k4 = Derivative(params, Advance(s0, k3, dt_s), rpm);
  Deriv sum;
  sum.dp = (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp) / 6.0;
  sum.dv = (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv) / 6.0;
  sum.dq = (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq) / 6.0;
  sum.dw = (k1.dw + 2.0 * k2.dw + 2.0 * k3.dw + k4.dw) / 6.0;
  RigidBodyState out = Advance(s0, sum, dt_s);
  out.t_s = s0.t_s + dt_s;
  out.rpm = rpm;
  *state = out;
}

double TiltAngle(const Quat& q) {
  const double c = std::clamp(q.toRotationMatrix()(2, 2), -1.0, 1.0);
  return std::acos(c);
}

}  // namespace spot::sim
