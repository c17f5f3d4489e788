// Banded LU without pivoting (GCOPTER's choice for MINCO): MINCO's rows are ordered so that every
// diagonal entry is a structural pivot (k!, T^(2s-1) or -k!), which keeps the factors inside the band
// and the work at O(n (lower) (upper)).
#include "spot/minco/banded.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace spot {

BandedMatrix::BandedMatrix(int n, int lower, int upper)
    : n_(n), lower_(lower), upper_(upper), data_(Eigen::MatrixXd::Zero(lower + upper + 1, n)) {}

double& BandedMatrix::operator()(int i, int j) {
  assert(i - j <= lower_ && j - i <= upper_);
  return data_(i - j + upper_, j);
}

double BandedMatrix::operator()(int i, int j) const {
  assert(i - j <= lower_ && j - i <= upper_);
  return data_(i - j + upper_, j);
}

bool BandedMatrix::factorize() {
  BandedMatrix& a = *this;
  for (int k = 0; k < n_; ++k) {
    const double pivot = a(k, k);
    if (!(std::abs(pivot) > 1e-300) || !std::isfinite(pivot)) return false;
    const int i_end = std::min(n_ - 1, k + lower_);
    const int j_end = std::min(n_ - 1, k + upper_);
    for (int i = k + 1; i <= i_end; ++i) {
      double& lik = a(i, k);
      if (lik == 0.0) continue;
      lik /= pivot;
      for (int j = k + 1; j <= j_end; ++j) a(i, j) -= lik * a(k, j);
    }
  }
  return true;
}

// The solves run column by column on raw storage: the same operations in the same order as the
// row-wise form (so results are unchanged) without the strided row expressions of a dynamic Ref.
void BandedMatrix::solve(Eigen::Ref<Eigen::MatrixXd> rhs) const {
  const double* d = data_.data();
  const int ld = lower_ + upper_ + 1;
  // Entry (i, j) of the band at d[(i - j + upper_) + j * ld].
  for (Eigen::Index col = 0; col < rhs.cols(); ++col) {
    double* x = rhs.col(col).data();
    for (int i = 0; i < n_; ++i) {
      double xi = x[i];
      for (int j = std::max(0, i - lower_); j < i; ++j) xi -= d[(i - j + upper_) + j * ld] * x[j];
      x[i] = xi;
    }
    for (int i = n_ - 1; i >= 0; --i) {
      double xi = x[i];
      const int j_end = std::min(n_ - 1, i + upper_);
      for (int j = i + 1; j <= j_end; ++j) xi -= d[(i - j + upper_) + j * ld] * x[j];
      x[i] = xi / d[upper_ + i * ld];
    }
  }
}

void BandedMatrix::solve_transposed(Eigen::Ref<Eigen::MatrixXd> rhs) const {
  const double* d = data_.data();
  const int ld = lower_ + upper_ + 1;
  // A^T = U^T L^T: first U^T z = b (forward), then L^T x = z (backward, unit diagonal).
  for (Eigen::Index col = 0; col < rhs.cols(); ++col) {
    double* x = rhs.col(col).data();
    for (int i = 0; i < n_; ++i) {
      double xi = x[i];
      for (int j = std::max(0, i - upper_); j < i; ++j) xi -= d[(j - i + upper_) + i * ld] * x[j];
      x[i] = xi / d[upper_ + i * ld];
    }
    for (int i = n_ - 1; i >= 0; --i) {
      double xi = x[i];
      const int j_end = std::min(n_ - 1, i + lower_);
      for (int j = i + 1; j <= j_end; ++j) xi -= d[(j - i + upper_) + i * ld] * x[j];
      x[i] = xi;
    }
  }
}

}  // namespace spot
