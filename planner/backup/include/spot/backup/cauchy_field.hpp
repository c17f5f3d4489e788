// Cauchy artificial potential field (CAPF; Srivastava et al., ICUAS 2023), the escape direction of
// SPOT's backup mode (SPOT paper Sec. III-E, docs/algorithms.md "Cauchy").
//
// For every tracked obstacle, with the offset d = p_uav - c_obstacle expressed in the horizontal
// frame aligned with the azimuth psi of the relative velocity v_obstacle - v_uav (X along it, Y
// across it):
//   F_local = k (2 X / b^2, 2 Y / a^2) / (1 + X^2 / b^2 + Y^2 / a^2)^2,
// with a = b = 2 r + axis_margin_m and r the obstacle radius recovered from its box
// (side = 2 r + box_margin_m). F_local points away from the obstacle (it is the gradient of the
// Cauchy kernel's denominator, scaled); it is rotated back to the world frame and summed. The
// escape direction is the normalised sum; when the sum (nearly) vanishes, the goal direction.
// The field is horizontal (the obstacles are vertical cylinders): z of the force is zero.
//
// Velocity weighting (our addition, issue 10; the published field only rotates its frame to the
// relative-velocity azimuth, which with a = b changes nothing): each obstacle's force is scaled by
//   w = 1                                    when |v_rel| <= still_speed_mps (no relative motion),
//   w = 0                                    when d . v_rel <= 0 (receding: it cannot hit us),
//   w = 1 + ttc_tau_s / max(t_ca, ttc_min_s) otherwise, with t_ca = d . v_rel / |v_rel|^2
// (the time to closest approach of the constant-velocity relative motion; d and v_rel horizontal),
// so an obstacle about to arrive dominates one that is merely near. Sum = sum_i w_i F_i.
#pragma once

#include "spot/core/tracked_obstacle.hpp"
#include "spot/core/types.hpp"

namespace spot {

// Parameters of the Cauchy field (defaults: docs/algorithms.md "Cauchy").
struct CauchyFieldOptions {
  // Gain k [dimensionless force units].
  double gain = 5.0;
  // Margin of the tracker's box over the obstacle diameter (box side = 2 r + box_margin_m) [m].
  double box_margin_m = 0.5;
  // Field axes a = b = 2 r + axis_margin_m [m].
  double axis_margin_m = 0.5;
  // A summed force below this norm counts as zero (goal direction is used) [force units].
  double zero_force_tolerance = 1e-9;
  // Velocity weighting (see above); false gives the published unweighted sum (docs/algorithms.md "Cauchy").
  bool approach_weighting = true;
  double ttc_tau_s = 1.0;         // [s]
  double ttc_min_s = 0.25;        // [s] (caps w at 1 + tau / t_min)
  double still_speed_mps = 0.05;  // [m/s]
};

// The weight w of one obstacle (formula above; 1 when approach_weighting is off).
double ApproachWeight(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacle& obstacle,
                      const CauchyFieldOptions& options = {});

// Obstacle radius recovered from a tracked box: max(0, (max(side_x, side_y) - box_margin) / 2) [m].
double ObstacleRadiusFromBox(const TrackedObstacle& obstacle, const CauchyFieldOptions& options);

// Repulsive force of one obstacle on a UAV at p_uav moving with v_uav (world frame, z = 0).
Vec3 CauchyForce(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacle& obstacle,
                 const CauchyFieldOptions& options = {});

// Sum of ApproachWeight x CauchyForce over every obstacle (world frame, z = 0).
Vec3 CauchyForceSum(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacles& obstacles,
                    const CauchyFieldOptions& options = {});

// Unit escape direction: the normalised force sum, or the unit direction to `goal` when the sum
// vanishes (or, when the goal coincides with p_uav too, +x).
Vec3 EscapeDirection(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacles& obstacles,
                     const Vec3& goal, const CauchyFieldOptions& options = {});

}  // namespace spot
