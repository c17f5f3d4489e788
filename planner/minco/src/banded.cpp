// Banded LU without pivoting (GCOPTER's choice for MINCO): MINCO's rows are ordered so that every
// diagonal entry is a structural pivot (k!, T^(2s-1) or -k!), which keeps the factors inside the band
// and the work at O(n (lower) (upper)).
//
// Why the profile: MINCO's band is mostly structural zeros (a head row has one entry, a waypoint row
// 2s of 4s + 1). After factorize() the first non-zero of every row of L and the last of every row of
// U (and the same per column, for the transposed solve) are recorded, and the solves run only over
// those ranges. Skipped terms are exact zeros (x - 0 * y == x for finite y), so the results are the
// same as the full-band loops, in the same order; the three right-hand-side columns of MINCO are
// swept together so the band is read once.
#include "spot/minco/banded.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace spot {

BandedMatrix::BandedMatrix(int n, int lower, int upper) { reset(n, lower, upper); }

void BandedMatrix::reset(int n, int lower, int upper) {
  n_ = n;
  lower_ = lower;
  upper_ = upper;
  if (data_.rows() != lower + upper + 1 || data_.cols() != n) data_.resize(lower + upper + 1, n);
  data_.setZero();
  l_row_first_.resize(static_cast<std::size_t>(n));
  u_row_last_.resize(static_cast<std::size_t>(n));
  u_col_first_.resize(static_cast<std::size_t>(n));
  l_col_last_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    l_row_first_[i] = std::max(0, i - lower);
    u_row_last_[i] = std::min(n - 1, i + upper);
    u_col_first_[i] = std::max(0, i - upper);
    l_col_last_[i] = std::min(n - 1, i + lower);
  }
}

bool BandedMatrix::factorize() {
  // Raw band: entry (i, j) at d[(i - j + upper_) + j * ld]. Per step k the multipliers of column k
  // are formed first, then each column j of the trailing block is updated (a(i, j) -= l_ik a(k, j)
  // once per (i, j), the same operation as the row-wise loop, in a cache-friendly order).
  double* d = data_.data();
  const int ld = lower_ + upper_ + 1;
  for (int k = 0; k < n_; ++k) {
    const double pivot = d[upper_ + k * ld];
    if (!(std::abs(pivot) > 1e-300) || !std::isfinite(pivot)) return false;
    const int i_end = std::min(n_ - 1, k + lower_);
    // Row k of U is final now; its trailing zeros contribute nothing to the updates.
    int j_end = std::min(n_ - 1, k + upper_);
    while (j_end > k && d[(k - j_end + upper_) + j_end * ld] == 0.0) --j_end;
    double* col_k = d + (upper_ - k) + k * ld;  // col_k[i] = a(i, k)
    int i_first = k + 1, i_last = k;             // rows with a non-zero multiplier span [i_first, i_last]
    for (int i = k + 1; i <= i_end; ++i) {
      if (col_k[i] == 0.0) continue;
      col_k[i] /= pivot;
      if (i_last < i_first) i_first = i;
      i_last = i;
    }
    if (i_last < i_first) continue;
    for (int j = k + 1; j <= j_end; ++j) {
      double* col_j = d + (upper_ - j) + j * ld;  // col_j[i] = a(i, j)
      const double akj = col_j[k];
      if (std::isfinite(akj)) {
        // A zero multiplier changes nothing here (x - 0 * finite == x): no branch, vectorisable.
        for (int i = i_first; i <= i_last; ++i) col_j[i] -= col_k[i] * akj;
      } else {
        for (int i = i_first; i <= i_last; ++i)
          if (col_k[i] != 0.0) col_j[i] -= col_k[i] * akj;
      }
    }
  }
  // Profile of the factors (exact zeros outside it). Column i of the band is contiguous: rows
  // i - upper .. i + lower at d[i * ld + 0 .. ld - 1].
  for (int i = 0; i < n_; ++i) {
    const double* col = d + i * ld + upper_ - i;  // col[r] = a(r, i)
    int cf = std::max(0, i - upper_);
    while (cf < i && col[cf] == 0.0) ++cf;
    u_col_first_[i] = cf;
    int cl = std::min(n_ - 1, i + lower_);
    while (cl > i && col[cl] == 0.0) --cl;
    l_col_last_[i] = cl;
  }
  // Row profiles from the column ones: a(i, j) != 0 with j < i lies in column j's L range.
  for (int i = 0; i < n_; ++i) {
    l_row_first_[i] = i;
    u_row_last_[i] = i;
  }
  for (int j = 0; j < n_; ++j) {
    for (int i = l_col_last_[j]; i > j; --i) l_row_first_[i] = std::min(l_row_first_[i], j);
    for (int i = u_col_first_[j]; i < j; ++i) u_row_last_[i] = std::max(u_row_last_[i], j);
  }
  return true;
}

