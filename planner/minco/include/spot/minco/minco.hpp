// MINCO: minimum-control-effort piecewise polynomials (Wang et al., "Geometrically Constrained
// Trajectory Optimization for Multicopters", T-RO 2022), docs/algorithms.md "MINCO", SPOT paper eq. (5).
//
// For order s (s = 3: minimum jerk, quintic pieces; s = 4: minimum snap, septic pieces), N pieces
// with durations T, N-1 interior waypoints q and boundary states (derivatives 0..s-1 at both ends),
// the unique minimiser of sum_i int_0^{T_i} |p^{(s)}|^2 has coefficients solving a banded linear
// system M(T) c = b(q) of size 2sN with bandwidth 2s, solved in O(N). Given the partial gradients
// of any cost with respect to the coefficients (and to T), one adjoint solve M^T lambda = dK/dc
// propagates them to q and T ("propagateGrad").
//
// Coefficients are stored as a 2sN x 3 matrix: rows 2s i .. 2s i + 2s - 1 are piece i's
// coefficients, lowest power first, in the piece's local time.
// One template for both orders; instantiated for s = 3 and s = 4 in minco.cpp.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "spot/core/piecewise_polynomial.hpp"
#include "spot/minco/banded.hpp"

namespace spot {

template <int S>
class Minco {
 public:
  // Order (the penalised derivative).
  static constexpr int kOrder = S;
  // Coefficients per piece (degree 2s - 1).
  static constexpr int kCoeffs = 2 * S;
  // Boundary conditions: column k is the k-th derivative (k = 0..s-1).
  using Boundary = Eigen::Matrix<double, 3, S>;

  // Set boundary states and piece count (>= 1).
  void set_conditions(const Boundary& head, const Boundary& tail, int pieces);
  // Set interior waypoints (3 x (N-1)) and durations (N, all > 0) and solve for the coefficients.
  // Returns false when the banded factorisation breaks down (non-positive durations, NaN).
  bool set_parameters(const Eigen::Matrix3Xd& waypoints, const Eigen::VectorXd& durations_s);

  // Number of pieces N.
  int pieces() const { return pieces_; }
  // Durations (N) [s].
  const Eigen::VectorXd& durations() const { return durations_; }
  // Coefficients (2sN x 3).
  const Eigen::MatrixX3d& coeffs() const { return coeffs_; }

  // Control effort sum_i int |p^{(s)}|^2 dt (closed form per piece).
  double energy() const;
  // Partial gradient of the energy with respect to the coefficients (2sN x 3), added into grad.
  void add_energy_grad_coeffs(Eigen::MatrixX3d* grad) const;
  // Partial gradient of the energy with respect to the durations (N), added into grad.
  void add_energy_grad_durations(Eigen::VectorXd* grad) const;

  // Total gradients from partial ones: given dK/dc (2sN x 3) and the explicit dK/dT (N), return
  // (uses a workspace of this object: not for concurrent calls on one Minco)
  // dK/dq (3 x (N-1)) and the total dK/dT (N), using one adjoint banded solve.
  // With grad_head / grad_tail (may be null): dK/d(head) and dK/d(tail) too, column k the
  // gradient with respect to the k-th derivative of that boundary state (the same adjoint solve).
  void propagate_grad(const Eigen::MatrixX3d& grad_coeffs, const Eigen::VectorXd& grad_durations,
                      Eigen::Matrix3Xd* grad_waypoints, Eigen::VectorXd* grad_durations_total,
                      Boundary* grad_head = nullptr, Boundary* grad_tail = nullptr) const;

  // The trajectory in absolute time, starting at t0_s.
  PiecewisePolynomial trajectory(double t0_s) const;

 private:
  int pieces_ = 0;
  Boundary head_ = Boundary::Zero();
  Boundary tail_ = Boundary::Zero();
  Eigen::VectorXd durations_;
  BandedMatrix system_;
  Eigen::MatrixX3d coeffs_;
  // True when system_ holds the factorisation for durations_ (reused while they are unchanged).
  bool factorized_ = false;
  // True when system_'s last factorize() had a structural input, so its elimination plan (if any,
  // for the band's current shape) is the structural one.
  bool plan_structural_ = false;
  // Powers t^0 .. t^(2s-1) of every duration (kPowers per piece), refreshed with the factorisation.
  // Computed on the first energy call after a change of durations (mutable: a cache).
  static constexpr int kPowers = 2 * S;
  mutable std::vector<double> powers_;
  mutable bool powers_valid_ = false;
  // Fill powers_ if the durations changed since.
  void ensure_powers() const;
  // Adjoint workspace of propagate_grad (2sN x 3), kept to avoid an allocation per call.
  mutable Eigen::MatrixX3d lambda_;
};

// Minimum jerk (quintic pieces): boundary p, v, a.
using MincoJerk = Minco<3>;
// Minimum snap (septic pieces): boundary p, v, a, j.
using MincoSnap = Minco<4>;

extern template class Minco<3>;
extern template class Minco<4>;

}  // namespace spot
