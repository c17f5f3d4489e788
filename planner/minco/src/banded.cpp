// Banded LU without pivoting (GCOPTER's choice for MINCO): MINCO's rows are ordered so that every
// diagonal entry is a structural pivot (k!, T^(2s-1) or -k!), which keeps the factors inside the band
// and the work at O(n (lower) (upper)).
//
// Why the exact non-zero pattern: MINCO's band is mostly structural zeros (a head row has one entry,
// a waypoint row 2s of 4s + 1), and also inside each row's span: row 5 of a minimum-jerk system,
// after elimination, has U entries in columns 9 and 10 only. A sweep that visits a zero term still
// waits for that term's unknown, so a solve over contiguous row ranges is one dependency chain
// through every unknown (each back-substitution row starts with x[i + 1] and ends with a division):
// that latency, not the instruction count, made the earlier profile-range solve 1.3x slower than
// GCOPTER's (which tests every entry but subtracts only the non-zero ones). So factorize() records
// the factors' non-zero entries per row and per column (Sweep) and the solves visit those alone,
// in ascending column order as before. The elimination likewise updates only the rows with a
// structurally non-zero multiplier. Every skipped term is x - 0 * y with finite y, which is x (up to
// the sign of a zero x), so the results are those of the full-band loops, bit for bit.
#include "spot/minco/banded.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace spot {

