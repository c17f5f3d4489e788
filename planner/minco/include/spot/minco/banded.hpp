// A square banded matrix with an in-place LU factorisation without pivoting and the two solves
// (A x = b and A^T x = b). Storage and work are linear in the size for a fixed bandwidth. MINCO's
// system (Wang et al., T-RO 2022) is ordered so that its leading minors are non-singular.
#pragma once

#include <Eigen/Core>

namespace spot {

class BandedMatrix {
 public:
  BandedMatrix() = default;
  // An n x n zero matrix with `lower` sub-diagonals and `upper` super-diagonals.
  BandedMatrix(int n, int lower, int upper);

  // Size n.
  int size() const { return n_; }
  // Entry (i, j); |i - j| must lie inside the band (checked in debug builds).
  double& operator()(int i, int j);
  // Entry (i, j) (read-only).
  double operator()(int i, int j) const;

  // Factorise in place (A = L U, L unit lower). Returns false on a (near-)zero pivot.
  bool factorize();
  // Solve A X = B in place (B: n x k), after factorize().
  void solve(Eigen::Ref<Eigen::MatrixXd> rhs) const;
  // Solve A^T X = B in place, after factorize().
  void solve_transposed(Eigen::Ref<Eigen::MatrixXd> rhs) const;

 private:
  int n_ = 0;
  int lower_ = 0;
  int upper_ = 0;
  // Entry (i, j) stored at data_(i - j + upper_, j): an (upper + lower + 1) x n array.
  Eigen::MatrixXd data_;
};

}  // namespace spot
