// MINCO against a dense KKT solve of the same QP, continuity, boundary conditions, and gradients
// against central finite differences; the banded solver against a dense one.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>

#include "spot/core/rng.hpp"
#include "spot/minco/banded.hpp"
#include "spot/minco/minco.hpp"

namespace spot {
namespace {

double Ff(int p, int k) {
  if (k > p) return 0.0;
  double r = 1.0;
  for (int i = p - k + 1; i <= p; ++i) r *= i;
  return r;
}

template <int S>
struct RandomProblem {
  typename Minco<S>::Boundary head, tail;
  Eigen::Matrix3Xd q;
  Eigen::VectorXd t;
  int n = 0;
};

template <int S>
RandomProblem<S> MakeProblem(Rng& rng, int n) {
  RandomProblem<S> p;
  p.n = n;
  for (int i = 0; i < 3 * S; ++i) {
    p.head(i) = rng.uniform(-1, 1);
    p.tail(i) = rng.uniform(-1, 1);
  }
  p.q.resize(3, n - 1);
  for (int i = 0; i < 3 * (n - 1); ++i) p.q(i) = rng.uniform(-3, 3);
  p.t.resize(n);
  for (int i = 0; i < n; ++i) p.t(i) = rng.uniform(0.5, 2.0);
  return p;
}

// Dense oracle: min sum_i int |p^(s)|^2 over degree-(2s-1) pieces, with head/tail derivatives
// 0..s-1, waypoints, and C^(s-1) continuity (the variational class); KKT solved by full-pivot LU.
template <int S>
Eigen::MatrixXd DenseSolve(const RandomProblem<S>& pr) {
  const int kc = 2 * S, n = pr.n, dim = kc * n;
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(dim, dim);
  for (int i = 0; i < n; ++i)
    for (int a = S; a < kc; ++a)
      for (int b = S; b < kc; ++b)
        q(kc * i + a, kc * i + b) = Ff(a, S) * Ff(b, S) * std::pow(pr.t(i), a + b - 2 * S + 1) / (a + b - 2 * S + 1);
  std::vector<Eigen::VectorXd> rows;
  std::vector<Eigen::RowVector3d> rhs;
  auto deriv = [&](int piece, int k, double tau) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(dim);
    for (int p = k; p < kc; ++p) r(kc * piece + p) = Ff(p, k) * std::pow(tau, p - k);
    return r;
  };
  for (int k = 0; k < S; ++k) { rows.push_back(deriv(0, k, 0.0)); rhs.push_back(pr.head.col(k).transpose()); }
  for (int i = 0; i + 1 < n; ++i) {
    rows.push_back(deriv(i, 0, pr.t(i)));
    rhs.push_back(pr.q.col(i).transpose());
    for (int k = 0; k < S; ++k) {
      rows.push_back(deriv(i, k, pr.t(i)) - deriv(i + 1, k, 0.0));
      rhs.push_back(Eigen::RowVector3d::Zero());
    }
  }
  for (int k = 0; k < S; ++k) { rows.push_back(deriv(n - 1, k, pr.t(n - 1))); rhs.push_back(pr.tail.col(k).transpose()); }
  const int m = static_cast<int>(rows.size());
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(dim + m, dim + m);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(dim + m, 3);
  kkt.topLeftCorner(dim, dim) = 2.0 * q;
  for (int r = 0; r < m; ++r) {
    kkt.block(dim + r, 0, 1, dim) = rows[r].transpose();
    kkt.block(0, dim + r, dim, 1) = rows[r];
    b.row(dim + r) = rhs[r];
  }
  return kkt.fullPivLu().solve(b).topRows(dim);
}

template <int S>
void CheckAgainstDense(std::uint64_t seed) {
  Rng rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomProblem<S> pr = MakeProblem<S>(rng, 1 + static_cast<int>(rng.uniform_int(6)));
    Minco<S> m;
    m.set_conditions(pr.head, pr.tail, pr.n);
    ASSERT_TRUE(m.set_parameters(pr.q, pr.t));
    const Eigen::MatrixXd dense = DenseSolve<S>(pr);
    const double scale = 1.0 + dense.cwiseAbs().maxCoeff();
    EXPECT_LT((Eigen::MatrixXd(m.coeffs()) - dense).cwiseAbs().maxCoeff(), 1e-8 * scale) << "trial " << trial;
  }
}

