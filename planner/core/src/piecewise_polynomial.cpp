#include "spot/core/piecewise_polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spot {

PiecewisePolynomial::PiecewisePolynomial(std::vector<double> breaks, std::vector<Coeffs> coeffs)
    : breaks_(std::move(breaks)), coeffs_(std::move(coeffs)) {
  if (coeffs_.empty()) {
    if (!breaks_.empty() && breaks_.size() != 1)
      throw std::invalid_argument("PiecewisePolynomial: breaks without pieces");
    breaks_.clear();
    return;
  }
  if (breaks_.size() != coeffs_.size() + 1)
    throw std::invalid_argument("PiecewisePolynomial: need one more break than pieces");
  for (std::size_t i = 0; i + 1 < breaks_.size(); ++i)
    if (!(breaks_[i + 1] > breaks_[i]))
      throw std::invalid_argument("PiecewisePolynomial: breaks must increase strictly");
  const auto width = coeffs_.front().cols();
  if (width < 1) throw std::invalid_argument("PiecewisePolynomial: empty coefficient matrix");
  for (const auto& c : coeffs_)
    if (c.cols() != width) throw std::invalid_argument("PiecewisePolynomial: mixed degrees");
}

PiecewisePolynomial PiecewisePolynomial::Constant(const Vec3& p, double t0_s, double t1_s) {
  Coeffs c(3, 1);
  c.col(0) = p;
  return PiecewisePolynomial({t0_s, std::max(t1_s, t0_s + 1e-9)}, {c});
}

PiecewisePolynomial PiecewisePolynomial::QuinticBetween(const State& a, const State& b) {
  const double T = b.t_s - a.t_s;
  if (!(T > 0.0)) throw std::invalid_argument("QuinticBetween: end time must follow start time");
  // Closed-form quintic boundary-value solution per axis (lowest power first).
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  Coeffs c(3, 6);
  for (int k = 0; k < 3; ++k) {
    const double p0 = a.p[k], v0 = a.v[k], a0 = a.a[k];
    const double p1 = b.p[k], v1 = b.v[k], a1 = b.a[k];
    c(k, 0) = p0;
    c(k, 1) = v0;
    c(k, 2) = 0.5 * a0;
    c(k, 3) = (20 * (p1 - p0) - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T2) / (2 * T3);
    c(k, 4) = (30 * (p0 - p1) + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T2) / (2 * T4);
    c(k, 5) = (12 * (p1 - p0) - 6 * (v1 + v0) * T - (a0 - a1) * T2) / (2 * T5);
  }
  return PiecewisePolynomial({a.t_s, b.t_s}, {c});
}

int PiecewisePolynomial::piece_index(double t_s) const {
  if (coeffs_.empty()) return -1;
  auto it = std::upper_bound(breaks_.begin(), breaks_.end(), t_s);
  int i = static_cast<int>(it - breaks_.begin()) - 1;
  return std::clamp(i, 0, num_pieces() - 1);
}

Vec3 PiecewisePolynomial::evaluate(double t_s, int derivative) const {
  if (coeffs_.empty()) return Vec3::Zero();
  // Before the start: the start state; after the end: the end position at rest.
  if (t_s > t_end()) {
    if (derivative > 0) return Vec3::Zero();
    t_s = t_end();
  }
  t_s = std::max(t_s, t_begin());
  const int i = piece_index(t_s);
  const Coeffs& c = coeffs_[static_cast<std::size_t>(i)];
  const double tau = t_s - breaks_[static_cast<std::size_t>(i)];
  const int n = static_cast<int>(c.cols());
  Vec3 out = Vec3::Zero();
  // Horner on the differentiated polynomial.
  for (int k = n - 1; k >= derivative; --k) {
    double factor = 1.0;
    for (int m = 0; m < derivative; ++m) factor *= static_cast<double>(k - m);
    out = out * tau + factor * c.col(k);
  }
  return out;
}

