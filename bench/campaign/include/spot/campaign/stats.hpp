// Small statistics for the tables: Wilson score intervals, mean, median.
#pragma once

#include <vector>

#include "spot/bench/median.hpp"

namespace spot::campaign {

// A closed interval [lo, hi] of proportions in [0, 1].
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

// Wilson score interval for k successes in n trials at normal quantile z (1.959964: 95 %).
// E. B. Wilson, "Probable inference...", JASA 1927. n = 0 gives [0, 1].
Interval WilsonInterval(int k, int n, double z = 1.959963984540054);

// Arithmetic mean (0 for an empty list).
double Mean(const std::vector<double>& v);

// Median (mean of the two middle values for an even count; 0 for an empty list): the one the loop uses.
using bench::Median;

}  // namespace spot::campaign