TEST(Minco, JerkSolutionEqualsDenseKktSolve) { CheckAgainstDense<3>(1); }
TEST(Minco, SnapSolutionEqualsDenseKktSolve) { CheckAgainstDense<4>(2); }

template <int S>
void CheckContinuityAndBoundary(std::uint64_t seed) {
  Rng rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomProblem<S> pr = MakeProblem<S>(rng, 2 + static_cast<int>(rng.uniform_int(6)));
    Minco<S> m;
    m.set_conditions(pr.head, pr.tail, pr.n);
    ASSERT_TRUE(m.set_parameters(pr.q, pr.t));
    const PiecewisePolynomial traj = m.trajectory(3.0);
    ASSERT_EQ(traj.num_pieces(), pr.n);
    ASSERT_EQ(traj.degree(), 2 * S - 1);
    for (int k = 0; k < S; ++k) {
      EXPECT_LT((traj.evaluate(3.0, k) - pr.head.col(k)).norm(), 1e-9);
      EXPECT_LT((traj.evaluate(traj.t_end(), k) - pr.tail.col(k)).norm(), 1e-9 * (1 + pr.tail.col(k).norm()));
    }
    // C^(2s-2) at every junction: evaluate both pieces from their own coefficients.
    const auto& c = traj.coeffs();
    for (int i = 0; i + 1 < pr.n; ++i) {
      for (int k = 0; k <= 2 * S - 2; ++k) {
        Vec3 left = Vec3::Zero();
        for (int p = k; p < 2 * S; ++p) left += Ff(p, k) * std::pow(pr.t(i), p - k) * c[i].col(p);
        const Vec3 right = Ff(k, k) * c[i + 1].col(k);
        EXPECT_LT((left - right).norm(), 1e-8 * (1.0 + right.norm())) << "junction " << i << " derivative " << k;
      }
      EXPECT_LT((traj.position(traj.breaks()[i + 1]) - pr.q.col(i)).norm(), 1e-9 * (1 + pr.q.col(i).norm()));
    }
  }
}

TEST(Minco, JerkTrajectoryIsC4AndMeetsBoundaryStates) { CheckContinuityAndBoundary<3>(3); }
TEST(Minco, SnapTrajectoryIsC6AndMeetsBoundaryStates) { CheckContinuityAndBoundary<4>(4); }

// A smooth test cost on top of the energy: K = E + sum_r w_r . c_r + 0.5 |c|^2 h.
template <int S>
double TestCost(Minco<S>& m, const Eigen::MatrixX3d& w, double h, Eigen::MatrixX3d* gc, Eigen::VectorXd* gt) {
  const Eigen::MatrixX3d& c = m.coeffs();
  const double k = m.energy() + (w.array() * c.array()).sum() + 0.5 * h * c.squaredNorm();
  if (gc) {
    *gc = w + h * c;
    m.add_energy_grad_coeffs(gc);
  }
  if (gt) {
    *gt = Eigen::VectorXd::Zero(m.pieces());
    m.add_energy_grad_durations(gt);
  }
  return k;
}

