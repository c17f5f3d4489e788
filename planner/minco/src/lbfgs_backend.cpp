// The three L-BFGS backends behind one call. Budgets are counts only: the evaluation cap is
// enforced here for liblbfgs and LBFGS++ (whose own caps count iterations, not evaluations), by
// refusing every evaluation after the cap and cancelling the run; NLopt's maxeval is already a count
// of evaluations. The NLopt path is exactly the one traj_opt.cpp used before the interface existed
// (same calls, same stall handling), so the default backend moves no trial.
#include "spot/minco/lbfgs.hpp"

#include <LBFGS.h>
#include <lbfgs.h>
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

namespace spot::lbfgs {
namespace {

// Counts evaluations, keeps the running best (for the stall stop and the returned point) and says
// when the run must stop.
class Gate {
 public:
  // enforce_cap: refuse evaluations after settings.max_evaluations. track_always: keep the best
  // point even without a stall window (liblbfgs, LBFGS++ return it).
  Gate(const TrajOptOptions& settings, const Objective& f, int n, bool enforce_cap, bool track_always)
      : settings_(settings), f_(f), n_(n), enforce_cap_(enforce_cap), track_always_(track_always) {}

  // The cost at x, or (enforce_cap) +inf with a zero gradient once a stop is requested (not an
  // evaluation). NLopt is stopped by nlopt_force_stop instead and evaluates as it always did.
  double operator()(const double* x, double* grad) {
    if (enforce_cap_ && stop_requested()) {
      if (grad) std::fill(grad, grad + n_, 0.0);
      return std::numeric_limits<double>::infinity();
    }
    const double f = f_(x, grad);
    ++evaluations_;
    if (enforce_cap_ && evaluations_ >= std::max(1, settings_.max_evaluations)) cap_hit_ = true;
    const int window = settings_.stall_evaluations;
    if ((window > 0 || track_always_) && std::isfinite(f)) {
      if (history_.empty() || f < history_.back()) {
        best_x_.assign(x, x + n_);
        history_.push_back(f);
      } else {
        history_.push_back(history_.back());
      }
      const std::size_t w = static_cast<std::size_t>(std::max(0, window));
      if (window > 0 && history_.size() > w &&
          history_[history_.size() - 1 - w] - history_.back() <= settings_.stall_relative * std::abs(history_.back()))
        stalled_ = true;
    }
    return f;
  }

  bool stop_requested() const { return stalled_ || cap_hit_; }
  bool stalled() const { return stalled_; }
  bool cap_hit() const { return cap_hit_; }
  // The best point evaluated (empty when none was finite or nothing was tracked) and its cost.
  const std::vector<double>& best_x() const { return best_x_; }
  double best_cost() const { return history_.empty() ? std::numeric_limits<double>::infinity() : history_.back(); }

  // Replace *x and *cost by the best point evaluated, when there is one.
  void TakeBest(std::vector<double>* x, double* cost) const {
    if (best_x_.size() != x->size()) return;
    *x = best_x_;
    *cost = best_cost();
  }

