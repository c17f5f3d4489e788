// One small interface over the three L-BFGS implementations (LbfgsBackend), shared by the corridor
// optimiser (traj_opt.cpp) and the optimisers built on MINCO elsewhere (SUPER's backup). The cost and
// its gradient are one callback shared by all of them; this layer only maps the settings, counts
// evaluations and applies the stall stop.
#pragma once

#include <functional>
#include <vector>

#include "spot/minco/traj_opt.hpp"

namespace spot::lbfgs {

// Cost at x (n values); its gradient written into grad (n values, never null here).
using Objective = std::function<double(const double* x, double* grad)>;

// Why a run ended.
enum class Stop {
  kConverged,      // the relative-decrease test (or the backend's own convergence test)
  kEvaluationCap,  // max_evaluations used
  kStalled,        // the stall stop
  kRoundoff,       // NLopt's roundoff-limited stop (treated as converged, as before)
  kFailed,         // the backend gave up (line search failure, ...)
};

struct Outcome {
  Stop stop = Stop::kFailed;
  int code = 0;       // the backend's own return code (for messages)
  double cost = 0.0;  // cost at the returned *x
};

// Minimise f from *x (updated in place to the returned point) with `backend`. Never throws.
Outcome Minimize(LbfgsBackend backend, const TrajOptOptions& settings, const Objective& f, std::vector<double>* x);

}  // namespace spot::lbfgs
