// Paired tests for two methods flown on the same worlds (`spotsim compare`): the exact McNemar
// test on the discordant pairs, Newcombe's interval of the paired difference of two success rates,
// the exact Wilcoxon signed-rank test, a distribution-free interval of a median, Holm's step-down
// adjustment. Pure functions, no I/O.
#pragma once

#include <vector>

#include "spot/campaign/stats.hpp"

namespace spot::compare {

// Exact McNemar test: two-sided binomial test of b successes in b + c trials at p = 1/2,
// p = min(1, 2 P(X <= min(b, c))). b + c = 0 gives 1.
double McNemarExactP(int b, int c);

// 95 % interval (at normal quantile z) of p1 - p2 for paired binary data, Newcombe's method 10
// (R. G. Newcombe, "Improved confidence intervals for the difference between binomial proportions
// based on paired data", Statistics in Medicine 17, 1998): Wilson intervals of both margins joined
// with the phi correlation of the 2x2 table (phi = 0 when a margin is empty).
// both = a (both succeed), only_1 = b, only_2 = c, neither = d; n = a + b + c + d > 0.
campaign::Interval NewcombePairedDifference(int both, int only_1, int only_2, int neither,
                                            double z = 1.959963984540054);

// Exact two-sided Wilcoxon signed-rank test of paired differences against a zero median:
// zeros dropped (Wilcoxon's rule), ties get mid-ranks, and the p-value is the exact permutation
// probability of a rank sum at least as far from its mean as the observed one, given these ranks
// (all 2^n sign patterns, counted by dynamic programming over the doubled ranks).
struct SignedRankResult {
  int n_nonzero = 0;   // differences that are not 0 (the test's n)
  double w_plus = 0;   // sum of the ranks of the positive differences
  double p = 1.0;      // 1 when n_nonzero = 0
};
SignedRankResult WilcoxonSignedRankExact(const std::vector<double>& differences);

// Median of the values with its distribution-free interval from order statistics: [x(k), x(n+1-k)]
// with the largest k whose binomial(n, 1/2) coverage 1 - 2 P(X < k) is at least `level`. When even
// k = 1 covers less (n < 6 at 95 %), lo and hi are the minimum and maximum and `covered` is false.
struct MedianInterval {
  double median = 0, lo = 0, hi = 0;
  double coverage = 0;  // exact coverage of [lo, hi]
  bool covered = false;  // coverage >= level
};
MedianInterval MedianWithInterval(std::vector<double> values, double level = 0.95);

// Holm's step-down adjusted p-values (S. Holm, Scand. J. Statist. 6, 1979), in the input's order;
// negative entries (no test) are left as they are and not counted.
std::vector<double> HolmAdjust(const std::vector<double>& p);

}  // namespace spot::compare
