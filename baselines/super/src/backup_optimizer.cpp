// SUPER's backup optimiser: the cost of backup_traj_optimizer_s4.cpp (costFunctional and
// constraintsFunctional) with SUPER's backup configuration (the jerk penalty off: penna_jerk < 0), over MINCO minimum snap (s = 4) and our
// L-BFGS layer (spot/minco/lbfgs.hpp). Variable layout: x = [tau, p_1 .. p_{N-1}, p_rest, sigma].
#include "spot/super/backup_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/minco/lbfgs.hpp"
#include "spot/minco/minco.hpp"
#include "spot/minco/penalty.hpp"
#include "spot/super/sampled_penalties.hpp"

namespace spot::super {
namespace {

// SUPER's map of an unconstrained sigma to ts in [lo, hi]: ts = mid + half sin(sigma).
struct Interval {
  double lo = 0.0, hi = 0.0;
  double mid() const { return 0.5 * (lo + hi); }
  double half() const { return 0.5 * (hi - lo); }
  double at(double sigma) const { return mid() + half() * std::sin(sigma); }
  double sigma_of(double t) const { return std::asin(std::clamp((t - mid()) / half(), -1.0, 1.0)); }
};

using Snap = Minco<4>;
// The polytope's unit faces and (optionally) the nodes' inactive balls of the run (penalty.hpp).
struct Faces {
  UnitFaces unit;
  std::vector<InactiveBall>* inactive = nullptr;
};

struct Evaluation {
  double cost = 0.0;
  double max_face_violation = -std::numeric_limits<double>::infinity();
  PenaltyPeaks peaks;
  bool ok = false;
};

// The buffers of Evaluate, kept across the evaluations of a run (about five allocations per
// evaluation otherwise, 50 M instructions of malloc/free over BM_Replay/super_5's 37 560).
struct Workspace {
  Eigen::Matrix3Xd inner;
  Eigen::VectorXd times;
  Eigen::MatrixX3d grad_c;
  Eigen::VectorXd grad_t;
  std::vector<const UnitFaces*> piece_faces;
  Eigen::Matrix3Xd grad_inner;
  Eigen::VectorXd grad_times;
};

// The cost at x; with grad, its gradient. `minco` holds the trajectory of x afterwards.
Evaluation Evaluate(const JointBackupProblem& pr, const JointBackupOptions& o, const Faces& faces,
                    const double* x, double* grad, Snap* minco, Workspace* ws) {
  Evaluation ev;
  const int n = o.pieces;
  const Interval window{pr.t0_s, pr.te_s};
  const double tau = x[0];
  const double total = TauToT(tau);
  const double sigma = x[1 + 3 * n];
  const double ts = window.at(sigma);
  // The head state (derivatives 0..3 at ts) and, for d head / d ts, derivative 4: one piece lookup
  // for all five (each value as evaluate(ts, k) gives it).
  Vec3 at_ts[5];
  pr.exploratory.evaluate_derivatives(ts, 5, at_ts);
  Snap::Boundary head, tail = Snap::Boundary::Zero();
  for (int k = 0; k < 4; ++k) head.col(k) = at_ts[k];
  tail.col(0) = Vec3(x[1 + 3 * (n - 1)], x[2 + 3 * (n - 1)], x[3 + 3 * (n - 1)]);
  Eigen::Matrix3Xd& inner = ws->inner;
  inner.resize(3, n - 1);
  for (int i = 0; i + 1 < n; ++i) inner.col(i) = Vec3(x[1 + 3 * i], x[2 + 3 * i], x[3 + 3 * i]);
  Eigen::VectorXd& times = ws->times;
  times.setConstant(n, total / n);
  minco->set_conditions(head, tail, n);
  if (!minco->set_parameters(inner, times)) return ev;

  // The sampled penalties (constraintsFunctional): coefficient and duration gradients per piece.
  Eigen::MatrixX3d& grad_c = ws->grad_c;
  grad_c.setZero(minco->coeffs().rows(), 3);
  Eigen::VectorXd& grad_t = ws->grad_t;
  grad_t.setZero(n);
  double cost = 0.0;
  ws->piece_faces.assign(static_cast<std::size_t>(n), &faces.unit);
  PenaltyPeaks peaks;
  AddSampledPenalties(minco->coeffs(), times, ws->piece_faces, nullptr, o.penalties, faces.inactive, &cost, &grad_c,
                      &grad_t, &peaks);
  ev.max_face_violation = peaks.face_m;
  ev.peaks = peaks;
  cost += o.weight_time * total + o.weight_branch * (pr.te_s - ts);
  ev.cost = cost;
  ev.ok = std::isfinite(cost);
  if (!grad) return ev;

  Eigen::Matrix3Xd& grad_inner = ws->grad_inner;
  Eigen::VectorXd& grad_times = ws->grad_times;
  Snap::Boundary grad_head, grad_tail;
  minco->propagate_grad(grad_c, grad_t, &grad_inner, &grad_times, &grad_head, &grad_tail);
  // Both pieces last T / n: dK/dT is the mean of the pieces' total gradients, plus rho.
  const double grad_total = grad_times.sum() / n + o.weight_time;
  grad[0] = grad_total * DTDTau(tau);
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k < 3; ++k) grad[1 + 3 * i + k] = grad_inner(k, i);
  for (int k = 0; k < 3; ++k) grad[1 + 3 * (n - 1) + k] = grad_tail(k, 0);
  // d head / d ts is the exploratory trajectory's next derivative.
  double grad_ts = -o.weight_branch;
  for (int k = 0; k < 4; ++k) grad_ts += grad_head.col(k).dot(at_ts[k + 1]);
  grad[1 + 3 * n] = grad_ts * window.half() * std::cos(sigma);
  return ev;
}

}  // namespace