template <int S>
void CheckGradients(std::uint64_t seed) {
  Rng rng(seed);
  for (int trial = 0; trial < 10; ++trial) {
    const RandomProblem<S> pr = MakeProblem<S>(rng, 2 + static_cast<int>(rng.uniform_int(5)));
    Minco<S> m;
    m.set_conditions(pr.head, pr.tail, pr.n);
    ASSERT_TRUE(m.set_parameters(pr.q, pr.t));
    Eigen::MatrixX3d w(2 * S * pr.n, 3);
    for (int i = 0; i < w.size(); ++i) w(i) = rng.uniform(-1, 1);
    Eigen::MatrixX3d gc;
    Eigen::VectorXd gt_partial, gt;
    Eigen::Matrix3Xd gq;
    typename Minco<S>::Boundary gh, gtail;
    TestCost<S>(m, w, 0.3, &gc, &gt_partial);
    m.propagate_grad(gc, gt_partial, &gq, &gt);
    // The same adjoint solve with the boundary gradients: q and T's gradients unchanged.
    Eigen::VectorXd gt_b;
    Eigen::Matrix3Xd gq_b;
    m.propagate_grad(gc, gt_partial, &gq_b, &gt_b, &gh, &gtail);
    EXPECT_EQ(gq_b, gq);
    EXPECT_EQ(gt_b, gt);
    auto cost_with = [&](const Eigen::Matrix3Xd& q, const Eigen::VectorXd& t, const typename Minco<S>::Boundary& head,
                         const typename Minco<S>::Boundary& tail) {
      Minco<S> mm;
      mm.set_conditions(head, tail, pr.n);
      EXPECT_TRUE(mm.set_parameters(q, t));
      return TestCost<S>(mm, w, 0.3, nullptr, nullptr);
    };
    auto cost_at = [&](const Eigen::Matrix3Xd& q, const Eigen::VectorXd& t) { return cost_with(q, t, pr.head, pr.tail); };
    // The cost is quadratic in q, so central differences are exact up to roundoff: a large step.
    double h = 1e-2;
    for (int i = 0; i < gq.size(); ++i) {
      Eigen::Matrix3Xd qp = pr.q, qm = pr.q;
      qp(i) += h;
      qm(i) -= h;
      const double fd = (cost_at(qp, pr.t) - cost_at(qm, pr.t)) / (2 * h);
      EXPECT_NEAR(gq(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "q " << i;
    }
    h = 1e-5;
    for (int i = 0; i < pr.n; ++i) {
      Eigen::VectorXd tp = pr.t, tm = pr.t;
      tp(i) += h;
      tm(i) -= h;
      const double fd = (cost_at(pr.q, tp) - cost_at(pr.q, tm)) / (2 * h);
      EXPECT_NEAR(gt(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "T " << i;
    }
    // dK/d(head), dK/d(tail): every derivative of both boundary states (quadratic too: a large step).
    h = 1e-2;
    for (int i = 0; i < gh.size(); ++i) {
      typename Minco<S>::Boundary hp = pr.head, hm = pr.head, tp = pr.tail, tm = pr.tail;
      hp(i) += h;
      hm(i) -= h;
      tp(i) += h;
      tm(i) -= h;
      const double fdh = (cost_with(pr.q, pr.t, hp, pr.tail) - cost_with(pr.q, pr.t, hm, pr.tail)) / (2 * h);
      const double fdt = (cost_with(pr.q, pr.t, pr.head, tp) - cost_with(pr.q, pr.t, pr.head, tm)) / (2 * h);
      EXPECT_NEAR(gh(i), fdh, 1e-5 * std::max(1.0, std::abs(fdh))) << "head " << i;
      EXPECT_NEAR(gtail(i), fdt, 1e-5 * std::max(1.0, std::abs(fdt))) << "tail " << i;
    }
  }
}

TEST(Minco, JerkGradientsMatchFiniteDifferences) { CheckGradients<3>(5); }
TEST(Minco, SnapGradientsMatchFiniteDifferences) { CheckGradients<4>(6); }

TEST(Minco, EnergyMatchesQuadratureOfSquaredJerk) {
  Rng rng(8);
  const RandomProblem<3> pr = MakeProblem<3>(rng, 4);
  Minco<3> m;
  m.set_conditions(pr.head, pr.tail, pr.n);
  ASSERT_TRUE(m.set_parameters(pr.q, pr.t));
  const PiecewisePolynomial traj = m.trajectory(0.0);
  double e = 0.0;
  const int steps = 20000;  // composite Simpson over the whole duration
  const double hstep = traj.duration() / steps;
  for (int k = 0; k <= steps; ++k) {
    const double wgt = (k == 0 || k == steps) ? 1 : (k % 2 ? 4 : 2);
    // evaluate inside the piece to avoid the one-sided value at breaks
    e += wgt * traj.jerk(std::min(k * hstep, traj.t_end() - 1e-12)).squaredNorm();
  }
  e *= hstep / 3.0;
  EXPECT_NEAR(m.energy(), e, 1e-3 * e);
}

TEST(Banded, SolvesMatchDenseLu) {
  Rng rng(9);
  const int n = 40, lo = 5, up = 3;
  BandedMatrix band(n, lo, up);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) {
      const double v = (i == j) ? 10.0 + rng.uniform() : rng.uniform(-1, 1);
      band(i, j) = v;
      dense(i, j) = v;
    }
  Eigen::MatrixXd b(n, 3);
  for (int i = 0; i < b.size(); ++i) b(i) = rng.uniform(-1, 1);
  ASSERT_TRUE(band.factorize());
  Eigen::MatrixXd x = b, y = b;
  band.solve(x);
  band.solve_transposed(y);
  EXPECT_LT((dense * x - b).norm(), 1e-12);
  EXPECT_LT((dense.transpose() * y - b).norm(), 1e-12);
}

TEST(Banded, SolvesWithStructuralZerosMatchDenseLuForOneToFourColumns) {
  // A band with holes (as MINCO's: most in-band entries are zero), so the profile-limited sweeps
  // are exercised; every column count goes through the fused (3) and single-column paths.
  Rng rng(21);
  const int n = 48, lo = 6, up = 6;
  BandedMatrix band(n, lo, up);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) {
      if (i != j && rng.uniform() < 0.6) continue;
      const double v = (i == j) ? 10.0 + rng.uniform() : rng.uniform(-1, 1);
      band(i, j) = v;
      dense(i, j) = v;
    }
  ASSERT_TRUE(band.factorize());
  for (int cols = 1; cols <= 4; ++cols) {
    Eigen::MatrixXd b(n, cols);
    for (int i = 0; i < b.size(); ++i) b(i) = rng.uniform(-1, 1);
    Eigen::MatrixXd x = b, y = b;
    band.solve(x);
    band.solve_transposed(y);
    EXPECT_LT((dense * x - b).norm(), 1e-12) << cols;
    EXPECT_LT((dense.transpose() * y - b).norm(), 1e-12) << cols;
  }
}

// A band with holes, entry (i, j) kept with probability keep (the diagonal always).
BandedMatrix HoleyBand(int n, int lo, int up, double keep, Rng* rng, Eigen::MatrixXd* dense) {
  BandedMatrix band(n, lo, up);
  *dense = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) {
      if (i != j && rng->uniform() >= keep) continue;
      const double v = (i == j) ? 10.0 + rng->uniform() : rng->uniform(-1, 1);
      band(i, j) = v;
      (*dense)(i, j) = v;
    }
  return band;
}

// A matrix moved from after a planned factorisation, reset to the same shape and refilled, reads
// its pattern again (its plan went with the move) and solves as a fresh one, bit for bit.
TEST(Banded, AMovedFromMatrixReusedAtTheSameShapeSolvesAsAFreshOne) {
  Rng rng(34);
  const int n = 40, lo = 5, up = 5;
  Eigen::MatrixXd dense;
  BandedMatrix a = HoleyBand(n, lo, up, 0.4, &rng, &dense);
  BandedMatrix fresh = a;
  ASSERT_TRUE(a.factorize());
  BandedMatrix taken = std::move(a);
  a.reset(n, lo, up);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) a(i, j) = dense(i, j);
  ASSERT_TRUE(a.factorize(true));
  ASSERT_TRUE(fresh.factorize());
  Eigen::MatrixXd b(n, 3);
  for (int i = 0; i < b.size(); ++i) b(i) = rng.uniform(-1, 1);
  Eigen::MatrixXd x = b, x_ref = b;
  a.solve(x);
  fresh.solve(x_ref);
  for (int i = 0; i < x.size(); ++i) EXPECT_EQ(x(i), x_ref(i)) << i;
  EXPECT_LT((dense * x - b).norm(), 1e-12);
}

