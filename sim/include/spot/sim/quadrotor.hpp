// Quadrotor rigid-body and motor model: the Crazyflie CF2X of gym-pybullet-drones
// (docs/vehicle.md), with the thrust-to-weight ratio and collision cylinder of SPOT's runs ("MANTIS").
//
// Model (immutable): QuadrotorParams. State (mutable): RigidBodyState. One step: StepQuadrotor.
// Forces: rotor i pushes kf w_i^2 along body z at its arm position; yaw torque
// km(-w0^2 + w1^2 - w2^2 + w3^2); optional rotor drag and ground effect with the formulas of
// gym-pybullet-drones (BaseAviary._drag, _groundEffect). Rotor speeds are held over the step
// (zero-order hold, as the 240 Hz PyBullet loop does).
#pragma once

#include <array>

#include "spot/core/types.hpp"

namespace spot::sim {

// Four rotor speeds [rpm], rotor order 0..3 of the CF2X X layout.
using Rpm4 = std::array<double, 4>;

// Physical constants of the vehicle. Defaults: CF2X with the MANTIS variant of SPOT's runs.
struct QuadrotorParams {
  // Mass [kg].
  double mass_kg = 0.027;
  // Arm length [m] (documentation; the rotor positions below are what the model uses).
  double arm_m = 0.0397;
  // Principal inertia diag(Ixx, Iyy, Izz) [kg m^2].
  Vec3 inertia_kgm2 = Vec3(1.4e-5, 1.4e-5, 2.17e-5);
  // Thrust coefficient [N / rpm^2].
  double kf = 3.16e-10;
  // Yaw torque coefficient [N m / rpm^2].
  double km = 7.94e-12;
  // Propeller radius [m] (ground effect).
  double prop_radius_m = 0.0231348;
  // Rotor positions (x, y) in the body frame [m], CF2X URDF order.
  std::array<Vec2, 4> rotor_xy_m = {Vec2(0.028, -0.028), Vec2(-0.028, -0.028),
                                    Vec2(-0.028, 0.028), Vec2(0.028, 0.028)};
  // Thrust-to-weight ratio; sets the motor speed limit (paper/MANTIS 5.0, stock CF2X 2.25).
  double thrust_to_weight = 5.0;
  // Rotor drag on/off and its coefficients diag(kx, ky, kz) [N s / (m rad)].
  bool drag = false;
  Vec3 drag_coeff = Vec3(9.1785e-7, 9.1785e-7, 10.311e-7);
  // Ground effect on/off, its coefficient and the height clip [m].
  bool ground_effect = false;
  double ground_effect_coeff = 11.36859;
  double ground_effect_clip_m = 0.0378;
  // Height of the ground plane for the ground effect [m].
  double ground_z_m = 0.0;
  // Collision cylinder (body z axis) radius and height [m]; for contact only, not for inertia.
  double collision_radius_m = 0.3;
  double collision_height_m = 0.1;
  // Gravity [m/s^2].
  double gravity_mps2 = kGravity_mps2;

  // Weight [N].
  double weight_n() const { return mass_kg * gravity_mps2; }
  // Rotor speed at which the four rotors carry the weight: sqrt(m g / (4 kf)) [rpm].
  double hover_rpm() const;
  // Motor speed limit from the thrust-to-weight ratio: sqrt(TWR m g / (4 kf)) [rpm].
  double max_rpm() const;
};

// The stock Crazyflie 2.x (thrust-to-weight 2.25, collision radius 0.06 m, height 0.025 m).
QuadrotorParams Cf2xStockParams();
// SPOT's "MANTIS" variant (thrust-to-weight 5.0, collision cylinder r 0.3 m, h 0.1 m); the default.
QuadrotorParams MantisParams();

// Rigid-body state of the vehicle, world frame except the body rate.
struct RigidBodyState {
  // Simulation time [s].
  double t_s = 0.0;
  // Centre of mass position [m].
  Vec3 p = Vec3::Zero();
  // Velocity [m/s].
  Vec3 v = Vec3::Zero();
  // Attitude, body to world (unit).
  Quat q = Quat::Identity();
  // Body angular velocity, body frame [rad/s].
  Vec3 w_body = Vec3::Zero();
  // Rotor speeds applied during the last step [rpm].
  Rpm4 rpm = {0.0, 0.0, 0.0, 0.0};
};

// Net body-frame force and torque of the rotors (and optional effects) at one instant.
struct BodyWrench {
  // Force in the body frame [N] (gravity excluded).
  Vec3 force_body = Vec3::Zero();
  // Torque in the body frame [N m].
  Vec3 torque_body = Vec3::Zero();
};

// Clamp each rotor speed to [0, max_rpm()].
Rpm4 ClampRpm(const QuadrotorParams& params, const Rpm4& rpm);

// Rotor forces, arm torques, yaw torque, drag and ground effect for a given state and rpm.
BodyWrench ComputeWrench(const QuadrotorParams& params, const RigidBodyState& state, const Rpm4& rpm);

// Advance the Newton-Euler equations by dt_s with the rotor speeds held (clamped to the limit),
// classical 4th-order Runge-Kutta; exact for constant acceleration (free fall).
void StepQuadrotor(const QuadrotorParams& params, const Rpm4& rpm, double dt_s, RigidBodyState* state);

// Tilt of the body z axis from the world z axis [rad].
double TiltAngle(const Quat& q);

}  // namespace spot::sim