JointBackupProblem SupersBackupProblem(const PiecewisePolynomial& exploratory, double t0_s, double te_s,
                                       const HPolytope& polytope, double max_accel_mps2) {
  JointBackupProblem pr;
  pr.exploratory = exploratory;
  pr.t0_s = t0_s;
  pr.te_s = te_s;
  pr.initial_branch_s = std::max(0.5 * (t0_s + te_s), te_s - exploratory.velocity(te_s).norm() / max_accel_mps2);
  pr.initial_duration_s = te_s - pr.initial_branch_s;
  pr.initial_rest = exploratory.position(te_s);
  pr.polytope = polytope;
  return pr;
}

SampledPenaltyOptions SupersBackupPenalties() {
  SampledPenaltyOptions p;
  p.max_speed_mps = 5.0;
  p.max_accel_mps2 = 5.0;
  p.weight_corridor = 1e6;  // penna_pos
  p.weight_speed = 1e5;     // penna_vel
  p.weight_accel = 1e5;     // penna_acc
  p.attitude = AttitudeLimits{};
  p.weight_body_rate = 1e5;  // penna_omg
  p.weight_thrust = 1e5;     // penna_thr
  p.thrust_mass_kg = 1.64;   // flatness/mass: SUPER's thrust is a force
  p.smoothing = 0.01;        // smooth_eps
  p.quadrature_per_piece = 12;  // integral_reso
  return p;
}

TrajOptOptions JointBackupSolverSettings() { return SupersLbfgsSettings(16, 1e-6, 2000); }

JointBackupOptions LegacyJointBackupOptions() {
  JointBackupOptions o;
  o.penalties.thrust_mass_kg = 1.0;
  o.solver.backend = LbfgsBackend::kLiblbfgs;
  o.solver.lbfgs_bracketing = false;
  o.supers_acceptance = false;
  return o;
}

int JointBackupDimension(const JointBackupOptions& options) { return 2 + 3 * options.pieces; }

bool JointBackupWellPosed(const JointBackupProblem& pr, const JointBackupOptions& o) {
  return o.pieces >= 1 && !pr.exploratory.empty() && pr.te_s > pr.t0_s + 1e-6 &&
         pr.polytope.normalized().num_faces() > 0 && pr.initial_rest.allFinite();
}

