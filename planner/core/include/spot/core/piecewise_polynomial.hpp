// Piecewise polynomial trajectory in R^3, parameterised by absolute time.
//
// Piece i covers [breaks[i], breaks[i+1]] and is p_i(tau) = sum_k c_ik tau^k with the local time
// tau = t - breaks[i] (coefficients stored lowest power first, one 3 x (degree+1) matrix per piece).
// Any degree; all pieces share one degree. Before t_begin the start state is returned (all
// derivatives); after t_end the end position with zero derivatives, which is what a tracking
// controller expects of a trajectory that stops.
#pragma once

#include <vector>

#include "spot/core/state.hpp"
#include "spot/core/types.hpp"

namespace spot {

class PiecewisePolynomial {
 public:
  // 3 x (degree + 1) coefficients, lowest power first.
  using Coeffs = Eigen::Matrix<double, 3, Eigen::Dynamic>;

  PiecewisePolynomial() = default;
  // breaks: N+1 strictly increasing absolute times [s]; coeffs: N matrices of equal width.
  // Throws std::invalid_argument on inconsistent input.
  PiecewisePolynomial(std::vector<double> breaks, std::vector<Coeffs> coeffs);

  // A constant trajectory holding p over [t0, t1].
  static PiecewisePolynomial Constant(const Vec3& p, double t0_s, double t1_s);
  // A single-piece quintic from state a (at a.t_s) to state b (at b.t_s) matching p, v, a at both ends.
  static PiecewisePolynomial QuinticBetween(const State& a, const State& b);

  // True when there are no pieces.
  bool empty() const { return coeffs_.empty(); }
  // Number of pieces.
  int num_pieces() const { return static_cast<int>(coeffs_.size()); }
  // Polynomial degree (coefficients per piece minus one); -1 when empty.
  int degree() const { return empty() ? -1 : static_cast<int>(coeffs_.front().cols()) - 1; }
  // Start time [s].
  double t_begin() const { return breaks_.empty() ? 0.0 : breaks_.front(); }
  // End time [s].
  double t_end() const { return breaks_.empty() ? 0.0 : breaks_.back(); }
  // Duration [s].
  double duration() const { return t_end() - t_begin(); }
  // Break times (N+1) [s].
  const std::vector<double>& breaks() const { return breaks_; }
  // Coefficient matrices (N).
  const std::vector<Coeffs>& coeffs() const { return coeffs_; }

  // Index of the piece containing t (clamped to the valid range).
  int piece_index(double t_s) const;
  // The `derivative`-th derivative at absolute time t (0 = position). Held outside the range.
  Vec3 evaluate(double t_s, int derivative = 0) const;
  // Derivatives 0 .. count-1 at t: out[k] is evaluate(t_s, k), bit for bit, from one piece lookup
  // (SUPER's backup cost reads five derivatives of one point per evaluation).
  void evaluate_derivatives(double t_s, int count, Vec3* out) const;
  // Position [m].
  Vec3 position(double t_s) const { return evaluate(t_s, 0); }
  // Velocity [m/s].
  Vec3 velocity(double t_s) const { return evaluate(t_s, 1); }
  // Acceleration [m/s^2].
  Vec3 acceleration(double t_s) const { return evaluate(t_s, 2); }
  // Jerk [m/s^3].
  Vec3 jerk(double t_s) const { return evaluate(t_s, 3); }
  // Position, velocity, acceleration and jerk at t as a State (yaw 0).
  State state(double t_s) const;
  // True when every coefficient and break is finite.
  bool all_finite() const;
  // The same trajectory with times shifted by dt_s.
  PiecewisePolynomial shifted(double dt_s) const;
  // Arc length over [t0, t1] by Gauss-Legendre quadrature per piece [m].
  double arc_length(double t0_s, double t1_s) const;

 private:
  std::vector<double> breaks_;
  std::vector<Coeffs> coeffs_;
};

// Pieces of `a` followed by pieces of `b` (b should start where a ends: the pieces are taken as
// they are, b's break times after its first appended to a's); the lower degree is raised to the
// higher (zero coefficients). Either empty: the other.
PiecewisePolynomial Concatenate(const PiecewisePolynomial& a, const PiecewisePolynomial& b);

}  // namespace spot
