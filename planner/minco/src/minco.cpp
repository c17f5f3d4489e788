// MINCO for order s, following the optimality conditions of Wang et al. (T-RO 2022, Thm. 2): the
// minimiser is a degree 2s-1 polynomial per piece, C^(2s-2) at interior waypoints. The unknowns are
// ordered piece by piece and the rows as in GCOPTER's implementation (higher-derivative continuity
// and the waypoint row of junction i first, then continuity of derivatives 0..s-1 whose -k! entry
// sits on the next piece's diagonal), giving bandwidth 2s and structural non-zero pivots.
#include "spot/minco/minco.hpp"

#include <cmath>

namespace spot {
namespace {

// p! / (p - k)! (0 when k > p), for p, k < 8 (exact small integers, so the table holds the same
// doubles the product loop gave).
struct FallingFactorials {
  double v[8][8] = {};
  constexpr FallingFactorials() {
    for (int p = 0; p < 8; ++p) {
      for (int k = 0; k <= p; ++k) {
        double r = 1.0;
        for (int i = p - k + 1; i <= p; ++i) r *= i;
        v[p][k] = r;
      }
    }
  }
};
constexpr FallingFactorials kFalling{};
inline double FallingFactorial(int p, int k) { return kFalling.v[p][k]; }

}  // namespace

template <int S>
void Minco<S>::set_conditions(const Boundary& head, const Boundary& tail, int pieces) {
  head_ = head;
  tail_ = tail;
  pieces_ = pieces;
  durations_ = Eigen::VectorXd::Zero(pieces);
  coeffs_ = Eigen::MatrixX3d::Zero(kCoeffs * pieces, 3);
  factorized_ = false;
  powers_.assign(static_cast<std::size_t>(pieces) * kPowers, 0.0);
  powers_valid_ = false;
}

template <int S>
bool Minco<S>::set_parameters(const Eigen::Matrix3Xd& waypoints, const Eigen::VectorXd& durations_s) {
  const int n = pieces_;
  if (n < 1 || waypoints.cols() != n - 1 || durations_s.size() != n) return false;
  if (!((durations_s.array() > 0.0).all()) || !waypoints.allFinite()) return false;
  const int dim = kCoeffs * n;
  // M(T) depends on the durations only: with unchanged durations (the corridor optimisation moves
  // waypoints only) the factorisation is reused and a call is one banded solve.
  const bool reuse = factorized_ && durations_s == durations_;
  factorized_ = false;
  durations_ = durations_s;
  if (!reuse) {
    system_.reset(dim, kCoeffs, kCoeffs);
    powers_valid_ = false;  // the energy terms' powers are recomputed on first use
  }
  // The right-hand side is solved in place in coeffs_ (no copy).
  coeffs_.setZero();
  Eigen::MatrixX3d& rhs = coeffs_;
  BandedMatrix& a = system_;
  if (reuse) {
    for (int k = 0; k < S; ++k) rhs.row(k) = head_.col(k).transpose();
    for (int i = 0; i + 1 < n; ++i) rhs.row(kCoeffs * i + kCoeffs - 1) = waypoints.col(i).transpose();
    for (int k = 0; k < S; ++k) rhs.row(kCoeffs * (n - 1) + S + k) = tail_.col(k).transpose();
    system_.solve(rhs);
    if (!rhs.allFinite()) return false;
    factorized_ = true;
    return true;
  }

  // Row `row` := k-th derivative of piece `piece` at local time t (entries for that piece only).
  auto derivative_row = [&](int row, int piece, int k, double t) {
    const int base = kCoeffs * piece;
    double tp = 1.0;  // t^(p - k)
    for (int p = k; p < kCoeffs; ++p) {
      a(row, base + p) = FallingFactorial(p, k) * tp;
      tp *= t;
    }
  };

  for (int k = 0; k < S; ++k) {
    derivative_row(k, 0, k, 0.0);
    rhs.row(k) = head_.col(k).transpose();
  }
  for (int i = 0; i + 1 < n; ++i) {
    const int base = kCoeffs * i;
    const int next = kCoeffs * (i + 1);
    const double t = durations_(i);
    for (int d = S; d <= 2 * S - 2; ++d) {  // continuity of derivatives s..2s-2
      derivative_row(base + d, i, d, t);
      a(base + d, next + d) = -FallingFactorial(d, d);
    }
    derivative_row(base + kCoeffs - 1, i, 0, t);  // waypoint
    rhs.row(base + kCoeffs - 1) = waypoints.col(i).transpose();
    for (int k = 0; k < S; ++k) {  // continuity of derivatives 0..s-1
      derivative_row(next + k, i, k, t);
      a(next + k, next + k) = -FallingFactorial(k, k);
    }
  }
  const int last = kCoeffs * (n - 1);
  for (int k = 0; k < S; ++k) {
    derivative_row(last + S + k, n - 1, k, durations_(n - 1));
    rhs.row(last + S + k) = tail_.col(k).transpose();
  }
  // Durations in [1e-30, 1e30] make every entry finite and non-zero (powers up to T^(2s-1)), so the
  // pattern is the structural one of (S, N) and the elimination plan of the last call is reused,
  // if that call's pattern was structural too: other durations (1e-60: T^6 underflows to 0) give a
  // plan of fewer entries, which factorize() keeps (even when the factorisation then fails) and
  // which would drop entries of the next structural input (a shape change drops the plan itself).
  const bool structural = (durations_s.array() >= 1e-30).all() && (durations_s.array() <= 1e30).all();
  const bool reuse_plan = structural && plan_structural_;
  plan_structural_ = structural;
  if (!system_.factorize(reuse_plan)) return false;
  system_.solve(rhs);
  if (!rhs.allFinite()) return false;
  factorized_ = true;
  return true;
}

template <int S>
void Minco<S>::ensure_powers() const {
  if (powers_valid_) return;
  // t^e per piece for the energy terms (std::pow, as the closed forms used it per term).
  for (int i = 0; i < pieces_; ++i) {
    for (int e = 0; e < kPowers; ++e) powers_[static_cast<std::size_t>(i) * kPowers + e] = std::pow(durations_(i), e);
  }
  powers_valid_ = true;
}

template <int S>
double Minco<S>::energy() const {
  ensure_powers();
  double e = 0.0;
  for (int i = 0; i < pieces_; ++i) {
    const double* tp = powers_.data() + static_cast<std::size_t>(i) * kPowers;
    const int base = kCoeffs * i;
    for (int p = S; p < kCoeffs; ++p) {
      for (int q = S; q < kCoeffs; ++q) {
        const int e_pow = p + q - 2 * S + 1;
        e += coeffs_.row(base + p).dot(coeffs_.row(base + q)) * FallingFactorial(p, S) *
             FallingFactorial(q, S) * tp[e_pow] / e_pow;
      }
    }
  }
  return e;
}

template <int S>
void Minco<S>::add_energy_grad_coeffs(Eigen::MatrixX3d* grad) const {
  ensure_powers();
  for (int i = 0; i < pieces_; ++i) {
    const double* tp = powers_.data() + static_cast<std::size_t>(i) * kPowers;
    const int base = kCoeffs * i;
    for (int p = S; p < kCoeffs; ++p) {
      for (int q = S; q < kCoeffs; ++q) {
        const int e_pow = p + q - 2 * S + 1;
        const double w = 2.0 * FallingFactorial(p, S) * FallingFactorial(q, S) * tp[e_pow] / e_pow;
        grad->row(base + p) += w * coeffs_.row(base + q);
      }
    }
  }
}

template <int S>
void Minco<S>::add_energy_grad_durations(Eigen::VectorXd* grad) const {
  ensure_powers();
  for (int i = 0; i < pieces_; ++i) {
    const double* tp = powers_.data() + static_cast<std::size_t>(i) * kPowers;
    const int base = kCoeffs * i;
    for (int p = S; p < kCoeffs; ++p) {
      for (int q = S; q < kCoeffs; ++q) {
        (*grad)(i) += coeffs_.row(base + p).dot(coeffs_.row(base + q)) * FallingFactorial(p, S) *
                      FallingFactorial(q, S) * tp[p + q - 2 * S];
      }
    }
  }
}

template <int S>
void Minco<S>::propagate_grad(const Eigen::MatrixX3d& grad_coeffs, const Eigen::VectorXd& grad_durations,
                              Eigen::Matrix3Xd* grad_waypoints, Eigen::VectorXd* grad_durations_total,
                              Boundary* grad_head, Boundary* grad_tail) const {
  const int n = pieces_;
  Eigen::MatrixX3d& lambda = lambda_;
  lambda = grad_coeffs;  // workspace sized once per piece count
  system_.solve_transposed(lambda);
  grad_waypoints->resize(3, n - 1);
  for (int i = 0; i + 1 < n; ++i) grad_waypoints->col(i) = lambda.row(kCoeffs * i + kCoeffs - 1).transpose();
  // The boundary states enter the right-hand side as they are (rows 0..s-1 and the last s rows).
  if (grad_head)
    for (int k = 0; k < S; ++k) grad_head->col(k) = lambda.row(k).transpose();
  if (grad_tail)
    for (int k = 0; k < S; ++k) grad_tail->col(k) = lambda.row(kCoeffs * (n - 1) + S + k).transpose();

  // dK/dT_i = explicit - lambda^T (dM/dT_i) c; a row holding the k-th derivative of piece i at T_i
  // has the derivative (k+1)-th of the same piece as its T-derivative.
  auto piece_derivative = [&](int piece, int k, double t) {
    Eigen::RowVector3d v = Eigen::RowVector3d::Zero();
    double tp = 1.0;
    for (int p = k; p < kCoeffs; ++p) {
      v += FallingFactorial(p, k) * tp * coeffs_.row(kCoeffs * piece + p);
      tp *= t;
    }
    return v;
  };
  *grad_durations_total = grad_durations;
  for (int i = 0; i < n; ++i) {
    const int base = kCoeffs * i;
    const double t = durations_(i);
    double g = 0.0;
    if (i + 1 < n) {
      for (int d = S; d <= 2 * S - 2; ++d) g += lambda.row(base + d).dot(piece_derivative(i, d + 1, t));
      g += lambda.row(base + kCoeffs - 1).dot(piece_derivative(i, 1, t));
      for (int k = 0; k < S; ++k) g += lambda.row(base + kCoeffs + k).dot(piece_derivative(i, k + 1, t));
    } else {
      for (int k = 0; k < S; ++k) g += lambda.row(base + S + k).dot(piece_derivative(i, k + 1, t));
    }
    (*grad_durations_total)(i) -= g;
  }
}

template <int S>
PiecewisePolynomial Minco<S>::trajectory(double t0_s) const {
  std::vector<double> breaks(pieces_ + 1);
  std::vector<PiecewisePolynomial::Coeffs> coeffs(pieces_);
  breaks[0] = t0_s;
  for (int i = 0; i < pieces_; ++i) {
    breaks[i + 1] = breaks[i] + durations_(i);
    coeffs[i] = coeffs_.block(kCoeffs * i, 0, kCoeffs, 3).transpose();
  }
  return PiecewisePolynomial(std::move(breaks), std::move(coeffs));
}

template class Minco<3>;
template class Minco<4>;

}  // namespace spot
