#include "spot/campaign/stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace spot::campaign {

Interval WilsonInterval(int k, int n, double z) {
  if (n <= 0) return Interval{0.0, 1.0};
  const double nn = n, p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // Clamp against rounding at k = 0 and k = n, where the interval touches 0 or 1 exactly.
  return Interval{std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace spot::campaign
