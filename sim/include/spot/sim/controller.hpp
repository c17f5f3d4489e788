// Trajectory-tracking controller in the manner of gym-pybullet-drones' DSLPIDControl
// (docs/vehicle.md): a position PID producing a desired thrust vector, here with the reference
// acceleration fed forward (m a_ref), an attitude PID on SO(3) in PWM units, the CF2X X mixer, the
// PWM clip [20000, 65535] and rpm = 0.2685 PWM + 4070.3. Run at 48 Hz; the result is held between
// calls. Tracking is imperfect by construction, as in the paper's simulations.
#pragma once

#include "spot/core/types.hpp"
#include "spot/sim/quadrotor.hpp"

namespace spot::sim {

// Gains and limits of DSLPIDControl (CF2X values).
struct DslPidGains {
  // Position PID on the thrust vector [N/m, N/(m s), N s/m].
  Vec3 p_force = Vec3(0.4, 0.4, 1.25);
  Vec3 i_force = Vec3(0.05, 0.05, 0.05);
  Vec3 d_force = Vec3(0.2, 0.2, 0.5);
  // Integral clips of the position error [m s]: x, y and z.
  double i_clip_xy = 2.0;
  double i_clip_z = 0.15;
  // Attitude PID [PWM per rad, PWM per rad s, PWM s per rad].
  Vec3 p_torque = Vec3(70000.0, 70000.0, 60000.0);
  Vec3 i_torque = Vec3(0.0, 0.0, 500.0);
  Vec3 d_torque = Vec3(20000.0, 20000.0, 12000.0);
  // Integral clips of the attitude error: roll/pitch and yaw.
  double i_rot_clip_xy = 1.0;
  double i_rot_clip_z = 1500.0;
  // Torque command clip [PWM].
  double torque_clip_pwm = 3200.0;
  // PWM range and PWM-to-rpm map.
  double pwm_min = 20000.0;
  double pwm_max = 65535.0;
  double pwm_to_rpm_scale = 0.2685;
  double pwm_to_rpm_const = 4070.3;
  // Feed the reference acceleration forward into the thrust vector.
  bool acceleration_feedforward = true;
};

// What the controller tracks at one instant (world frame).
struct TrackingReference {
  // Position [m].
  Vec3 p = Vec3::Zero();
  // Velocity [m/s].
  Vec3 v = Vec3::Zero();
  // Acceleration [m/s^2] (fed forward).
  Vec3 a = Vec3::Zero();
  // Heading [rad].
  double yaw_rad = 0.0;
};

// Stateful DSL-style PID (integrators and the last Euler angles).
class DslPidController {
 public:
  // The controller for a vehicle; gains default to the CF2X values.
  explicit DslPidController(const QuadrotorParams& params, const DslPidGains& gains = DslPidGains{});
  // Zero the integrators.
  void reset();
  // Rotor speeds [rpm] for the state and reference; dt_s is the control period.
  Rpm4 compute(const RigidBodyState& state, const TrackingReference& ref, double dt_s);
  // Position error of the last call (reference minus state) [m].
  const Vec3& last_position_error() const { return last_pos_e_; }

 private:
  QuadrotorParams params_;
  DslPidGains gains_;
  Vec3 integral_pos_e_ = Vec3::Zero();
  Vec3 integral_rot_e_ = Vec3::Zero();
  Vec3 last_rpy_ = Vec3::Zero();
  Vec3 last_pos_e_ = Vec3::Zero();
};

// Roll, pitch, yaw of a rotation R = Rz(yaw) Ry(pitch) Rx(roll) [rad] (PyBullet's convention).
Vec3 RollPitchYaw(const Quat& q);

}  // namespace spot::sim
