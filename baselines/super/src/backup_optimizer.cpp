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

namespace spot::super {
namespace {

// GCOPTER's map of an unconstrained tau to a duration T > 0 (C1 at tau = 0, T(0) = 1), its
// inverse and its derivative.
double TauToT(double tau) { return tau > 0.0 ? (0.5 * tau + 1.0) * tau + 1.0 : 1.0 / ((0.5 * tau - 1.0) * tau + 1.0); }
double TToTau(double t) { return t > 1.0 ? std::sqrt(2.0 * t - 1.0) - 1.0 : 1.0 - std::sqrt(2.0 / t - 1.0); }
double DTDTau(double tau) {
  if (tau > 0.0) return tau + 1.0;
  const double den = (0.5 * tau - 1.0) * tau + 1.0;
  return (1.0 - tau) / (den * den);
}

// SUPER's map of an unconstrained sigma to ts in [lo, hi]: ts = mid + half sin(sigma).
struct Interval {
  double lo = 0.0, hi = 0.0;
  double mid() const { return 0.5 * (lo + hi); }
  double half() const { return 0.5 * (hi - lo); }
  double at(double sigma) const { return mid() + half() * std::sin(sigma); }
  double sigma_of(double t) const { return std::asin(std::clamp((t - mid()) / half(), -1.0, 1.0)); }
};

using Snap = Minco<4>;
// The polytope's faces with unit normals, (a_x, a_y, a_z, b) contiguous, 1 + max |b| over them, and
// (optionally) the samples' inactive balls of the run (penalty.hpp).
struct Faces {
  std::vector<Eigen::Vector4d> rows;
  double scale = 1.0;
  std::vector<InactiveBall>* inactive = nullptr;
};
Faces UnitFaces(const HPolytope& p) {
  const HPolytope u = p.normalized();
  Faces out;
  out.rows.resize(static_cast<std::size_t>(u.num_faces()));
  for (int h = 0; h < u.num_faces(); ++h) {
    out.rows[h] = Eigen::Vector4d(u.A(h, 0), u.A(h, 1), u.A(h, 2), u.b(h));
    out.scale = std::max(out.scale, 1.0 + std::abs(u.b(h)));
  }
  return out;
}

struct Evaluation {
  double cost = 0.0;
  double max_face_violation = -std::numeric_limits<double>::infinity();
  bool ok = false;
};

// The cost at x; with grad, its gradient. `minco` holds the trajectory of x afterwards.
Evaluation Evaluate(const JointBackupProblem& pr, const JointBackupOptions& o, const Faces& faces,
                    const double* x, double* grad, Snap* minco) {
  Evaluation ev;
  const int n = o.pieces;
  const Interval window{pr.t0_s, pr.te_s};
  const double tau = x[0];
  const double total = TauToT(tau);
  const double sigma = x[1 + 3 * n];
  const double ts = window.at(sigma);
  Snap::Boundary head, tail = Snap::Boundary::Zero();
  for (int k = 0; k < 4; ++k) head.col(k) = pr.exploratory.evaluate(ts, k);
  tail.col(0) = Vec3(x[1 + 3 * (n - 1)], x[2 + 3 * (n - 1)], x[3 + 3 * (n - 1)]);
  Eigen::Matrix3Xd inner(3, n - 1);
  for (int i = 0; i + 1 < n; ++i) inner.col(i) = Vec3(x[1 + 3 * i], x[2 + 3 * i], x[3 + 3 * i]);
  const Eigen::VectorXd times = Eigen::VectorXd::Constant(n, total / n);
  minco->set_conditions(head, tail, n);
  if (!minco->set_parameters(inner, times)) return ev;

  // The sampled penalties (constraintsFunctional): coefficient and duration gradients per piece.
  const Eigen::MatrixX3d& c = minco->coeffs();
  Eigen::MatrixX3d grad_c = Eigen::MatrixX3d::Zero(c.rows(), 3);
  Eigen::VectorXd grad_t = Eigen::VectorXd::Zero(n);
  const double vmax2 = o.max_speed_mps * o.max_speed_mps, amax2 = o.max_accel_mps2 * o.max_accel_mps2;
  const double mu = o.smoothing;
  const int res = std::max(1, o.quadrature_per_piece);
  double cost = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 8, 3> ci = c.block<8, 3>(8 * i, 0);
    const double step = times(i) / res;
    for (int j = 0; j <= res; ++j) {
      const double s = j * step;
      Eigen::Matrix<double, 8, 1> b0, b1, b2, b3, b4;
      double pw[8];
      pw[0] = 1.0;
      for (int p = 1; p < 8; ++p) pw[p] = pw[p - 1] * s;
      for (int p = 0; p < 8; ++p) {
        b0(p) = pw[p];
        b1(p) = p >= 1 ? p * pw[p - 1] : 0.0;
        b2(p) = p >= 2 ? p * (p - 1) * pw[p - 2] : 0.0;
        b3(p) = p >= 3 ? p * (p - 1) * (p - 2) * pw[p - 3] : 0.0;
        b4(p) = p >= 4 ? p * (p - 1) * (p - 2) * (p - 3) * pw[p - 4] : 0.0;
      }
      const Vec3 pos = ci.transpose() * b0, vel = ci.transpose() * b1, acc = ci.transpose() * b2,
                 jer = ci.transpose() * b3, sna = ci.transpose() * b4;
      Vec3 g_pos = Vec3::Zero(), g_vel = Vec3::Zero(), g_acc = Vec3::Zero();
      double pena = 0.0, df = 0.0;
      // Most faces are inactive: the penalty and its gradient vanish at viol <= 0. A sample whose
      // faces are surely all inactive skips them (its maximum violation is then not tracked: the
      // result's is computed without the balls).
      InactiveBall* ball = faces.inactive ? &(*faces.inactive)[static_cast<std::size_t>(i * (res + 1) + j)] : nullptr;
      if (!ball || !FacesSurelyInactive(*ball, faces.scale, pos)) {
        double slack = std::numeric_limits<double>::infinity();
        bool active = false;
        for (const Eigen::Vector4d& face : faces.rows) {
          const double viol = face[0] * pos[0] + face[1] * pos[1] + face[2] * pos[2] - face[3];
          ev.max_face_violation = std::max(ev.max_face_violation, viol);
          slack = std::min(slack, -viol);
          if (viol > 0.0) {
            pena += o.weight_corridor * SmoothedL1(viol, mu, &df);
            g_pos += o.weight_corridor * df * face.head<3>();
            active = true;
          }
        }
        if (ball) {
          ball->p = pos;
          ball->slack = !active && std::isfinite(slack) ? slack : 0.0;
        }
      }
      {
        const double f = SmoothedL1(vel.squaredNorm() - vmax2, mu, &df);
        pena += o.weight_speed * f;
        g_vel += o.weight_speed * df * 2.0 * vel;
      }
      {
        const double f = SmoothedL1(acc.squaredNorm() - amax2, mu, &df);
        pena += o.weight_accel * f;
        g_acc += o.weight_accel * df * 2.0 * acc;
      }
      Vec3 g_jer = Vec3::Zero();
      if (o.attitude) {
        const AttitudeLimits& lim = *o.attitude;
        const AttitudeDemand d = DemandAt(acc, jer);
        const double w2max = lim.max_body_rate_radps * lim.max_body_rate_radps;
        const double mean = 0.5 * (lim.max_thrust_mps2 + lim.min_thrust_mps2);
        const double radius = 0.5 * (lim.max_thrust_mps2 - lim.min_thrust_mps2);
        double df_w = 0.0, df_t = 0.0;
        const double f_w = SmoothedL1(d.body_rate_radps.squaredNorm() - w2max, mu, &df_w);
        const double f_t =
            SmoothedL1((d.thrust_mps2 - mean) * (d.thrust_mps2 - mean) - radius * radius, mu, &df_t);
        if (df_w > 0.0 || df_t > 0.0 || f_w > 0.0 || f_t > 0.0) {
          pena += o.weight_body_rate * f_w + o.weight_thrust * f_t;
          DemandBackward(acc, jer, o.weight_body_rate * df_w * 2.0 * d.body_rate_radps,
                         o.weight_thrust * df_t * 2.0 * (d.thrust_mps2 - mean), &g_acc, &g_jer);
        }
      }
      const double node = (j == 0 || j == res) ? 0.5 : 1.0;
      const double alpha = static_cast<double>(j) / res;
      grad_c.block<8, 3>(8 * i, 0) += (b0 * g_pos.transpose() + b1 * g_vel.transpose() + b2 * g_acc.transpose() +
                                      b3 * g_jer.transpose()) *
                                     (node * step);
      grad_t(i) += (g_pos.dot(vel) + g_vel.dot(acc) + g_acc.dot(jer) + g_jer.dot(sna)) * alpha * node * step +
                   node * pena / res;
      cost += node * step * pena;
    }
  }
  cost += o.weight_time * total + o.weight_branch * (pr.te_s - ts);
  ev.cost = cost;
  ev.ok = std::isfinite(cost);
  if (!grad) return ev;

