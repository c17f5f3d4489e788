// The median the loop (plan_ms_median) and the tables (Table II medians) share.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace spot::bench {

// Median: the mean of the two middle values for an even count; 0 for an empty list.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
  return 0.5 * (lo + hi);
}

}  // namespace spot::bench
