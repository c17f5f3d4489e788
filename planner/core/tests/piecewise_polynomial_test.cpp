#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/rng.hpp"

namespace spot {
namespace {

State RandomState(Rng& rng, double t) {
  State s;
  s.t_s = t;
  for (int k = 0; k < 3; ++k) {
    s.p[k] = rng.uniform(-5, 5);
    s.v[k] = rng.uniform(-1, 1);
    s.a[k] = rng.uniform(-1, 1);
  }
  return s;
}

TEST(PiecewisePolynomial, QuinticMeetsBothBoundaryStates) {
  Rng rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    const State a = RandomState(rng, rng.uniform(0, 10));
    const State b = RandomState(rng, a.t_s + rng.uniform(0.2, 5));
    const auto q = PiecewisePolynomial::QuinticBetween(a, b);
    EXPECT_LT((q.position(a.t_s) - a.p).norm(), 1e-9);
    EXPECT_LT((q.velocity(a.t_s) - a.v).norm(), 1e-9);
    EXPECT_LT((q.acceleration(a.t_s) - a.a).norm(), 1e-9);
    EXPECT_LT((q.position(b.t_s) - b.p).norm(), 1e-8);
    EXPECT_LT((q.velocity(b.t_s) - b.v).norm(), 1e-8);
    EXPECT_LT((q.acceleration(b.t_s) - b.a).norm(), 1e-7);
  }
}

TEST(PiecewisePolynomial, DerivativesMatchFiniteDifferences) {
  Rng rng(3);
  const State a = RandomState(rng, 1.0), b = RandomState(rng, 3.0), c = RandomState(rng, 4.5);
  auto q1 = PiecewisePolynomial::QuinticBetween(a, b);
  auto q2 = PiecewisePolynomial::QuinticBetween(b, c);
  PiecewisePolynomial q({1.0, 3.0, 4.5}, {q1.coeffs()[0], q2.coeffs()[0]});
  const double h = 1e-5;
  for (double t = 1.01; t < 4.49; t += 0.137) {
    for (int d = 0; d < 3; ++d) {
      const Vec3 fd = (q.evaluate(t + h, d) - q.evaluate(t - h, d)) / (2 * h);
      EXPECT_LT((fd - q.evaluate(t, d + 1)).norm(), 1e-5 * (1 + fd.norm())) << "t=" << t << " d=" << d;
    }
  }
}

TEST(PiecewisePolynomial, HoldsEndPositionAtRestAfterTheEnd) {
  State a, b;
  a.t_s = 0;
  b.t_s = 2;
  b.p = Vec3(1, 2, 3);
  const auto q = PiecewisePolynomial::QuinticBetween(a, b);
  EXPECT_LT((q.position(10) - b.p).norm(), 1e-12);
  EXPECT_EQ(q.velocity(10), Vec3::Zero());
  EXPECT_LT((q.position(-1) - a.p).norm(), 1e-12);
}

TEST(PiecewisePolynomial, EvaluateDerivativesIsEvaluatePerDerivativeBitForBit) {
  // Septic pieces (SUPER's backup reads derivatives 0..4 of one), times inside, on the breaks,
  // before the start and after the end; derivatives beyond the degree too.
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int pieces = 1 + trial % 4;
    std::vector<double> breaks{rng.uniform(-2, 2)};
    std::vector<PiecewisePolynomial::Coeffs> coeffs;
    for (int i = 0; i < pieces; ++i) {
      breaks.push_back(breaks.back() + rng.uniform(0.1, 3));
      PiecewisePolynomial::Coeffs c(3, 8);
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 8; ++k) c(r, k) = rng.uniform(-3, 3);
      coeffs.push_back(c);
    }
    const PiecewisePolynomial q(breaks, coeffs);
    std::vector<double> times(breaks);
    times.push_back(q.t_begin() - 1.0);
    times.push_back(q.t_end() + 0.5);
    for (int k = 0; k < 30; ++k) times.push_back(rng.uniform(q.t_begin(), q.t_end()));
    for (const double t : times) {
      Vec3 all[10];
      q.evaluate_derivatives(t, 10, all);
      for (int d = 0; d < 10; ++d) {
        const Vec3 one = q.evaluate(t, d);
        EXPECT_EQ(std::memcmp(all[d].data(), one.data(), sizeof(double) * 3), 0) << "t=" << t << " d=" << d;
      }
    }
  }
  Vec3 none[2] = {Vec3::Ones(), Vec3::Ones()};
  PiecewisePolynomial().evaluate_derivatives(1.0, 2, none);
  EXPECT_EQ(none[0], Vec3::Zero());
  EXPECT_EQ(none[1], Vec3::Zero());
}

