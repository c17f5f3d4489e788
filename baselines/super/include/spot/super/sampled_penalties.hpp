// The sampled penalties of SUPER's two trajectory optimisers (constraintsFunctional of its
// exp_traj_optimizer_s4.cpp and backup_traj_optimizer_s4.cpp; docs/baselines.md "SUPER"), one
// building block for our exploratory_optimizer and backup_optimizer.
//
// Over integral_reso + 1 trapezoidal nodes per piece (both ends weighted 1/2), each node adds
//   w_pos sum_faces L1mu(a.p - b) + w_att L1mu(|p - c|^2 - d^2) (interior waypoints only)
//   + w_vel L1mu(|v|^2 - vmax^2) + w_acc L1mu(|a|^2 - amax^2)
//   [+ w_omg L1mu(|w|^2 - w_max^2) + w_thr L1mu((f - f_mean)^2 - f_radius^2)]
// times step = T_i / integral_reso, with L1mu GCOPTER's smoothed L1 (spot/minco/penalty.hpp). The
// body rate w and the thrust come from flatness (attitude_limits.hpp). SUPER's flatness map gives
// the thrust as a force, f = mass * |a + g e_z| (its bounds min_acc_thr * mass, max_acc_thr * mass),
// so its thrust violation is in N^2: `thrust_mass_kg` is that mass (SUPER's flatness/mass 1.64).
// The partial gradients with respect to the coefficients and the durations are SUPER's.
#pragma once

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spot/core/hpolytope.hpp"
#include "spot/minco/lbfgs.hpp"
#include "spot/minco/penalty.hpp"
#include "spot/minco/traj_opt.hpp"
#include "spot/super/attitude_limits.hpp"

namespace spot::super {

// GCOPTER's map of an unconstrained tau to a duration T > 0 (C1 at tau = 0, T(0) = 1), its
// inverse and its derivative.
double TauToT(double tau);
double TToTau(double t_s);
double DTDTau(double tau);

// A polytope's faces with unit normals, (a_x, a_y, a_z, b) contiguous, and 1 + max |b| over them
// (the rounding scale of FacesSurelyInactive). Degenerate rows are dropped.
struct UnitFaces {
  std::vector<Eigen::Vector4d> rows;
  double scale = 1.0;
};
UnitFaces NormalizedFaces(const HPolytope& polytope);

// The limits and weights of the sampled penalties.
struct SampledPenaltyOptions {
  double max_speed_mps = 5.0;
  double max_accel_mps2 = 5.0;
  double weight_corridor = 0.0;
  double weight_speed = 0.0;
  double weight_accel = 0.0;
  // The waypoint attractors' weight (SUPER's exploratory optimiser only; 0: no attractors).
  double weight_attract = 0.0;
  // Body-rate and thrust penalties on `attitude`'s limits; nullopt: none.
  std::optional<AttitudeLimits> attitude;
  double weight_body_rate = 0.0;
  double weight_thrust = 0.0;
  // The thrust as a force: mass * the mass-normalised thrust [kg] (1: in m/s^2).
  double thrust_mass_kg = 1.0;
  double smoothing = 0.01;
  int quadrature_per_piece = 12;
};

// Waypoint attractors: interior waypoint i (between pieces i and i + 1) is drawn into the ball of
// radius dead_m(i) around centers.col(i) (SUPER's waypoint_attractor and its dead distance).
struct Attractors {
  Eigen::Matrix3Xd centers;
  Eigen::VectorXd dead_m;
};

// The largest violations over the nodes, in SUPER's units (its penalty_log; -inf when nothing was
// evaluated, negative when every node is inside): face [m], |v|^2 - vmax^2, |a|^2 - amax^2,
// |w|^2 - w_max^2, (f - f_mean)^2 - f_radius^2 [N^2 with thrust_mass_kg].
struct PenaltyPeaks {
  double face_m = -std::numeric_limits<double>::infinity();
  double speed2 = -std::numeric_limits<double>::infinity();
  double accel2 = -std::numeric_limits<double>::infinity();
  double body_rate2 = -std::numeric_limits<double>::infinity();
  double thrust2 = -std::numeric_limits<double>::infinity();
};

// Adds the sampled penalties of the trajectory with coefficients `coeffs` (8 per piece, minimum
// snap, local time) and durations `times` to *cost, and their partial gradients into grad_c
// (8N x 3) and grad_t (N). faces[i] is piece i's polytope. attract: null or one per interior
// waypoint. balls: null or (quadrature_per_piece + 1) per piece, the inactive-face skip of
// penalty.hpp (a skipped node's faces are not in peaks). peaks: null or updated.
void AddSampledPenalties(const Eigen::MatrixX3d& coeffs, const Eigen::VectorXd& times,
                         const std::vector<const UnitFaces*>& faces, const Attractors* attract,
                         const SampledPenaltyOptions& options, std::vector<InactiveBall>* balls, double* cost,
                         Eigen::MatrixX3d* grad_c, Eigen::VectorXd* grad_t, PenaltyPeaks* peaks);

// The L-BFGS run of SUPER's optimisers (their lbfgs_params over its lbfgs.hpp): the Lewis-Overton
// bracketing line search (LBFGS++, TrajOptOptions::lbfgs_bracketing), `past` 3, the given memory
// and relative tolerance (opt_accuracy), and our cap on evaluations (SUPER's run has none).
TrajOptOptions SupersLbfgsSettings(int memory, double relative_tolerance, int max_evaluations);

// One inactive ball per quadrature node of `pieces` pieces (AddSampledPenalties' `balls`).
inline std::vector<InactiveBall> NodeBalls(int pieces, const SampledPenaltyOptions& o) {
  return std::vector<InactiveBall>(static_cast<std::size_t>(pieces * (std::max(1, o.quadrature_per_piece) + 1)));
}

// The L-BFGS objective of both SUPER optimisers over `eval(x, grad)`, which returns an evaluation
// with `ok` and `cost`: where the cost is not finite, +inf and a zero gradient (every backend's
// line search backs off from it, as from the corridor optimiser's). Counts the calls.
template <class Eval>
lbfgs::Objective CountedObjective(Eval eval, std::size_t dimension, int* evaluations) {
  return [eval, dimension, evaluations](const double* x, double* grad) {
    ++*evaluations;
    const auto ev = eval(x, grad);
    if (ev.ok) return ev.cost;
    if (grad) std::fill(grad, grad + dimension, 0.0);
    return std::numeric_limits<double>::infinity();
  };
}

// SUPER's acceptance test of an optimised trajectory on its node peaks (exp_traj_optimizer_s4.cpp
// and backup_traj_optimizer_s4.cpp after lbfgs_optimize, margin its penna_margin): face > 0.2 m
// (when check_face), speed2 > vmax * margin (when check_speed), accel2 > amax * margin, and with
// attitude penalties body_rate2 > w_max * margin, thrust2 > amax * margin fail. Empty when it
// passes, else what failed.
std::string SupersNodeTestFailure(const PenaltyPeaks& peaks, const SampledPenaltyOptions& options, bool check_face,
                                  bool check_speed, double margin = 0.05);

}  // namespace spot::super