TEST(Banded, ReusedEliminationPlanGivesTheSameBitsAndANewPatternIsReadAgain) {
  Rng rng(33);
  const int n = 48, lo = 6, up = 6;
  Eigen::MatrixXd dense_a, dense_b;
  BandedMatrix a = HoleyBand(n, lo, up, 0.4, &rng, &dense_a);
  Eigen::MatrixXd b(n, 3);
  for (int i = 0; i < b.size(); ++i) b(i) = rng.uniform(-1, 1);
  // Reference: a fresh matrix, the pattern read by factorize().
  BandedMatrix fresh = a;
  ASSERT_TRUE(fresh.factorize());
  Eigen::MatrixXd x_ref = b;
  fresh.solve(x_ref);
  EXPECT_LT((dense_a * x_ref - b).norm(), 1e-12);
  // Same pattern, other values: factorised once (plan built), then refilled with a's values and
  // factorised with the plan reused: the same bits as the fresh factorisation.
  BandedMatrix reuse(n, lo, up);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j)
      if (dense_a(i, j) != 0.0) reuse(i, j) = (i == j) ? 20.0 : rng.uniform(-1, 1);
  ASSERT_TRUE(reuse.factorize());
  reuse.reset(n, lo, up);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) reuse(i, j) = dense_a(i, j);
  ASSERT_TRUE(reuse.factorize(true));
  Eigen::MatrixXd x = b, y = b, y_ref = b;
  reuse.solve(x);
  reuse.solve_transposed(y);
  fresh.solve_transposed(y_ref);
  for (int i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x(i), x_ref(i)) << i;
    EXPECT_EQ(y(i), y_ref(i)) << i;
  }
  // A sub-pattern (some of a's entries zeroed) with the plan reused still solves exactly.
  reuse.reset(n, lo, up);
  Eigen::MatrixXd dense_sub = dense_a;
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) {
      if (i != j && rng.uniform() < 0.3) dense_sub(i, j) = 0.0;
      reuse(i, j) = dense_sub(i, j);
    }
  ASSERT_TRUE(reuse.factorize(true));
  x = b;
  reuse.solve(x);
  EXPECT_LT((dense_sub * x - b).norm(), 1e-12);
  // A denser pattern, not reused: factorize() reads it again and solves exactly.
  BandedMatrix denser = HoleyBand(n, lo, up, 0.9, &rng, &dense_b);
  reuse.reset(n, lo, up);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) reuse(i, j) = dense_b(i, j);
  ASSERT_TRUE(reuse.factorize());
  ASSERT_TRUE(denser.factorize());
  x = b;
  Eigen::MatrixXd x_denser = b;
  reuse.solve(x);
  denser.solve(x_denser);
  EXPECT_LT((dense_b * x - b).norm(), 1e-12);
  for (int i = 0; i < x.size(); ++i) EXPECT_EQ(x(i), x_denser(i)) << i;
}