  Eigen::Matrix3Xd grad_inner;
  Eigen::VectorXd grad_times;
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
  for (int k = 0; k < 4; ++k) grad_ts += grad_head.col(k).dot(pr.exploratory.evaluate(ts, k + 1));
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

TrajOptOptions JointBackupSolverSettings() {
  TrajOptOptions s;
  s.backend = LbfgsBackend::kLiblbfgs;
  s.lbfgs_memory = 16;
  s.lbfgs_past = 3;
  s.relative_tolerance = 1e-6;
  s.max_evaluations = 2000;
  return s;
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
  const Evaluation ev =
      Evaluate(problem, options, UnitFaces(problem.polytope), x.data(), grad ? grad->data() : nullptr, &minco);
  return ev.ok ? ev.cost : std::numeric_limits<double>::quiet_NaN();
}

JointBackupResult OptimizeJointBackup(const JointBackupProblem& pr, const JointBackupOptions& o) {
  JointBackupResult out;
  if (!JointBackupWellPosed(pr, o)) {
    out.message = "degenerate backup problem";
    return out;
  }
  Faces unit = UnitFaces(pr.polytope);
  std::vector<InactiveBall> balls(static_cast<std::size_t>(o.pieces * (std::max(1, o.quadrature_per_piece) + 1)));
  unit.inactive = &balls;
  std::vector<double> x = InitialPoint(pr, o);
  Snap minco;
  int evaluations = 0;
  const lbfgs::Objective f = [&](const double* xv, double* g) {
    ++evaluations;
    const Evaluation ev = Evaluate(pr, o, unit, xv, g, &minco);
    if (ev.ok) return ev.cost;
    // As the corridor optimiser does: +inf, which every backend's line search backs off from.
    if (g) std::fill(g, g + x.size(), 0.0);
    return std::numeric_limits<double>::infinity();
  };
  const lbfgs::Outcome run = lbfgs::Minimize(o.solver.backend, o.solver, f, &x);
  out.evaluations = evaluations;
  // A run the backend ended early (line search) still returns its best point; the planner's
  // hand-over checks decide whether that is a backup.
  if (run.stop == lbfgs::Stop::kFailed) out.message = "L-BFGS stopped early (code " + std::to_string(run.code) + ")";
  // The trajectory of the returned point (the last evaluation may have been another one), every
  // face evaluated.
  unit.inactive = nullptr;
  const Evaluation ev = Evaluate(pr, o, unit, x.data(), nullptr, &minco);
  if (!ev.ok) {
    out.message = "non-finite cost at the result";
    return out;
  }
  const Interval window{pr.t0_s, pr.te_s};
  out.branch_s = window.at(x[1 + 3 * o.pieces]);
  out.duration_s = TauToT(x[0]);
  out.cost = ev.cost;
  out.max_corridor_violation_m = ev.max_face_violation;
  out.trajectory = minco.trajectory(out.branch_s);
  out.ok = true;
  return out;
}

}  // namespace spot::super