namespace {
// SUPER's starting point of a well-posed problem.
std::vector<double> InitialPoint(const JointBackupProblem& pr, const JointBackupOptions& o) {
  const int n = o.pieces;
  std::vector<double> x(static_cast<std::size_t>(JointBackupDimension(o)), 0.0);
  const Interval window{pr.t0_s, pr.te_s};
  const double ts = std::clamp(pr.initial_branch_s, pr.t0_s, pr.te_s);
  x[0] = TToTau(std::max(pr.initial_duration_s, o.min_initial_duration_s));
  // SUPER's start: the waypoints evenly on the line from the head to the rest point.
  const Vec3 head = pr.exploratory.position(ts);
  const Vec3 step = (pr.initial_rest - head) / n;
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k < 3; ++k) x[1 + 3 * i + k] = head[k] + step[k] * (i + 1);
  for (int k = 0; k < 3; ++k) x[1 + 3 * (n - 1) + k] = pr.initial_rest[k];
  x[1 + 3 * n] = window.sigma_of(ts);
  return x;
}
}  // namespace

std::vector<double> JointBackupInitialPoint(const JointBackupProblem& pr, const JointBackupOptions& o) {
  if (!JointBackupWellPosed(pr, o)) return {};
  return InitialPoint(pr, o);
}

double JointBackupCost(const JointBackupProblem& problem, const JointBackupOptions& options,
                       const std::vector<double>& x, std::vector<double>* grad) {
  if (grad) grad->assign(x.size(), 0.0);
  if (!JointBackupWellPosed(problem, options) ||
      x.size() != static_cast<std::size_t>(JointBackupDimension(options)))
    return std::numeric_limits<double>::quiet_NaN();
  Snap minco;
  Workspace ws;
  const Evaluation ev = Evaluate(problem, options, Faces{NormalizedFaces(problem.polytope)}, x.data(),
                                 grad ? grad->data() : nullptr, &minco, &ws);
  return ev.ok ? ev.cost : std::numeric_limits<double>::quiet_NaN();
}

JointBackupResult OptimizeJointBackup(const JointBackupProblem& pr, const JointBackupOptions& o) {
  JointBackupResult out;
  if (!JointBackupWellPosed(pr, o)) {
    out.message = "degenerate backup problem";
    return out;
  }
  Faces unit{NormalizedFaces(pr.polytope)};
  std::vector<InactiveBall> balls = NodeBalls(o.pieces, o.penalties);
  unit.inactive = &balls;
  std::vector<double> x = InitialPoint(pr, o);
  Snap minco;
  Workspace ws;
  int evaluations = 0;
  const lbfgs::Objective f = CountedObjective(
      [&](const double* xv, double* g) { return Evaluate(pr, o, unit, xv, g, &minco, &ws); }, x.size(), &evaluations);
  const lbfgs::Outcome run = lbfgs::Minimize(o.solver.backend, o.solver, f, &x);
  out.evaluations = evaluations;
  // A run whose line search failed is no backup (SUPER: lbfgs_optimize's negative return).
  if (run.stop == lbfgs::Stop::kFailed) {
    out.message = "L-BFGS failed (code " + std::to_string(run.code) + ")";
    if (o.supers_acceptance) return out;
  }
  // The trajectory of the returned point (the last evaluation may have been another one), every
  // face evaluated.
  unit.inactive = nullptr;
  const Evaluation ev = Evaluate(pr, o, unit, x.data(), nullptr, &minco, &ws);
  if (!ev.ok) {
    out.message = "non-finite cost at the result";
    return out;
  }
  const Interval window{pr.t0_s, pr.te_s};
  out.branch_s = window.at(x[1 + 3 * o.pieces]);
  out.duration_s = TauToT(x[0]);
  out.cost = ev.cost;
  out.max_corridor_violation_m = ev.max_face_violation;
  out.peaks = ev.peaks;
  // SUPER's node test (its face test never fires there: penalty_log(1) is not updated).
  const std::string refusal = o.supers_acceptance ? SupersNodeTestFailure(ev.peaks, o.penalties, /*check_face=*/false,
                                                                         /*check_speed=*/true)
                                                 : std::string();
  if (!refusal.empty()) {
    out.message = "SUPER's node test: " + refusal;
    return out;
  }
  out.trajectory = minco.trajectory(out.branch_s);
  out.ok = true;
  return out;
}

}  // namespace spot::super
