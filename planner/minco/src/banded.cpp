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
  // The profile vectors are only sized here: factorize() sets them (or keeps the plan's).
  if (n != n_ || lower != lower_ || upper != upper_) plan_ready_ = profile_from_plan_ = false;
  n_ = n;
  lower_ = lower;
  upper_ = upper;
  if (data_.rows() != lower + upper + 1 || data_.cols() != n) data_.resize(lower + upper + 1, n);
  data_.setZero();
  l_row_first_.resize(static_cast<std::size_t>(n));
  u_row_last_.resize(static_cast<std::size_t>(n));
  u_col_first_.resize(static_cast<std::size_t>(n));
  l_col_last_.resize(static_cast<std::size_t>(n));
}

bool BandedMatrix::input_pattern(std::vector<std::uint64_t>* mask) const {
  // One bit per band entry of a column (ld <= 64), set where the entry is non-zero.
  const double* d = data_.data();
  const int ld = lower_ + upper_ + 1;
  mask->resize(static_cast<std::size_t>(n_));
  bool finite = true;
  for (int j = 0; j < n_; ++j) {
    std::uint64_t m = 0;
    const double* col = d + static_cast<std::ptrdiff_t>(j) * ld;
    for (int r = 0; r < ld; ++r) {
      m |= static_cast<std::uint64_t>(col[r] != 0.0) << r;
      finite = finite && std::isfinite(col[r]);
    }
    (*mask)[static_cast<std::size_t>(j)] = m;
  }
  return finite;
}

void BandedMatrix::build_plan(const std::vector<std::uint64_t>& mask) {
  // Symbolic LU on the band's non-zero pattern: step k touches the rows i > k with a(i, k) != 0
  // (their span) and the columns j > k with a(k, j) != 0; every (i, j) of them may fill in.
  std::vector<std::uint64_t> nz = mask;  // bit (i - j + upper) of column j
  auto is_nz = [&](int i, int j) { return (nz[static_cast<std::size_t>(j)] >> (i - j + upper_)) & 1u; };
  plan_steps_.assign(static_cast<std::size_t>(n_), PlanStep{});
  plan_cols_.clear();
  for (int k = 0; k < n_; ++k) {
    PlanStep& st = plan_steps_[static_cast<std::size_t>(k)];
    st.i_first = k + 1;
    st.i_last = k;
    for (int i = k + 1; i <= std::min(n_ - 1, k + lower_); ++i) {
      if (!is_nz(i, k)) continue;
      if (st.i_last < st.i_first) st.i_first = i;
      st.i_last = i;
    }
    st.cols_begin = static_cast<int>(plan_cols_.size());
    if (st.i_last >= st.i_first) {
      for (int j = k + 1; j <= std::min(n_ - 1, k + upper_); ++j) {
        if (!is_nz(k, j)) continue;
        plan_cols_.push_back(j);
        for (int i = st.i_first; i <= st.i_last; ++i) nz[static_cast<std::size_t>(j)] |= std::uint64_t{1} << (i - j + upper_);
      }
    }
    st.cols_end = static_cast<int>(plan_cols_.size());
  }
  // Structural profile of the factors (a superset of the exact non-zeros of any input with this
  // pattern: the extra terms of the solves are exact zeros).
  plan_u_col_first_.resize(static_cast<std::size_t>(n_));
  plan_l_col_last_.resize(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    int cf = std::max(0, i - upper_);
    while (cf < i && !is_nz(cf, i)) ++cf;
    plan_u_col_first_[static_cast<std::size_t>(i)] = cf;
    int cl = std::min(n_ - 1, i + lower_);
    while (cl > i && !is_nz(cl, i)) --cl;
    plan_l_col_last_[static_cast<std::size_t>(i)] = cl;
  }
}

bool BandedMatrix::factorize(bool reuse_plan) {
  // Raw band: entry (i, j) at d[(i - j + upper_) + j * ld]. Per step k the multipliers of column k
  // are formed first, then each column j of the trailing block is updated (a(i, j) -= l_ik a(k, j)
  // once per (i, j), the same operation as the row-wise loop, in a cache-friendly order).
  //
  // The steps follow a plan made from the non-zero pattern of the input (build_plan): the columns
  // j with a(k, j) == 0 and the rows outside the span of non-zero multipliers are skipped. Every
  // skipped operation is x - 0 * y or x - l * 0 with finite operands, an identity, so the factors
  // are those of the full-band loop. Reading the pattern costs about as much as the elimination, so
  // a caller whose pattern is structural (MINCO's, for every set of durations) reuses the plan;
  // inputs with a non-finite entry take the full loop.
  double* d = data_.data();
  const int ld = lower_ + upper_ + 1;
  bool planned = reuse_plan && plan_ready_;
  if (!planned) {
    plan_ready_ = profile_from_plan_ = false;
    if (ld <= 64 && input_pattern(&pattern_scratch_)) {
      build_plan(pattern_scratch_);
      plan_ready_ = planned = true;
    }
  }
  for (int k = 0; k < n_; ++k) {
    const double pivot = d[upper_ + k * ld];
    if (!(std::abs(pivot) > 1e-300) || !std::isfinite(pivot)) return false;
    double* col_k = d + (upper_ - k) + k * ld;  // col_k[i] = a(i, k)
    if (planned) {
      const PlanStep& st = plan_steps_[static_cast<std::size_t>(k)];
      if (st.i_last < st.i_first) continue;
      for (int i = st.i_first; i <= st.i_last; ++i) {
        if (col_k[i] != 0.0) col_k[i] /= pivot;
      }
      for (int c = st.cols_begin; c < st.cols_end; ++c) {
        const int j = plan_cols_[static_cast<std::size_t>(c)];
        double* col_j = d + (upper_ - j) + j * ld;
        const double akj = col_j[k];
        if (std::isfinite(akj)) {
          for (int i = st.i_first; i <= st.i_last; ++i) col_j[i] -= col_k[i] * akj;
        } else {
          for (int i = st.i_first; i <= st.i_last; ++i)
            if (col_k[i] != 0.0) col_j[i] -= col_k[i] * akj;
        }
      }
      continue;
    }
    const int i_end = std::min(n_ - 1, k + lower_);
    // Row k of U is final now; its trailing zeros contribute nothing to the updates.
    int j_end = std::min(n_ - 1, k + upper_);
    while (j_end > k && d[(k - j_end + upper_) + j_end * ld] == 0.0) --j_end;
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
  if (planned) {
    // The plan's structural profile (row profiles below are derived from it as for the exact one).
    if (!profile_from_plan_) {
      u_col_first_ = plan_u_col_first_;
      l_col_last_ = plan_l_col_last_;
      derive_row_profile();
      profile_from_plan_ = true;
    }
    return true;
  }
  profile_from_plan_ = false;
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
  derive_row_profile();
  return true;
}

void BandedMatrix::derive_row_profile() {
  // Row profiles from the column ones: a(i, j) != 0 with j < i lies in column j's L range.
  for (int i = 0; i < n_; ++i) {
    l_row_first_[i] = i;
    u_row_last_[i] = i;
  }
  for (int j = 0; j < n_; ++j) {
    for (int i = l_col_last_[j]; i > j; --i) l_row_first_[i] = std::min(l_row_first_[i], j);
    for (int i = u_col_first_[j]; i < j; ++i) u_row_last_[i] = std::max(u_row_last_[i], j);
  }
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
