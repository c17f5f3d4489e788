// A square banded matrix with an in-place LU factorisation without pivoting and the two solves
// (A x = b and A^T x = b). Storage and work are linear in the size for a fixed bandwidth. MINCO's
// system (Wang et al., T-RO 2022) is ordered so that its leading minors are non-singular.
#pragma once

#include <cassert>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace spot {

class BandedMatrix {
 public:
  BandedMatrix() = default;
  // An n x n zero matrix with `lower` sub-diagonals and `upper` super-diagonals.
  BandedMatrix(int n, int lower, int upper);
  // Make this an n x n zero matrix with the given band, reusing the storage when the shape is unchanged.
  void reset(int n, int lower, int upper);

  // Size n.
  int size() const { return n_; }
  // Entry (i, j); |i - j| must lie inside the band (checked in debug builds).
  double& operator()(int i, int j) {
    assert(i - j <= lower_ && j - i <= upper_);
    return data_(i - j + upper_, j);
  }
  // Entry (i, j) (read-only).
  double operator()(int i, int j) const {
    assert(i - j <= lower_ && j - i <= upper_);
    return data_(i - j + upper_, j);
  }

  // Factorise in place (A = L U, L unit lower). Returns false on a (near-)zero pivot. Records the
  // non-zero entries of every row and column of the factors, which the solves then visit alone.
  // The elimination skips the operations on the input's structural zeros (same factors as the
  // full-band loop). reuse_plan: the caller guarantees that every entry is finite and that the
  // non-zero entries lie inside the pattern of the last factorize() (same shape) that read it; then
  // that elimination plan is reused without reading the pattern again. reset() to a new shape
  // drops the plan.
  bool factorize(bool reuse_plan = false);
  // Solve A X = B in place (B: n x k), after factorize().
  void solve(Eigen::Ref<Eigen::MatrixXd> rhs) const;
  // Solve A^T X = B in place, after factorize().
  void solve_transposed(Eigen::Ref<Eigen::MatrixXd> rhs) const;

 private:
  // Off-diagonal entries of the factors that one row (or column) of a triangular sweep visits:
  // term k of line i is entry `offset` of the raw band times x[index], terms in ascending index.
  struct Term {
    int index = 0;
    int offset = 0;
  };
  struct Sweep {
    std::vector<int> begin;  // line i: terms[begin[i], begin[i + 1])
    std::vector<Term> terms;
  };
  int n_ = 0;
  int lower_ = 0;
  int upper_ = 0;
  // Entry (i, j) stored at data_(i - j + upper_, j): an (upper + lower + 1) x n array.
  Eigen::MatrixXd data_;
  // Non-zero entries of the factors after factorize(): rows of L and of U (solve), columns of U and
  // of L (solve_transposed).
  Sweep l_rows_, u_rows_, u_cols_, l_cols_;
  // Elimination plan of factorize() for the pattern it last read (one bit per band entry of a
  // column): per step k the rows i > k with a(i, k) != 0 (plan_rows_[rows_begin, rows_end)) and the
  // columns j > k with a(k, j) != 0 (plan_cols_[cols_begin, cols_end)), fill-in included.
  struct PlanStep {
    int rows_begin = 0, rows_end = 0;
    int cols_begin = 0, cols_end = 0;
  };
  std::vector<PlanStep> plan_steps_;
  std::vector<int> plan_rows_, plan_cols_;
  std::vector<std::uint64_t> pattern_scratch_;
  bool plan_ready_ = false;
  // Structural pattern of the plan's factors (bit i - j + upper of column j), and whether the sweeps
  // hold it.
  std::vector<std::uint64_t> plan_factor_pattern_;
  bool sweeps_from_plan_ = false;
  // The input's non-zero pattern into mask; false when an entry is not finite.
  bool input_pattern(std::vector<std::uint64_t>* mask) const;
  // Symbolic elimination of the pattern into plan_steps_ / plan_rows_ / plan_cols_ and
  // plan_factor_pattern_.
  void build_plan(const std::vector<std::uint64_t>& mask);
  // The four sweeps from a predicate nz(i, j) over the band's entries.
  template <class NonZero>
  void build_sweeps(const NonZero& nz);
};

}  // namespace spot
