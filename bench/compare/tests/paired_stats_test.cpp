// The paired tests against brute-force enumerations: every sign pattern for McNemar and the
// signed-rank test, every 2x2 table for the coverage of Newcombe's interval, every subset for the
// order-statistic interval of a median; Holm against a hand-worked example.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "spot/compare/paired_stats.hpp"

namespace spot::compare {
namespace {

int PopCount(std::uint32_t x) { return __builtin_popcount(x); }

// Two-sided exact binomial test at 1/2 by enumeration of all 2^m discordant-pair sign patterns:
// the share of patterns at least as far from m/2 as the observed b.
double BruteMcNemar(int b, int c) {
  const int m = b + c;
  if (m == 0) return 1.0;
  const double gap = std::fabs(b - m / 2.0);
  std::uint64_t hits = 0;
  for (std::uint32_t pattern = 0; pattern < (1u << m); ++pattern)
    if (std::fabs(PopCount(pattern) - m / 2.0) >= gap - 1e-12) ++hits;
  return static_cast<double>(hits) / static_cast<double>(1u << m);
}

TEST(McNemar, EqualsBruteForceEnumerationOfEverySignPattern) {
  for (int b = 0; b <= 9; ++b)
    for (int c = 0; c + b <= 16; ++c) EXPECT_NEAR(McNemarExactP(b, c), BruteMcNemar(b, c), 1e-12) << b << "," << c;
  EXPECT_EQ(McNemarExactP(0, 0), 1.0);
  // Large counts stay finite and symmetric.
  EXPECT_NEAR(McNemarExactP(400, 600), McNemarExactP(600, 400), 1e-15);
  EXPECT_GT(McNemarExactP(400, 600), 0.0);
}

// Mid-ranks of |d| for the nonzero d by counting (no sort), W+ and the p over all 2^n sign flips.
double BruteSignedRankP(const std::vector<double>& d, double* w_plus) {
  std::vector<double> nz;
  for (double x : d)
    if (x != 0.0) nz.push_back(x);
  const int n = static_cast<int>(nz.size());
  std::vector<double> rank(nz.size());
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    int below = 0, equal = 0;
    for (int j = 0; j < n; ++j) {
      if (std::fabs(nz[j]) < std::fabs(nz[i])) ++below;
      if (std::fabs(nz[j]) == std::fabs(nz[i])) ++equal;
    }
    rank[i] = below + (equal + 1) / 2.0;
    total += rank[i];
  }
  double observed = 0.0;
  for (int i = 0; i < n; ++i)
    if (nz[i] > 0) observed += rank[i];
  *w_plus = observed;
  if (n == 0) return 1.0;
  std::uint64_t hits = 0;
  for (std::uint32_t s = 0; s < (1u << n); ++s) {
    double w = 0.0;
    for (int i = 0; i < n; ++i)
      if (s & (1u << i)) w += rank[i];
    if (std::fabs(w - total / 2) >= std::fabs(observed - total / 2) - 1e-9) ++hits;
  }
  return static_cast<double>(hits) / static_cast<double>(1u << n);
}

TEST(SignedRank, EqualsBruteForceOverEverySignFlipWithTiesAndZeros) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> value(-4, 4);  // few values: many ties and zeros
  std::uniform_int_distribution<int> size(0, 13);
  for (int round = 0; round < 300; ++round) {
    std::vector<double> d(static_cast<std::size_t>(size(rng)));
    for (double& x : d) x = 0.5 * value(rng);
    double w_plus = 0.0;
    const double p = BruteSignedRankP(d, &w_plus);
    const SignedRankResult r = WilcoxonSignedRankExact(d);
    EXPECT_NEAR(r.p, p, 1e-12) << "round " << round;
    EXPECT_DOUBLE_EQ(r.w_plus, w_plus);
  }
  // Five positive distinct differences: only the all-positive and all-negative patterns are as extreme.
  EXPECT_NEAR(WilcoxonSignedRankExact({1, 2, 3, 4, 5}).p, 2.0 / 32.0, 1e-15);
  EXPECT_EQ(WilcoxonSignedRankExact({0, 0}).n_nonzero, 0);
  EXPECT_EQ(WilcoxonSignedRankExact({0, 0}).p, 1.0);
}

// Probability of the 2x2 table (a, b, c, d) under the multinomial with cell probabilities q.
double TableProbability(int a, int b, int c, int d, const double q[4]) {
  const int n = a + b + c + d;
  const double log_coef = std::lgamma(n + 1.0) - std::lgamma(a + 1.0) - std::lgamma(b + 1.0) - std::lgamma(c + 1.0) -
                          std::lgamma(d + 1.0);
  double lp = log_coef;
  const int k[4] = {a, b, c, d};
  for (int i = 0; i < 4; ++i) {
    if (k[i] > 0 && q[i] == 0.0) return 0.0;
    if (k[i] > 0) lp += k[i] * std::log(q[i]);
  }
  return std::exp(lp);
}