namespace {

// The sweeps of one triangular solve for C right-hand sides at once; column c's operations are
// exactly those of a single-column sweep, in the same order.
template <int C>
void SolveColumns(const double* d, int n, int upper, int ld, const int* l_row_first,
                  const int* u_row_last, double* const* x) {
  for (int i = 0; i < n; ++i) {
    double xi[C];
    for (int c = 0; c < C; ++c) xi[c] = x[c][i];
    for (int j = l_row_first[i]; j < i; ++j) {
      const double l = d[(i - j + upper) + j * ld];
      for (int c = 0; c < C; ++c) xi[c] -= l * x[c][j];
    }
    for (int c = 0; c < C; ++c) x[c][i] = xi[c];
  }
  for (int i = n - 1; i >= 0; --i) {
    double xi[C];
    for (int c = 0; c < C; ++c) xi[c] = x[c][i];
    for (int j = i + 1; j <= u_row_last[i]; ++j) {
      const double u = d[(i - j + upper) + j * ld];
      for (int c = 0; c < C; ++c) xi[c] -= u * x[c][j];
    }
    const double piv = d[upper + i * ld];
    for (int c = 0; c < C; ++c) x[c][i] = xi[c] / piv;
  }
}

template <int C>
void SolveTransposedColumns(const double* d, int n, int upper, int ld, const int* u_col_first,
                            const int* l_col_last, double* const* x) {
  // A^T = U^T L^T: first U^T z = b (forward), then L^T x = z (backward, unit diagonal).
  for (int i = 0; i < n; ++i) {
    double xi[C];
    for (int c = 0; c < C; ++c) xi[c] = x[c][i];
    for (int j = u_col_first[i]; j < i; ++j) {
      const double u = d[(j - i + upper) + i * ld];
      for (int c = 0; c < C; ++c) xi[c] -= u * x[c][j];
    }
    const double piv = d[upper + i * ld];
    for (int c = 0; c < C; ++c) x[c][i] = xi[c] / piv;
  }
  for (int i = n - 1; i >= 0; --i) {
    double xi[C];
    for (int c = 0; c < C; ++c) xi[c] = x[c][i];
    for (int j = i + 1; j <= l_col_last[i]; ++j) {
      const double l = d[(j - i + upper) + i * ld];
      for (int c = 0; c < C; ++c) xi[c] -= l * x[c][j];
    }
    for (int c = 0; c < C; ++c) x[c][i] = xi[c];
  }
}

}  // namespace

void BandedMatrix::solve(Eigen::Ref<Eigen::MatrixXd> rhs) const {
  const int ld = lower_ + upper_ + 1;
  Eigen::Index col = 0;
  for (; col + 3 <= rhs.cols(); col += 3) {
    double* x[3] = {rhs.col(col).data(), rhs.col(col + 1).data(), rhs.col(col + 2).data()};
    SolveColumns<3>(data_.data(), n_, upper_, ld, l_row_first_.data(), u_row_last_.data(), x);
  }
  for (; col < rhs.cols(); ++col) {
    double* x[1] = {rhs.col(col).data()};
    SolveColumns<1>(data_.data(), n_, upper_, ld, l_row_first_.data(), u_row_last_.data(), x);
  }
}

void BandedMatrix::solve_transposed(Eigen::Ref<Eigen::MatrixXd> rhs) const {
  const int ld = lower_ + upper_ + 1;
  Eigen::Index col = 0;
  for (; col + 3 <= rhs.cols(); col += 3) {
    double* x[3] = {rhs.col(col).data(), rhs.col(col + 1).data(), rhs.col(col + 2).data()};
    SolveTransposedColumns<3>(data_.data(), n_, upper_, ld, u_col_first_.data(), l_col_last_.data(), x);
  }
  for (; col < rhs.cols(); ++col) {
    double* x[1] = {rhs.col(col).data()};
    SolveTransposedColumns<1>(data_.data(), n_, upper_, ld, u_col_first_.data(), l_col_last_.data(), x);
  }
}

}  // namespace spot
