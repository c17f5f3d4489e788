#include "spot/sim/controller.hpp"

#include <algorithm>
#include <cmath>

namespace spot::sim {

namespace {

double WrapPi(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

}  // namespace

Vec3 RollPitchYaw(const Quat& q) {
  const Mat3 R = q.toRotationMatrix();
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Vec3(roll, pitch, yaw);
}

DslPidController::DslPidController(const QuadrotorParams& params, const DslPidGains& gains)
    : params_(params), gains_(gains) {}

void DslPidController::reset() {
  integral_pos_e_.setZero();
  integral_rot_e_.setZero();
  last_rpy_.setZero();
  last_pos_e_.setZero();
}

Rpm4 DslPidController::compute(const RigidBodyState& s, const TrackingReference& ref, double dt_s) {
  const Mat3 R = s.q.toRotationMatrix();
  // --- Position loop: desired thrust vector [N].
  const Vec3 pos_e = ref.p - s.p;
  const Vec3 vel_e = ref.v - s.v;
  last_pos_e_ = pos_e;
  integral_pos_e_ += pos_e * dt_s;
  for (int k = 0; k < 2; ++k)
    integral_pos_e_[k] = std::clamp(integral_pos_e_[k], -gains_.i_clip_xy, gains_.i_clip_xy);
  integral_pos_e_.z() = std::clamp(integral_pos_e_.z(), -gains_.i_clip_z, gains_.i_clip_z);
  Vec3 target_thrust = gains_.p_force.cwiseProduct(pos_e) + gains_.i_force.cwiseProduct(integral_pos_e_) +
                       gains_.d_force.cwiseProduct(vel_e) + Vec3(0, 0, params_.weight_n());
  // DSLPIDControl has no feed-forward; the brief (and any trajectory tracker worth its name) adds
  // m a_ref so that a planned acceleration is not left to the PID to discover.
  if (gains_.acceleration_feedforward) target_thrust += params_.mass_kg * ref.a;
  const double scalar_thrust = std::max(0.0, target_thrust.dot(R.col(2)));
  const double thrust_pwm =
      (std::sqrt(scalar_thrust / (4.0 * params_.kf)) - gains_.pwm_to_rpm_const) / gains_.pwm_to_rpm_scale;

  // Desired attitude: body z along the thrust vector, heading from the reference yaw.
  const double tn = target_thrust.norm();
  const Vec3 z_d = tn > 1e-9 ? Vec3(target_thrust / tn) : Vec3(0, 0, 1);
  const Vec3 x_c(std::cos(ref.yaw_rad), std::sin(ref.yaw_rad), 0.0);
  Vec3 y_d = z_d.cross(x_c);
  if (y_d.norm() < 1e-9) y_d = z_d.cross(Vec3(0, 1, 0));  // thrust horizontal along heading
  y_d.normalize();
  const Vec3 x_d = y_d.cross(z_d);
  Mat3 Rd;
  Rd.col(0) = x_d;
  Rd.col(1) = y_d;
  Rd.col(2) = z_d;

  // --- Attitude loop (PWM units).
  const Vec3 rpy = RollPitchYaw(s.q);
  const Mat3 E = Rd.transpose() * R - R.transpose() * Rd;
  const Vec3 rot_e(E(2, 1), E(0, 2), E(1, 0));
  Vec3 drpy = rpy - last_rpy_;
  drpy.z() = WrapPi(drpy.z());  // DSLPID differences raw Euler angles; wrap so a yaw of pi is no spike
  const Vec3 rpy_rates_e = -drpy / dt_s;  // target body rates are zero
  last_rpy_ = rpy;
  integral_rot_e_ -= rot_e * dt_s;
  for (int k = 0; k < 3; ++k) integral_rot_e_[k] = std::clamp(integral_rot_e_[k], -gains_.i_rot_clip_z, gains_.i_rot_clip_z);
  for (int k = 0; k < 2; ++k) integral_rot_e_[k] = std::clamp(integral_rot_e_[k], -gains_.i_rot_clip_xy, gains_.i_rot_clip_xy);
  Vec3 torque = -gains_.p_torque.cwiseProduct(rot_e) + gains_.d_torque.cwiseProduct(rpy_rates_e) +
                gains_.i_torque.cwiseProduct(integral_rot_e_);
  for (int k = 0; k < 3; ++k) torque[k] = std::clamp(torque[k], -gains_.torque_clip_pwm, gains_.torque_clip_pwm);

  // --- CF2X X mixer (rows: rotors; columns: roll, pitch, yaw torque).
  static constexpr double kMixer[4][3] = {{-0.5, -0.5, -1.0}, {-0.5, 0.5, 1.0}, {0.5, 0.5, -1.0}, {0.5, -0.5, 1.0}};
  Rpm4 rpm;
  for (int i = 0; i < 4; ++i) {
    double pwm = thrust_pwm + kMixer[i][0] * torque.x() + kMixer[i][1] * torque.y() + kMixer[i][2] * torque.z();
    pwm = std::clamp(pwm, gains_.pwm_min, gains_.pwm_max);
    rpm[i] = gains_.pwm_to_rpm_scale * pwm + gains_.pwm_to_rpm_const;
  }
  return rpm;
}

}  // namespace spot::sim