namespace {

// The planned elimination (see factorize()). A function of its own over raw pointers: inlined in
// factorize(), beside the unplanned loop, the compiler kept the plan's pointers and counters in
// stack slots, which made the whole MINCO call 12 % slower.
template <class Step>
bool EliminateByPlan(double* d, int n, int upper, int ld, const Step* steps, const int* plan_rows,
                     const int* plan_cols) {
  for (int k = 0; k < n; ++k) {
    const double pivot = d[upper + k * ld];
    if (!(std::abs(pivot) > 1e-300) || !std::isfinite(pivot)) return false;
    double* col_k = d + (upper - k) + k * ld;  // col_k[i] = a(i, k)
    const Step st = steps[k];
    const int* rows = plan_rows + st.rows_begin;
    const int n_rows = st.rows_end - st.rows_begin;
    for (int r = 0; r < n_rows; ++r) {
      if (col_k[rows[r]] != 0.0) col_k[rows[r]] /= pivot;
    }
    for (int c = st.cols_begin; c < st.cols_end; ++c) {
      const int j = plan_cols[c];
      double* col_j = d + (upper - j) + j * ld;  // col_j[i] = a(i, j)
      const double akj = col_j[k];
      if (std::isfinite(akj)) {
        for (int r = 0; r < n_rows; ++r) col_j[rows[r]] -= col_k[rows[r]] * akj;
      } else {
        for (int r = 0; r < n_rows; ++r)
          if (col_k[rows[r]] != 0.0) col_j[rows[r]] -= col_k[rows[r]] * akj;
      }
    }
  }
  return true;
}

// The full-band elimination for inputs without a plan: the rows between the first and the last
// non-zero multiplier, the columns up to row k's last non-zero.
bool EliminateBand(double* d, int n, int lower, int upper, int ld) {
  for (int k = 0; k < n; ++k) {
    const double pivot = d[upper + k * ld];
    if (!(std::abs(pivot) > 1e-300) || !std::isfinite(pivot)) return false;
    double* col_k = d + (upper - k) + k * ld;  // col_k[i] = a(i, k)
    const int i_end = std::min(n - 1, k + lower);
    // Row k of U is final now; its trailing zeros contribute nothing to the updates.
    int j_end = std::min(n - 1, k + upper);
    while (j_end > k && d[(k - j_end + upper) + j_end * ld] == 0.0) --j_end;
    int i_first = k + 1, i_last = k;             // rows with a non-zero multiplier span [i_first, i_last]
    for (int i = k + 1; i <= i_end; ++i) {
      if (col_k[i] == 0.0) continue;
      col_k[i] /= pivot;
      if (i_last < i_first) i_first = i;
      i_last = i;
    }
    if (i_last < i_first) continue;
    for (int j = k + 1; j <= j_end; ++j) {
      double* col_j = d + (upper - j) + j * ld;  // col_j[i] = a(i, j)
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
  return true;
}

}  // namespace

BandedMatrix::BandedMatrix(int n, int lower, int upper) { reset(n, lower, upper); }

void BandedMatrix::reset(int n, int lower, int upper) {
  if (n != n_ || lower != lower_ || upper != upper_) plan_ready_ = sweeps_from_plan_ = false;
  n_ = n;
  lower_ = lower;
  upper_ = upper;
  if (data_.rows() != lower + upper + 1 || data_.cols() != n) data_.resize(lower + upper + 1, n);
  data_.setZero();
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
  // and the columns j > k with a(k, j) != 0; every such (i, j) may fill in.
  std::vector<std::uint64_t>& nz = plan_factor_pattern_;  // bit (i - j + upper) of column j
  nz = mask;
  auto is_nz = [&](int i, int j) { return (nz[static_cast<std::size_t>(j)] >> (i - j + upper_)) & 1u; };
  plan_steps_.assign(static_cast<std::size_t>(n_), PlanStep{});
  plan_rows_.clear();
  plan_cols_.clear();
  for (int k = 0; k < n_; ++k) {
    PlanStep& st = plan_steps_[static_cast<std::size_t>(k)];
    st.rows_begin = static_cast<int>(plan_rows_.size());
    for (int i = k + 1; i <= std::min(n_ - 1, k + lower_); ++i)
      if (is_nz(i, k)) plan_rows_.push_back(i);
    st.rows_end = static_cast<int>(plan_rows_.size());
    st.cols_begin = static_cast<int>(plan_cols_.size());
    if (st.rows_end > st.rows_begin) {
      for (int j = k + 1; j <= std::min(n_ - 1, k + upper_); ++j) {
        if (!is_nz(k, j)) continue;
        plan_cols_.push_back(j);
        for (int r = st.rows_begin; r < st.rows_end; ++r)
          nz[static_cast<std::size_t>(j)] |= std::uint64_t{1} << (plan_rows_[static_cast<std::size_t>(r)] - j + upper_);
      }
    }
    st.cols_end = static_cast<int>(plan_cols_.size());
  }
}

template <class NonZero>
void BandedMatrix::build_sweeps(const NonZero& nz) {
  const int ld = lower_ + upper_ + 1;
  auto offset = [&](int i, int j) { return (i - j + upper_) + j * ld; };
  for (Sweep* s : {&l_rows_, &u_rows_, &u_cols_, &l_cols_}) {
    s->begin.assign(1, 0);
    s->terms.clear();
  }
  for (int i = 0; i < n_; ++i) {
    for (int j = std::max(0, i - lower_); j < i; ++j)  // row i of L
      if (nz(i, j)) l_rows_.terms.push_back({j, offset(i, j)});
    for (int j = i + 1; j <= std::min(n_ - 1, i + upper_); ++j)  // row i of U
      if (nz(i, j)) u_rows_.terms.push_back({j, offset(i, j)});
    for (int j = std::max(0, i - upper_); j < i; ++j)  // column i of U
      if (nz(j, i)) u_cols_.terms.push_back({j, offset(j, i)});
    for (int j = i + 1; j <= std::min(n_ - 1, i + lower_); ++j)  // column i of L
      if (nz(j, i)) l_cols_.terms.push_back({j, offset(j, i)});
    for (Sweep* s : {&l_rows_, &u_rows_, &u_cols_, &l_cols_}) s->begin.push_back(static_cast<int>(s->terms.size()));
  }
}

bool BandedMatrix::factorize(bool reuse_plan) {
  // Raw band: entry (i, j) at d[(i - j + upper_) + j * ld]. Per step k the multipliers of column k
  // are formed first, then each column j of the trailing block is updated (a(i, j) -= l_ik a(k, j)
  // once per (i, j), the same operation as the row-wise loop, in a cache-friendly order).
  //
  // The steps follow a plan made from the non-zero pattern of the input (build_plan): only the
  // rows with a structurally non-zero multiplier and the columns j with a(k, j) != 0 are updated.
  // Reading the pattern costs about as much as the elimination, so a caller whose pattern is
  // structural (MINCO's, for every set of durations) reuses the plan; inputs with a non-finite
  // entry take the full loop.
  double* d = data_.data();
  const int ld = lower_ + upper_ + 1;
  // A plan of this shape exists: a moved-from matrix keeps its flags and shape but not its plan's
  // arrays (a reset to the same shape would otherwise eliminate by an empty plan).
  bool planned = reuse_plan && plan_ready_ && plan_steps_.size() == static_cast<std::size_t>(n_);
  if (!planned) {
    plan_ready_ = sweeps_from_plan_ = false;
    if (ld <= 64 && input_pattern(&pattern_scratch_)) {
      build_plan(pattern_scratch_);
      plan_ready_ = planned = true;
    }
  }
  if (planned ? !EliminateByPlan(d, n_, upper_, ld, plan_steps_.data(), plan_rows_.data(), plan_cols_.data())
              : !EliminateBand(d, n_, lower_, upper_, ld))
    return false;
  if (planned) {
    // The plan's structural pattern (a superset of the factors' non-zeros for any input inside
    // the plan's pattern: the extra terms of the solves are exact zeros), built into sweeps once.
    if (!sweeps_from_plan_) {
      build_sweeps([&](int i, int j) {
        return ((plan_factor_pattern_[static_cast<std::size_t>(j)] >> (i - j + upper_)) & 1u) != 0;
      });
      sweeps_from_plan_ = true;
    }
    return true;
  }
  sweeps_from_plan_ = false;
  build_sweeps([&](int i, int j) { return d[(i - j + upper_) + j * ld] != 0.0; });
  return true;
}

namespace {

// One triangular sweep for C right-hand sides at once: line i (in the sweep's direction) is
// x[i] = (x[i] - sum over its terms, in ascending index, of v * x[index]) [/ pivot i]. Column c's
// operations are exactly those of a single-column sweep, in the same order.
template <int C, bool kForward, bool kDivide, class TermT>
void RunSweep(const double* d, int n, int upper, int ld, const int* begin, const TermT* terms,
              double* const* x) {
  for (int step = 0; step < n; ++step) {
    const int i = kForward ? step : n - 1 - step;
    double xi[C];
    for (int c = 0; c < C; ++c) xi[c] = x[c][i];
    for (int t = begin[i]; t < begin[i + 1]; ++t) {
      const double v = d[terms[t].offset];
      const int j = terms[t].index;
      for (int c = 0; c < C; ++c) xi[c] -= v * x[c][j];
    }
    if (kDivide) {
      const double piv = d[upper + i * ld];
      for (int c = 0; c < C; ++c) xi[c] /= piv;
    }
    for (int c = 0; c < C; ++c) x[c][i] = xi[c];
  }
}

}  // namespace

void BandedMatrix::solve(Eigen::Ref<Eigen::MatrixXd> rhs) const {
  // L y = b (forward, unit diagonal), then U x = y (backward).
  const int ld = lower_ + upper_ + 1;
  const double* d = data_.data();
  Eigen::Index col = 0;
  for (; col + 3 <= rhs.cols(); col += 3) {
    double* x[3] = {rhs.col(col).data(), rhs.col(col + 1).data(), rhs.col(col + 2).data()};
    RunSweep<3, true, false>(d, n_, upper_, ld, l_rows_.begin.data(), l_rows_.terms.data(), x);
    RunSweep<3, false, true>(d, n_, upper_, ld, u_rows_.begin.data(), u_rows_.terms.data(), x);
  }
  for (; col < rhs.cols(); ++col) {
    double* x[1] = {rhs.col(col).data()};
    RunSweep<1, true, false>(d, n_, upper_, ld, l_rows_.begin.data(), l_rows_.terms.data(), x);
    RunSweep<1, false, true>(d, n_, upper_, ld, u_rows_.begin.data(), u_rows_.terms.data(), x);
  }
}

void BandedMatrix::solve_transposed(Eigen::Ref<Eigen::MatrixXd> rhs) const {
  // A^T = U^T L^T: first U^T z = b (forward), then L^T x = z (backward, unit diagonal).
  const int ld = lower_ + upper_ + 1;
  const double* d = data_.data();
  Eigen::Index col = 0;
  for (; col + 3 <= rhs.cols(); col += 3) {
    double* x[3] = {rhs.col(col).data(), rhs.col(col + 1).data(), rhs.col(col + 2).data()};
    RunSweep<3, true, true>(d, n_, upper_, ld, u_cols_.begin.data(), u_cols_.terms.data(), x);
    RunSweep<3, false, false>(d, n_, upper_, ld, l_cols_.begin.data(), l_cols_.terms.data(), x);
  }
  for (; col < rhs.cols(); ++col) {
    double* x[1] = {rhs.col(col).data()};
    RunSweep<1, true, true>(d, n_, upper_, ld, u_cols_.begin.data(), u_cols_.terms.data(), x);
    RunSweep<1, false, false>(d, n_, upper_, ld, l_cols_.begin.data(), l_cols_.terms.data(), x);
  }
}

}  // namespace spot
