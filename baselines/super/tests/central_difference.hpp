// The oracle of the optimisers' gradient tests: the central difference of a cost along one variable.
#pragma once

#include <cstddef>
#include <vector>

namespace spot::super {

// (f(x + h e_i) - f(x - h e_i)) / 2h.
template <class Cost>
double CentralDifference(const Cost& f, const std::vector<double>& x, std::size_t i, double h = 1e-6) {
  std::vector<double> xp = x, xm = x;
  xp[i] += h;
  xm[i] -= h;
  return (f(xp) - f(xm)) / (2.0 * h);
}

}  // namespace spot::super