TEST(PiecewisePolynomial, ArcLengthOfStraightMinimumJerkLineIsItsLength) {
  State a, b;
  a.t_s = 0.5;
  b.t_s = 6.5;
  b.p = Vec3(3, 4, 0);  // 5 m
  const auto q = PiecewisePolynomial::QuinticBetween(a, b);
  EXPECT_NEAR(q.arc_length(0.5, 6.5), 5.0, 1e-9);
  EXPECT_NEAR(q.arc_length(-10, 100), 5.0, 1e-9);
  // Half-way by symmetry of the rest-to-rest quintic.
  EXPECT_NEAR(q.arc_length(0.5, 3.5), 2.5, 1e-9);
}

TEST(PiecewisePolynomial, RejectsNonIncreasingBreaks) {
  PiecewisePolynomial::Coeffs c(3, 2);
  c.setZero();
  EXPECT_THROW(PiecewisePolynomial({1.0, 1.0}, {c}), std::invalid_argument);
  EXPECT_THROW(PiecewisePolynomial({1.0, 2.0, 3.0}, {c}), std::invalid_argument);
}

TEST(PiecewisePolynomial, ConcatenateEvaluatesEachPartAsItsSourceAcrossDegrees) {
  Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    // A cubic (degree 3, two pieces) followed by a quintic starting at its end.
    PiecewisePolynomial::Coeffs c0 = PiecewisePolynomial::Coeffs::Zero(3, 4), c1 = c0;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) {
        c0(r, k) = rng.uniform(-1, 1);
        c1(r, k) = rng.uniform(-1, 1);
      }
    const double t0 = rng.uniform(-2, 2), t1 = t0 + rng.uniform(0.2, 1), t2 = t1 + rng.uniform(0.2, 1);
    const PiecewisePolynomial a({t0, t1, t2}, {c0, c1});
    const State s = RandomState(rng, t2);
    const PiecewisePolynomial b = PiecewisePolynomial::QuinticBetween(s, RandomState(rng, t2 + rng.uniform(0.2, 2)));
    const PiecewisePolynomial j = Concatenate(a, b);
    ASSERT_EQ(j.num_pieces(), 3);
    EXPECT_EQ(j.degree(), 5);
    EXPECT_DOUBLE_EQ(j.t_begin(), t0);
    EXPECT_DOUBLE_EQ(j.t_end(), b.t_end());
    for (int q = 0; q <= 20; ++q) {
      const double ta = t0 + (t2 - t0) * q / 20.0 * (1 - 1e-9), tb = t2 + (b.t_end() - t2) * q / 20.0;
      for (int d = 0; d <= 3; ++d) {
        EXPECT_LT((j.evaluate(ta, d) - a.evaluate(ta, d)).norm(), 1e-9) << d;
        if (q > 0) {
          EXPECT_LT((j.evaluate(tb, d) - b.evaluate(tb, d)).norm(), 1e-9) << d;
        }
      }
    }
  }
  // Either empty: the other.
  const PiecewisePolynomial c = PiecewisePolynomial::Constant(Vec3(1, 2, 3), 0.0, 1.0);
  EXPECT_EQ(Concatenate(PiecewisePolynomial(), c).num_pieces(), 1);
  EXPECT_EQ(Concatenate(c, PiecewisePolynomial()).num_pieces(), 1);
}

}  // namespace
}  // namespace spot