TEST(Minco, NewDurationsOnAReusedObjectGiveTheBitsOfAFreshOne) {
  // The elimination plan is kept across calls with new durations: the coefficients must be those of
  // a fresh object (which reads the pattern), bit for bit, for both orders.
  Rng rng(41);
  for (int n : {1, 2, 8, 13}) {
    Eigen::Matrix3Xd q(3, n - 1);
    for (int i = 0; i < q.size(); ++i) q(i) = rng.uniform(-3, 3);
    Minco<3>::Boundary h3, t3;
    Minco<4>::Boundary h4, t4;
    for (int i = 0; i < h3.size(); ++i) h3(i) = rng.uniform(-3, 3), t3(i) = rng.uniform(-3, 3);
    for (int i = 0; i < h4.size(); ++i) h4(i) = rng.uniform(-3, 3), t4(i) = rng.uniform(-3, 3);
    Minco<3> used3;
    Minco<4> used4;
    used3.set_conditions(h3, t3, n);
    used4.set_conditions(h4, t4, n);
    for (int call = 0; call < 5; ++call) {
      Eigen::VectorXd t(n);
      for (int i = 0; i < n; ++i) t(i) = rng.uniform(0.3, 3.0);
      ASSERT_TRUE(used3.set_parameters(q, t));
      ASSERT_TRUE(used4.set_parameters(q, t));
      Minco<3> fresh3;
      Minco<4> fresh4;
      fresh3.set_conditions(h3, t3, n);
      fresh4.set_conditions(h4, t4, n);
      ASSERT_TRUE(fresh3.set_parameters(q, t));
      ASSERT_TRUE(fresh4.set_parameters(q, t));
      for (int i = 0; i < used3.coeffs().size(); ++i) ASSERT_EQ(used3.coeffs()(i), fresh3.coeffs()(i)) << n;
      for (int i = 0; i < used4.coeffs().size(); ++i) ASSERT_EQ(used4.coeffs()(i), fresh4.coeffs()(i)) << n;
    }
  }
}

