// The attitude limits SUPER's code puts on its trajectories (docs/baselines.md "SUPER"): the body
// rate and the collective thrust a flat-output trajectory demands, from differential flatness, and
// SUPER's test that rejects an optimised trajectory whose samples exceed them.
//
// Flatness (mass-normalised, no rotor drag, yaw held at 0 as SUPER's optimisers evaluate it): the
// thrust vector is f = a + g e_z, the thrust |f|, the body z axis z = f / |f| and its rate
// dz = (I - z z^T) j / |f|. The body rate follows from the Hopf-fibration attitude with yaw 0:
//   w_x = -dz_y + z_y dz_z / (1 + z_z),  w_y = dz_x - z_x dz_z / (1 + z_z),
//   w_z = (z_y dz_x - z_x dz_y) / (1 + z_z).
#pragma once

#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/types.hpp"

namespace spot::super {

// Body rate and thrust demanded at one instant of a trajectory (from its acceleration and jerk).
struct AttitudeDemand {
  Vec3 body_rate_radps = Vec3::Zero();  // body frame, yaw 0
  double thrust_mps2 = 0.0;             // |a + g e_z|
};
AttitudeDemand DemandAt(const Vec3& accel_mps2, const Vec3& jerk_mps3);
// DemandAt at two instants at once: out[0] = DemandAt(a0, j0), out[1] = DemandAt(a1, j1), bit for
// bit but for the sign and payload of a NaN (each SSE2 lane runs DemandAt's operations in its
// order; IEEE division and square root are correctly rounded per lane). Two independent division
// chains overlap instead of running one after another.
void DemandAtPair(const Vec3& a0, const Vec3& j0, const Vec3& a1, const Vec3& j1, AttitudeDemand out[2]);
// The chain rule through DemandAt (SUPER's `flatMap.backward`, drag and yaw left out as above):
// given dK/dw and dK/dthrust of some cost K at (a, j), dK/da and dK/dj are *added* to the outputs.
void DemandBackward(const Vec3& accel_mps2, const Vec3& jerk_mps3, const Vec3& grad_body_rate, double grad_thrust,
                    Vec3* grad_accel, Vec3* grad_jerk);

// SUPER's limits and its acceptance tolerance (its `penna_margin`).
struct AttitudeLimits {
  double max_body_rate_radps = 2.5;
  double min_thrust_mps2 = 6.0;
  double max_thrust_mps2 = 20.0;
  // SUPER compares squared violations with these: |w|^2 - w_max^2 <= margin * w_max and
  // (thrust - mean)^2 - radius^2 <= margin * a_max (mean, radius: the thrust interval's centre
  // and half-width; a_max the acceleration limit).
  double margin = 0.05;
  double max_accel_mps2 = 5.0;
};

// The largest violations over a trajectory's samples, in SUPER's squared units (negative: inside).
struct AttitudePeaks {
  double body_rate_violation = -1e300;  // max |w|^2 - w_max^2 [rad^2/s^2]
  double thrust_violation = -1e300;     // max (thrust - mean)^2 - radius^2 [m^2/s^4]
  double max_body_rate_radps = 0.0;     // max |w| (for messages)
};
// Samples every piece at `samples_per_piece` + 1 equally spaced instants, both ends included (SUPER
// checks its quadrature nodes: 15 per piece for the exploratory trajectory, 12 for the backup).
AttitudePeaks SampleAttitude(const PiecewisePolynomial& traj, const AttitudeLimits& limits, int samples_per_piece);
// SUPER's acceptance test on those peaks.
bool WithinAttitudeLimits(const AttitudePeaks& peaks, const AttitudeLimits& limits);

}  // namespace spot::super