 private:
  const TrajOptOptions& settings_;
  const Objective& f_;
  int n_;
  bool enforce_cap_;
  bool track_always_;
  int evaluations_ = 0;
  bool stalled_ = false;
  bool cap_hit_ = false;
  std::vector<double> history_;  // running best after each finite evaluation
  std::vector<double> best_x_;
};

// The ending of a liblbfgs or LBFGS++ run from the gate's flags, else from `converged`.
Stop StopOf(const Gate& gate, bool converged) {
  if (gate.stalled()) return Stop::kStalled;
  if (gate.cap_hit()) return Stop::kEvaluationCap;
  return converged ? Stop::kConverged : Stop::kFailed;
}

// ---- NLopt ----
struct NloptData {
  Gate* gate;
  nlopt_opt nl;
};

double NloptCallback(unsigned /*n*/, const double* x, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  const double f = (*d->gate)(x, grad);
  if (d->gate->stalled()) nlopt_force_stop(d->nl);
  return f;
}

Outcome MinimizeNlopt(const TrajOptOptions& s, const Objective& f, std::vector<double>* xp) {
  std::vector<double>& x = *xp;
  Gate gate(s, f, static_cast<int>(x.size()), /*enforce_cap=*/false, /*track_always=*/false);
  nlopt_opt nl = nlopt_create(NLOPT_LD_LBFGS, static_cast<unsigned>(x.size()));
  NloptData data{&gate, nl};
  nlopt_set_min_objective(nl, &NloptCallback, &data);
  nlopt_set_vector_storage(nl, static_cast<unsigned>(std::max(1, s.lbfgs_memory)));
  nlopt_set_ftol_rel(nl, s.relative_tolerance);
  nlopt_set_maxeval(nl, std::max(1, s.max_evaluations));
  Outcome out;
  out.code = nlopt_optimize(nl, x.data(), &out.cost);
  nlopt_destroy(nl);
  if (gate.stalled() && out.code == NLOPT_FORCED_STOP && gate.best_x().size() == x.size()) {
    // Stopped by the stall test: continue from the best point evaluated (maybe a line-search
    // trial), which is by construction no worse than the last iterate.
    gate.TakeBest(&x, &out.cost);
    out.code = NLOPT_FTOL_REACHED;
    out.stop = Stop::kStalled;
    return out;
  }
  if (out.code == NLOPT_MAXEVAL_REACHED) out.stop = Stop::kEvaluationCap;
  else if (out.code == NLOPT_ROUNDOFF_LIMITED) out.stop = Stop::kRoundoff;
  else out.stop = out.code >= 0 ? Stop::kConverged : Stop::kFailed;
  return out;
}

// ---- liblbfgs ----
lbfgsfloatval_t LiblbfgsEvaluate(void* instance, const lbfgsfloatval_t* x, lbfgsfloatval_t* g, const int /*n*/,
                                 const lbfgsfloatval_t /*step*/) {
  return (*static_cast<Gate*>(instance))(x, g);
}

int LiblbfgsProgress(void* instance, const lbfgsfloatval_t* /*x*/, const lbfgsfloatval_t* /*g*/,
                     const lbfgsfloatval_t /*fx*/, const lbfgsfloatval_t /*xnorm*/, const lbfgsfloatval_t /*gnorm*/,
                     const lbfgsfloatval_t /*step*/, int /*n*/, int /*k*/, int /*ls*/) {
  // Non-zero cancels the run between iterations.
  return static_cast<Gate*>(instance)->stop_requested() ? 1 : 0;
}

Outcome MinimizeLiblbfgs(const TrajOptOptions& s, const Objective& f, std::vector<double>* xp) {
  std::vector<double>& x = *xp;
  const int n = static_cast<int>(x.size());
  Gate gate(s, f, n, /*enforce_cap=*/true, /*track_always=*/true);
  lbfgs_parameter_t p;
  lbfgs_parameter_init(&p);
  p.m = std::max(1, s.lbfgs_memory);
  p.epsilon = 0.0;  // no gradient-norm test (GCOPTER: g_epsilon = 0)
  p.past = std::max(1, s.lbfgs_past);
  p.delta = s.relative_tolerance;
  p.max_iterations = 0;  // the evaluation cap is the gate's
  p.linesearch = LBFGS_LINESEARCH_BACKTRACKING_WOLFE;  // weak Wolfe, as GCOPTER (ftol, wolfe: defaults)
  // lbfgs_malloc: the library may be built with SSE, which needs its own aligned storage.
  lbfgsfloatval_t* xl = lbfgs_malloc(n);
  Outcome out;
  if (!xl) {
    out.stop = Stop::kFailed;
    out.code = LBFGSERR_OUTOFMEMORY;
    return out;
  }
  std::copy(x.begin(), x.end(), xl);
  lbfgsfloatval_t fx = 0.0;
  out.code = ::lbfgs(n, xl, &fx, &LiblbfgsEvaluate, &LiblbfgsProgress, &gate, &p);
  std::copy(xl, xl + n, x.begin());
  lbfgs_free(xl);
  out.cost = fx;
  out.stop = StopOf(gate, out.code == LBFGS_SUCCESS || out.code == LBFGS_STOP || out.code == LBFGS_ALREADY_MINIMIZED);
  gate.TakeBest(&x, &out.cost);
  return out;
}

// ---- LBFGS++ ----
struct StopRequested {};

struct LbfgsppFunctor {
  Gate* gate;
  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& grad) {
    // LBFGS++ has no cancel hook: a stop (cap, stall) leaves the solver by an exception.
    if (gate->stop_requested()) throw StopRequested{};
    return (*gate)(x.data(), grad.data());
  }
};

Outcome MinimizeLbfgspp(const TrajOptOptions& s, const Objective& f, std::vector<double>* xp) {
  std::vector<double>& x = *xp;
  const int n = static_cast<int>(x.size());
  Gate gate(s, f, n, /*enforce_cap=*/true, /*track_always=*/true);
  LBFGSpp::LBFGSParam<double> p;
  p.m = std::max(1, s.lbfgs_memory);
  p.epsilon = 0.0;  // no gradient-norm test
  p.epsilon_rel = 0.0;
  p.past = std::max(1, s.lbfgs_past);
  p.delta = s.relative_tolerance;
  p.max_iterations = 0;
  p.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE;
  if (s.lbfgs_bracketing) {
    // GCOPTER's lbfgs.hpp: weak Wolfe, 64 trials, min_step as SUPER sets it.
    p.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;
    p.max_linesearch = 64;
    p.min_step = 1e-32;
  }
  Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  double fx = std::numeric_limits<double>::infinity();
  Outcome out;
  bool converged = false;
  try {
    LbfgsppFunctor functor{&gate};
    if (s.lbfgs_bracketing) {
      LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchBracketing> solver(p);
      solver.minimize(functor, xv, fx);
    } else {
      LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchBacktracking> solver(p);
      solver.minimize(functor, xv, fx);
    }
    converged = true;
    out.code = 0;
  } catch (const StopRequested&) {
    out.code = 1;
  } catch (const std::exception&) {
    out.code = -1;  // line search failure (LBFGS++ reports these by exceptions)
  }
  std::copy(xv.data(), xv.data() + n, x.begin());
  out.cost = fx;
  out.stop = StopOf(gate, converged);
  gate.TakeBest(&x, &out.cost);
  return out;
}

}  // namespace

Outcome Minimize(LbfgsBackend backend, const TrajOptOptions& settings, const Objective& f, std::vector<double>* x) {
  switch (backend) {
    case LbfgsBackend::kLiblbfgs: return MinimizeLiblbfgs(settings, f, x);
    case LbfgsBackend::kLbfgspp: return MinimizeLbfgspp(settings, f, x);
    case LbfgsBackend::kNlopt: break;
  }
  return MinimizeNlopt(settings, f, x);
}

}  // namespace spot::lbfgs