TEST(Newcombe, ExactCoverageOverEveryTableIsNearNominal) {
  // Cell probabilities (both, only 1, only 2, neither) of paired methods like ours (high success).
  const std::vector<std::vector<double>> points = {{0.80, 0.10, 0.05, 0.05}, {0.60, 0.20, 0.05, 0.15},
                                                   {0.50, 0.10, 0.10, 0.30}, {0.85, 0.00, 0.10, 0.05},
                                                   {0.40, 0.25, 0.15, 0.20}, {0.90, 0.05, 0.03, 0.02}};
  const int n = 30;
  double sum = 0.0;
  for (const auto& q : points) {
    const double truth = q[1] - q[2];
    double coverage = 0.0, total = 0.0;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; a + b <= n; ++b)
        for (int c = 0; a + b + c <= n; ++c) {
          const int d = n - a - b - c;
          const double pr = TableProbability(a, b, c, d, q.data());
          total += pr;
          const campaign::Interval ci = NewcombePairedDifference(a, b, c, d);
          EXPECT_LE(ci.lo, (b - c) / static_cast<double>(n) + 1e-12);
          EXPECT_GE(ci.hi, (b - c) / static_cast<double>(n) - 1e-12);
          if (ci.lo <= truth && truth <= ci.hi) coverage += pr;
        }
    ASSERT_NEAR(total, 1.0, 1e-9);
    EXPECT_GT(coverage, 0.90) << "at (" << q[0] << ", " << q[1] << ", " << q[2] << ", " << q[3] << ")";
    sum += coverage;
  }
  EXPECT_GT(sum / points.size(), 0.93);
  EXPECT_LT(sum / points.size(), 0.99);
}

TEST(Newcombe, SwappingTheMethodsNegatesTheInterval) {
  for (int b = 0; b <= 6; ++b)
    for (int c = 0; c <= 6; ++c) {
      const campaign::Interval x = NewcombePairedDifference(20, b, c, 3), y = NewcombePairedDifference(20, c, b, 3);
      EXPECT_NEAR(x.lo, -y.hi, 1e-12);
      EXPECT_NEAR(x.hi, -y.lo, 1e-12);
      EXPECT_GE(x.lo, -1.0);
      EXPECT_LE(x.hi, 1.0);
    }
}

// Coverage of [x(k), x(n+1-k)] for the median: the share of the 2^n below/above patterns with at
// least k values below and at least k above.
double BruteMedianCoverage(int n, int k) {
  std::uint64_t hits = 0;
  for (std::uint32_t s = 0; s < (1u << n); ++s) {
    const int below = PopCount(s);
    if (below >= k && n - below >= k) ++hits;
  }
  return static_cast<double>(hits) / static_cast<double>(1u << n);
}

TEST(MedianInterval, OrderStatisticsMatchTheBruteForceCoverage) {
  for (int n = 1; n <= 20; ++n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i) v.push_back(i);
    std::shuffle(v.begin(), v.end(), std::mt19937(static_cast<unsigned>(n)));  // 0..n-1 in some order
    const MedianInterval m = MedianWithInterval(v);
    int k_best = 0;
    for (int k = 1; 2 * k <= n + 1; ++k)
      if (BruteMedianCoverage(n, k) >= 0.95) k_best = k;
    if (k_best == 0) {
      EXPECT_FALSE(m.covered) << n;
      EXPECT_EQ(m.lo, 0.0);
      EXPECT_EQ(m.hi, n - 1.0);
    } else {
      EXPECT_TRUE(m.covered) << n;
      EXPECT_EQ(m.lo, k_best - 1.0) << n;  // sorted values are 0..n-1
      EXPECT_EQ(m.hi, static_cast<double>(n - k_best)) << n;
      EXPECT_NEAR(m.coverage, BruteMedianCoverage(n, k_best), 1e-12);
    }
    EXPECT_DOUBLE_EQ(m.median, (n - 1) / 2.0);
  }
}

TEST(Holm, StepDownAdjustmentOfAHandWorkedExample) {
  // Sorted: 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04 -> kept monotone 0.06.
  const std::vector<double> adj = HolmAdjust({0.01, 0.04, 0.03, 0.005, -1.0});
  ASSERT_EQ(adj.size(), 5u);
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_NEAR(adj[3], 0.02, 1e-15);
  EXPECT_EQ(adj[4], -1.0);  // not a test: not counted, left as it is
  EXPECT_EQ(HolmAdjust({0.9, 0.8})[0], 1.0);
}

}  // namespace
}  // namespace spot::compare