// Bits of a double (NaN-safe comparison).
std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// One object through a random sequence of calls against a fresh object per call (whose band is
// zeroed in full and whose plan is read from its own input): new durations every call, now and
// then the same durations again (the factorisation reused), a new piece count (set_conditions),
// durations that make the input non-structural (entries that underflow to zero, overflow to inf,
// or finite ones outside [1e-30, 1e30]), rejected ones (zero, negative, NaN) and non-finite
// waypoints. The coefficients must be the fresh object's, bit for bit, so an entry left stale by
// reset() or a plan kept from another pattern fails here.
template <int S>
void CheckRandomCallSequenceAgainstFresh(std::uint64_t seed, int calls) {
  Rng rng(seed);
  using Boundary = typename Minco<S>::Boundary;
  Minco<S> used;
  Boundary head, tail;
  int n = 0;
  Eigen::VectorXd t;
  const double kExtreme[] = {1e-40, 1e-60, 1e-100, 1e-160, 5e-324, 1e-31, 2e30, 1e40,
                             1e60,  1e200, 1e300,  0.0,    -1.0,   std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()};
  const int n_extreme = static_cast<int>(sizeof kExtreme / sizeof kExtreme[0]);
  int failures = 0, reused = 0;
  for (int call = 0; call < calls; ++call) {
    if (n == 0 || rng.uniform() < 0.08) {
      n = 1 + static_cast<int>(rng.uniform_int(9));
      for (int i = 0; i < head.size(); ++i) head(i) = rng.uniform(-3, 3), tail(i) = rng.uniform(-3, 3);
      used.set_conditions(head, tail, n);
      t.resize(0);
    }
    Eigen::Matrix3Xd q(3, n - 1);
    for (int i = 0; i < q.size(); ++i) q(i) = rng.uniform(-3, 3);
    if (n > 1 && rng.uniform() < 0.05)
      q(static_cast<Eigen::Index>(rng.uniform_int(static_cast<std::uint64_t>(q.size())))) =
          rng.uniform() < 0.5 ? std::numeric_limits<double>::quiet_NaN() : -std::numeric_limits<double>::infinity();
    if (t.size() == n && rng.uniform() < 0.2) {
      ++reused;  // same durations as the last call
    } else {
      t.resize(n);
      for (int i = 0; i < n; ++i) t(i) = std::exp(rng.uniform(std::log(0.05), std::log(8.0)));
      if (rng.uniform() < 0.2) {
        const int k = 1 + static_cast<int>(rng.uniform_int(2));
        for (int e = 0; e < k; ++e)
          t(static_cast<Eigen::Index>(rng.uniform_int(static_cast<std::uint64_t>(n)))) =
              kExtreme[rng.uniform_int(static_cast<std::uint64_t>(n_extreme))];
      }
    }
    const bool ok = used.set_parameters(q, t);
    Minco<S> fresh;
    fresh.set_conditions(head, tail, n);
    const bool ok_fresh = fresh.set_parameters(q, t);
    ASSERT_EQ(ok, ok_fresh) << "call " << call;
    failures += !ok;
    // A call rejected before the solve leaves the last coefficients (the fresh object's zeros).
    const bool rejected = !(t.array() > 0.0).all() || !q.allFinite();
    if (rejected) continue;
    ASSERT_EQ(used.coeffs().size(), fresh.coeffs().size());
    for (int i = 0; i < used.coeffs().size(); ++i)
      ASSERT_EQ(Bits(used.coeffs()(i)), Bits(fresh.coeffs()(i))) << "call " << call << " entry " << i;
    if (!ok) continue;
    // The adjoint solve reads the factors through the other two sweeps.
    Eigen::MatrixX3d gc(used.coeffs().rows(), 3);
    for (int i = 0; i < gc.size(); ++i) gc(i) = rng.uniform(-1, 1);
    Eigen::VectorXd gt(n);
    for (int i = 0; i < n; ++i) gt(i) = rng.uniform(-1, 1);
    Eigen::Matrix3Xd gq_used, gq_fresh;
    Eigen::VectorXd gt_used, gt_fresh;
    used.propagate_grad(gc, gt, &gq_used, &gt_used);
    fresh.propagate_grad(gc, gt, &gq_fresh, &gt_fresh);
    for (int i = 0; i < gq_used.size(); ++i) ASSERT_EQ(Bits(gq_used(i)), Bits(gq_fresh(i))) << "call " << call;
    for (int i = 0; i < gt_used.size(); ++i) ASSERT_EQ(Bits(gt_used(i)), Bits(gt_fresh(i))) << "call " << call;
  }
  // The sequence did exercise the failing and the reused paths.
  EXPECT_GT(failures, calls / 50);
  EXPECT_GT(reused, calls / 20);
}

TEST(Minco, RandomCallSequencesOnOneObjectGiveTheBitsOfAFreshObject) {
  CheckRandomCallSequenceAgainstFresh<3>(71, 3000);
  CheckRandomCallSequenceAgainstFresh<4>(72, 3000);
}