void PiecewisePolynomial::evaluate_derivatives(double t_s, int count, Vec3* out) const {
  if (coeffs_.empty()) {
    for (int d = 0; d < count; ++d) out[d] = Vec3::Zero();
    return;
  }
  // evaluate()'s clamping, once: after the end the end position at rest.
  const bool after_end = t_s > t_end();
  if (after_end) t_s = t_end();
  t_s = std::max(t_s, t_begin());
  const int i = piece_index(t_s);
  const Coeffs& c = coeffs_[static_cast<std::size_t>(i)];
  const double tau = t_s - breaks_[static_cast<std::size_t>(i)];
  const int n = static_cast<int>(c.cols());
  for (int derivative = 0; derivative < count; ++derivative) {
    Vec3 v = Vec3::Zero();
    if (!after_end || derivative == 0) {
      // evaluate()'s Horner loop, operation for operation.
      for (int k = n - 1; k >= derivative; --k) {
        double factor = 1.0;
        for (int m = 0; m < derivative; ++m) factor *= static_cast<double>(k - m);
        v = v * tau + factor * c.col(k);
      }
    }
    out[derivative] = v;
  }
}

State PiecewisePolynomial::state(double t_s) const {
  State s;
  s.t_s = t_s;
  s.p = evaluate(t_s, 0);
  s.v = evaluate(t_s, 1);
  s.a = evaluate(t_s, 2);
  s.j = evaluate(t_s, 3);
  return s;
}

bool PiecewisePolynomial::all_finite() const {
  for (double b : breaks_)
    if (!std::isfinite(b)) return false;
  for (const auto& c : coeffs_)
    if (!c.allFinite()) return false;
  return true;
}

PiecewisePolynomial PiecewisePolynomial::shifted(double dt_s) const {
  PiecewisePolynomial out = *this;
  for (double& b : out.breaks_) b += dt_s;
  return out;
}

double PiecewisePolynomial::arc_length(double t0_s, double t1_s) const {
  if (coeffs_.empty()) return 0.0;
  t0_s = std::max(t0_s, t_begin());
  t1_s = std::min(t1_s, t_end());
  if (!(t1_s > t0_s)) return 0.0;
  // 8-point Gauss-Legendre on each piece's overlap with [t0, t1], split into 4 sub-intervals.
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                              -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                              0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                              0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                              0.2223810344533745, 0.1012285362903763};
  double total = 0.0;
  for (int i = 0; i < num_pieces(); ++i) {
    const double a = std::max(t0_s, breaks_[static_cast<std::size_t>(i)]);
    const double b = std::min(t1_s, breaks_[static_cast<std::size_t>(i) + 1]);
    if (!(b > a)) continue;
    constexpr int kSub = 4;
    const double h = (b - a) / kSub;
    for (int s = 0; s < kSub; ++s) {
      const double lo = a + s * h;
      for (int q = 0; q < 8; ++q) {
        const double t = lo + 0.5 * h * (x[q] + 1.0);
        // Evaluate inside the piece (avoid the break lookup picking the next piece).
        total += 0.5 * h * w[q] * velocity(std::min(t, b)).norm();
      }
    }
  }
  return total;
}

PiecewisePolynomial Concatenate(const PiecewisePolynomial& a, const PiecewisePolynomial& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  const int width = std::max(a.degree(), b.degree()) + 1;
  auto raise = [&](const PiecewisePolynomial::Coeffs& c) {
    PiecewisePolynomial::Coeffs out = PiecewisePolynomial::Coeffs::Zero(3, width);
    out.leftCols(c.cols()) = c;
    return out;
  };
  std::vector<double> breaks = a.breaks();
  std::vector<PiecewisePolynomial::Coeffs> coeffs;
  for (const auto& c : a.coeffs()) coeffs.push_back(raise(c));
  for (int i = 0; i < b.num_pieces(); ++i) {
    breaks.push_back(b.breaks()[i + 1]);
    coeffs.push_back(raise(b.coeffs()[i]));
  }
  return PiecewisePolynomial(breaks, coeffs);
}

}  // namespace spot
