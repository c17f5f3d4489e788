#include "spot/compare/paired_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

namespace spot::compare {

namespace {

// P(X = i) for X ~ binomial(m, 1/2), through lgamma so that a large m does not underflow early.
double HalfBinomialPmf(int m, int i) {
  return std::exp(std::lgamma(m + 1.0) - std::lgamma(i + 1.0) - std::lgamma(m - i + 1.0) - m * std::log(2.0));
}

// P(X <= k) for X ~ binomial(m, 1/2).
double HalfBinomialCdf(int m, int k) {
  double s = 0.0;
  for (int i = 0; i <= k; ++i) s += HalfBinomialPmf(m, i);
  return std::min(1.0, s);
}

}  // namespace

double McNemarExactP(int b, int c) {
  const int m = b + c;
  if (m <= 0) return 1.0;
  return std::min(1.0, 2.0 * HalfBinomialCdf(m, std::min(b, c)));
}

campaign::Interval NewcombePairedDifference(int both, int only_1, int only_2, int neither, double z) {
  const double a = both, b = only_1, c = only_2, d = neither;
  const int n = both + only_1 + only_2 + neither;
  if (n <= 0) return {-1.0, 1.0};
  const double p1 = (a + b) / n, p2 = (a + c) / n, diff = p1 - p2;
  const campaign::Interval w1 = campaign::WilsonInterval(both + only_1, n, z);
  const campaign::Interval w2 = campaign::WilsonInterval(both + only_2, n, z);
  // Newcombe: phi of the 2x2 table; 0 when any margin is empty (the product below is 0).
  const double margins = (a + b) * (c + d) * (a + c) * (b + d);
  const double phi = margins > 0.0 ? (a * d - b * c) / std::sqrt(margins) : 0.0;
  const double l1 = p1 - w1.lo, u1 = w1.hi - p1, l2 = p2 - w2.lo, u2 = w2.hi - p2;
  const double dl = std::sqrt(std::max(0.0, l1 * l1 - 2.0 * phi * l1 * u2 + u2 * u2));
  const double du = std::sqrt(std::max(0.0, u1 * u1 - 2.0 * phi * u1 * l2 + l2 * l2));
  return {std::max(-1.0, diff - dl), std::min(1.0, diff + du)};
}

SignedRankResult WilcoxonSignedRankExact(const std::vector<double>& differences) {
  std::vector<double> nonzero;
  for (double d : differences)
    if (d != 0.0) nonzero.push_back(d);
  SignedRankResult r;
  r.n_nonzero = static_cast<int>(nonzero.size());
  if (nonzero.empty()) return r;
  // Doubled mid-ranks of |d| (integers: a tie group over ranks i+1..j has mid-rank (i+1+j)/2).
  std::vector<std::size_t> order(nonzero.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t x, std::size_t y) { return std::fabs(nonzero[x]) < std::fabs(nonzero[y]); });
  std::vector<int> rank2(nonzero.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && std::fabs(nonzero[order[j + 1]]) == std::fabs(nonzero[order[i]])) ++j;
    const int mid2 = static_cast<int>(i + 1 + j + 1);
    for (std::size_t k = i; k <= j; ++k) rank2[order[k]] = mid2;
    i = j + 1;
  }
  int total2 = 0, observed2 = 0;
  for (std::size_t i = 0; i < nonzero.size(); ++i) {
    total2 += rank2[i];
    if (nonzero[i] > 0.0) observed2 += rank2[i];
  }
  r.w_plus = observed2 / 2.0;
  // Probability of each doubled rank sum under random signs.
  std::vector<double> dist(static_cast<std::size_t>(total2) + 1, 0.0);
  dist[0] = 1.0;
  int reach = 0;
  for (int r2 : rank2) {
    for (int s = reach; s >= 0; --s) {
      const double half = dist[static_cast<std::size_t>(s)] * 0.5;
      dist[static_cast<std::size_t>(s)] = half;
      dist[static_cast<std::size_t>(s + r2)] += half;
    }
    reach += r2;
  }
  const int observed_gap = std::abs(2 * observed2 - total2);
  double p = 0.0;
  for (int s = 0; s <= total2; ++s)
    if (std::abs(2 * s - total2) >= observed_gap) p += dist[static_cast<std::size_t>(s)];
  r.p = std::min(1.0, p);
  return r;
}

MedianInterval MedianWithInterval(std::vector<double> values, double level) {
  MedianInterval m;
  const int n = static_cast<int>(values.size());
  if (n == 0) return m;
  std::sort(values.begin(), values.end());
  m.median = campaign::Median(values);
  int best = 0;
  double best_coverage = 0.0;
  for (int k = 1; 2 * k <= n + 1; ++k) {
    const double coverage = 1.0 - 2.0 * HalfBinomialCdf(n, k - 1);
    if (coverage >= level) {
      best = k;
      best_coverage = coverage;
    } else {
      break;
    }
  }
  if (best == 0) {
    m.lo = values.front();
    m.hi = values.back();
    m.coverage = 1.0 - 2.0 * HalfBinomialCdf(n, 0);
    m.covered = false;
  } else {
    m.lo = values[static_cast<std::size_t>(best - 1)];
    m.hi = values[static_cast<std::size_t>(n - best)];
    m.coverage = best_coverage;
    m.covered = true;
  }
  return m;
}

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p[i] >= 0.0) idx.push_back(i);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return p[x] < p[y]; });
  std::vector<double> out = p;
  const double m = static_cast<double>(idx.size());
  double running = 0.0;
  for (std::size_t j = 0; j < idx.size(); ++j) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(j)) * p[idx[j]]));
    out[idx[j]] = running;
  }
  return out;
}

}  // namespace spot::compare