// FNV-1a over the bits of doubles.
struct BitHash {
  std::uint64_t h = 1469598103934665603ull;
  void mix(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    for (int k = 0; k < 8; ++k) h = (h ^ ((b >> (8 * k)) & 0xffu)) * 1099511628211ull;
  }
  std::string text() const {
    char t[17];
    std::snprintf(t, sizeof t, "%016llx", static_cast<unsigned long long>(h));
    return t;
  }
};

template <int S>
void MixMincoCases(Rng& rng, BitHash* hash) {
  for (int n : {1, 2, 3, 8, 13, 50}) {
    typename Minco<S>::Boundary head, tail;
    for (int i = 0; i < head.size(); ++i) head(i) = rng.uniform(-3, 3), tail(i) = rng.uniform(-3, 3);
    Minco<S> m;
    m.set_conditions(head, tail, n);
    Eigen::Matrix3Xd q(3, n - 1);
    Eigen::VectorXd t(n);
    for (int call = 0; call < 6; ++call) {
      for (int i = 0; i < q.size(); ++i) q(i) = rng.uniform(-3, 3);
      // Calls 3 and 5 keep the durations (the factorisation is reused); the range spans short
      // and long pieces.
      if (call != 3 && call != 5)
        for (int i = 0; i < n; ++i) t(i) = std::exp(rng.uniform(std::log(0.05), std::log(8.0)));
      ASSERT_TRUE(m.set_parameters(q, t));
      for (int i = 0; i < m.coeffs().size(); ++i) hash->mix(m.coeffs()(i));
      Eigen::MatrixX3d gc(m.coeffs().rows(), 3);
      for (int i = 0; i < gc.size(); ++i) gc(i) = rng.uniform(-1, 1);
      Eigen::VectorXd gt(n), gt_total;
      for (int i = 0; i < n; ++i) gt(i) = rng.uniform(-1, 1);
      m.add_energy_grad_coeffs(&gc);
      m.add_energy_grad_durations(&gt);
      Eigen::Matrix3Xd gq;
      m.propagate_grad(gc, gt, &gq, &gt_total);
      hash->mix(m.energy());
      for (int i = 0; i < gq.size(); ++i) hash->mix(gq(i));
      for (int i = 0; i < gt_total.size(); ++i) hash->mix(gt_total(i));
    }
  }
}

TEST(Minco, CoefficientsAndGradientsMatchTheRecordedHash) {
  // The bits of coefficients, energy and propagated gradients for both orders, 6 piece counts, new
  // and kept durations over [0.05, 8] s, and of banded solves of random holey bands (narrow ones and
  // one wider than the 64-row pattern mask): FNV-1a recorded with the code of main 14c4b32, before
  // the solves and the elimination followed the exact non-zero pattern. MINCO feeds every planner,
  // so a change of rounding here would move every trial.
  Rng rng(2024);
  BitHash hash;
  MixMincoCases<3>(rng, &hash);
  MixMincoCases<4>(rng, &hash);
  for (const auto& [lo, up, keep] : {std::tuple{6, 6, 0.4}, std::tuple{8, 8, 0.25}, std::tuple{40, 30, 0.3}}) {
    Eigen::MatrixXd dense;
    BandedMatrix band = HoleyBand(90, lo, up, keep, &rng, &dense);
    ASSERT_TRUE(band.factorize());
    for (int cols : {1, 3}) {
      Eigen::MatrixXd x(90, cols);
      for (int i = 0; i < x.size(); ++i) x(i) = rng.uniform(-1, 1);
      Eigen::MatrixXd y = x;
      band.solve(x);
      band.solve_transposed(y);
      for (int i = 0; i < x.size(); ++i) hash.mix(x(i)), hash.mix(y(i));
    }
  }
  EXPECT_EQ(hash.text(), "550c70b3af9b03f8");
}

TEST(Minco, RejectsNonPositiveDurations) {
  Minco<3> m;
  m.set_conditions(Minco<3>::Boundary::Zero(), Minco<3>::Boundary::Zero(), 2);
  Eigen::VectorXd t(2);
  t << 1.0, 0.0;
  EXPECT_FALSE(m.set_parameters(Eigen::Matrix3Xd::Zero(3, 1), t));
}

}  // namespace
}  // namespace spot
