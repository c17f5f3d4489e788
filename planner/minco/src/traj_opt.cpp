// Corridor trajectory optimisation in GCOPTER's style (Wang et al., T-RO 2022, Sec. VI) with the
// SPOT paper's choices: fixed durations, waypoints as squared-normalised convex combinations of the
// intersection vertices (paper eq. (5)), trapezoidal sampled penalties, L-BFGS (NLopt by default;
// spot/minco/lbfgs.hpp holds the backends, none of which lets an exception escape into a trial).
#include "spot/minco/traj_opt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/minco/lbfgs.hpp"
#include "spot/corridor/vertices.hpp"
#include "spot/minco/minco.hpp"
#include "spot/minco/penalty.hpp"

namespace spot {
namespace {

// Convex weights w (on the simplex) with V w close to q: Frank-Wolfe with exact line search.
Eigen::VectorXd ConvexWeights(const Eigen::Matrix3Xd& v, const Vec3& q) {
  const int k = static_cast<int>(v.cols());
  Eigen::VectorXd w = Eigen::VectorXd::Constant(k, 1.0 / k);
  // V w once per iteration and the gradient in one buffer: the same products as evaluated inside
  // the expressions (Eigen evaluates a product operand into a temporary first), without an
  // allocation and a second product per iteration.
  Eigen::VectorXd grad(k);
  for (int it = 0; it < 200; ++it) {
    const Vec3 vw = v * w;
    const Vec3 res = vw - q;
    grad.noalias() = v.transpose() * res;
    int best = 0;
    grad.minCoeff(&best);
    const Vec3 d = v.col(best) - vw;
    const double dd = d.squaredNorm();
    if (dd < 1e-24) break;
    const double step = std::clamp(-res.dot(d) / dd, 0.0, 1.0);
    if (step <= 0.0) break;
    w *= (1.0 - step);
    w(best) += step;
  }
  // Keep every weight strictly positive so no xi starts at a stationary zero.
  const double eps = 1e-3;
  return (1.0 - eps) * w.array() + eps / k;
}

template <int S>
struct Problem {
  Minco<S> minco;
  std::vector<HPolytope> polys;            // unit rows
  std::vector<Eigen::Matrix3Xd> vertices;  // per interior waypoint
  std::vector<int> offsets;                // start of each waypoint's xi in x
  Eigen::VectorXd durations;
  TrajOptOptions opt;
  int evaluations = 0;
  bool failed = false;
  // Per piece and quadrature sample j: the basis [t^p, d/dt, d2/dt2, d3/dt3] at tau_j (durations
  // are fixed, so these are computed once) and the trapezoidal weight.
  std::vector<Eigen::Matrix<double, Minco<S>::kCoeffs, 4>> basis;
  std::vector<double> sample_weight;
  // Faces of polys[i] as contiguous (a_x, a_y, a_z, b) rows, and 1 + max |b| over them (the
  // scale of the rounding error of a face value).
  std::vector<std::vector<Eigen::Vector4d>> faces;
  std::vector<double> face_scale;
  // Per quadrature sample: a point where every face of the sample's polytope was inactive
  // (penalty.hpp, FacesSurelyInactive).
  mutable std::vector<InactiveBall> inactive;
  // Workspaces reused by every evaluation.
  Eigen::Matrix3Xd q_work;
  Eigen::MatrixX3d grad_c_work;
  Eigen::Matrix3Xd grad_q_work;
  Eigen::VectorXd grad_t_work;
  Eigen::VectorXd zero_t;

  // Fill basis, sample_weight and faces (after polys and durations are set).
  void Precompute() {
    const int kc = Minco<S>::kCoeffs;
    const int kappa = std::max(1, opt.quadrature_per_piece);
    basis.clear();
    sample_weight.clear();
    for (int i = 0; i < durations.size(); ++i) {
      const double t_piece = durations(i);
      for (int j = 0; j <= kappa; ++j) {
        const double tau = t_piece * j / kappa;
        sample_weight.push_back((j == 0 || j == kappa ? 0.5 : 1.0) * t_piece / kappa);
        double pw[kc];
        pw[0] = 1.0;
        for (int p = 1; p < kc; ++p) pw[p] = pw[p - 1] * tau;
        Eigen::Matrix<double, kc, 4> bm = Eigen::Matrix<double, kc, 4>::Zero();
        for (int p = 0; p < kc; ++p) {
          bm(p, 0) = pw[p];
          if (p >= 1) bm(p, 1) = p * pw[p - 1];
          if (p >= 2) bm(p, 2) = p * (p - 1) * pw[p - 2];
          if (p >= 3) bm(p, 3) = p * (p - 1) * (p - 2) * pw[p - 3];
        }
        basis.push_back(bm);
      }
    }
    faces.assign(polys.size(), {});
    face_scale.assign(polys.size(), 1.0);
    for (std::size_t i = 0; i < polys.size(); ++i) {
      for (int h = 0; h < polys[i].num_faces(); ++h) {
        faces[i].push_back(Eigen::Vector4d(polys[i].A(h, 0), polys[i].A(h, 1), polys[i].A(h, 2), polys[i].b(h)));
        face_scale[i] = std::max(face_scale[i], 1.0 + std::abs(polys[i].b(h)));
      }
    }
    inactive.assign(sample_weight.size(), InactiveBall{});
    zero_t = Eigen::VectorXd::Zero(durations.size());
  }

  void Waypoints(const double* x, Eigen::Matrix3Xd* q_out) const {
    Eigen::Matrix3Xd& q = *q_out;
    q.resize(3, static_cast<Eigen::Index>(vertices.size()));
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const int k = static_cast<int>(vertices[i].cols());
      Eigen::Map<const Eigen::VectorXd> xi(x + offsets[i], k);
      const double s = xi.squaredNorm();
      q.col(i) = s > 1e-300 ? Vec3(vertices[i] * xi.cwiseAbs2() / s) : Vec3(vertices[i].rowwise().mean());
    }
  }

  // True when every face of piece i's polytope is certainly inactive at p (penalty.hpp).
  bool FacesSurelyInactive(int i, std::size_t sample, const Vec3& p) const {
    return spot::FacesSurelyInactive(inactive[sample], face_scale[static_cast<std::size_t>(i)], p);
  }

  // The corridor terms of one sample at p, added into *cost and g's position column face by face;
  // *max_violation (if non-null) takes the largest face value. Records the sample's inactive ball
  // (or clears it). True when a face is active.
  bool FaceTerms(int i, std::size_t sample, const Vec3& p, double w, double* cost, Eigen::Matrix<double, 3, 4>* g,
                 double* max_violation) const {
    const double px = p.x(), py = p.y(), pz = p.z();
    const double mu = opt.smoothing;
    double df = 0.0;
    bool active = false;
    double slack = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector4d& f : faces[static_cast<std::size_t>(i)]) {
      const double viol = f(0) * px + f(1) * py + f(2) * pz - f(3);
      if (max_violation) *max_violation = std::max(*max_violation, viol);
      slack = std::min(slack, -viol);
      if (viol <= 0.0) continue;
      *cost += opt.weight_corridor * w * SmoothedL1(viol, mu, &df);
      g->col(0) += opt.weight_corridor * w * df * f.head<3>();
      active = true;
    }
    InactiveBall& ball = inactive[sample];
    ball.p = p;
    ball.slack = !active && std::isfinite(slack) ? slack : 0.0;
    return active;
  }

  // Sampled penalties of the current coefficients; adds dK/dc into grad (if non-null).
  double Penalties(Eigen::MatrixX3d* grad, double* max_violation, double* max_speed) const {
    constexpr int kc = Minco<S>::kCoeffs;
    const int kappa = std::max(1, opt.quadrature_per_piece);
    const double mu = opt.smoothing;
    const double vmax2 = opt.max_speed_mps * opt.max_speed_mps;
    const double amax2 = opt.max_accel_mps2 * opt.max_accel_mps2;
    const double jmax2 = opt.max_jerk_mps3 * opt.max_jerk_mps3;
    const bool jerk = opt.max_jerk_mps3 > 0.0;
    double cost = 0.0;
    for (int i = 0; i < minco.pieces(); ++i) {
      const Eigen::Matrix<double, kc, 3> c = minco.coeffs().template block<kc, 3>(kc * i, 0);
      Eigen::Matrix<double, kc, 3> grad_piece = Eigen::Matrix<double, kc, 3>::Zero();
      bool touched = false;
      for (int j = 0; j <= kappa; ++j) {
        const std::size_t sample = static_cast<std::size_t>(i) * static_cast<std::size_t>(kappa + 1) + j;
        const Eigen::Matrix<double, kc, 4>& bm = basis[sample];
        const double w = sample_weight[sample];
        // pos, vel, acc, jerk; the jerk column only when its penalty is on (SPOT's and SUPER's
        // optimisers have none): each column is the same dot products either way.
        Eigen::Matrix<double, 3, 4> d;
        if (jerk) {
          d.noalias() = c.transpose() * bm;
        } else {
          d.template leftCols<3>().noalias() = c.transpose() * bm.template leftCols<3>();
          d.col(3).setZero();
        }
        Eigen::Matrix<double, 3, 4> g = Eigen::Matrix<double, 3, 4>::Zero();
        int active = 0;  // bit m: column m of g (position, velocity, acceleration, jerk) is set
        double df = 0.0;
        const Vec3 p = d.col(0);
        if ((max_violation || !FacesSurelyInactive(i, sample, p)) && FaceTerms(i, sample, p, w, &cost, &g, max_violation))
          active = 1;
        const double v2 = d.col(1).squaredNorm();
        if (max_speed) *max_speed = std::max(*max_speed, std::sqrt(v2));
        if (v2 > vmax2) {
          cost += opt.weight_dynamics * w * SmoothedL1(v2 - vmax2, mu, &df);
          g.col(1) += opt.weight_dynamics * w * df * 2.0 * d.col(1);
          active |= 2;
        }
        const double a2 = d.col(2).squaredNorm();
        if (a2 > amax2) {
          cost += opt.weight_dynamics * w * SmoothedL1(a2 - amax2, mu, &df);
          g.col(2) += opt.weight_dynamics * w * df * 2.0 * d.col(2);
          active |= 4;
        }
        if (jerk) {
          const double j2 = d.col(3).squaredNorm();
          if (j2 > jmax2) {
            cost += opt.weight_dynamics * w * SmoothedL1(j2 - jmax2, mu, &df);
            g.col(3) += opt.weight_dynamics * w * df * 2.0 * d.col(3);
            active |= 8;
          }
        }
        // Samples with no active penalty add nothing to the gradient (most of them, near the end).
        // With one column of g set, bm * g^T is that column's outer product: the full product
        // sums the four columns' outer products in order and the unset ones add exact zeros, so the
        // bits are the same (up to the sign of a zero entry) for a quarter of the work.
        if (grad && active) {
          const int m = active == 1 ? 0 : active == 2 ? 1 : active == 4 ? 2 : active == 8 ? 3 : -1;
          if (m >= 0) {
            grad_piece.noalias() += bm.col(m) * g.col(m).transpose();
          } else {
            grad_piece.noalias() += bm * g.transpose();
          }
          touched = true;
        }
      }
      if (grad && touched) grad->template block<kc, 3>(kc * i, 0) += grad_piece;
    }
    return cost;
  }

  double Evaluate(const double* x, double* grad_x) {
    ++evaluations;
    Eigen::Matrix3Xd& q = q_work;
    Waypoints(x, &q);
    if (!minco.set_parameters(q, durations)) {
      failed = true;
      return std::numeric_limits<double>::infinity();
    }
    double cost = opt.weight_energy * minco.energy();
    if (!grad_x) return FinishCost(cost + Penalties(nullptr, nullptr, nullptr));
    Eigen::MatrixX3d& grad_c = grad_c_work;
    grad_c.setZero(minco.coeffs().rows(), 3);
    minco.add_energy_grad_coeffs(&grad_c);
    grad_c *= opt.weight_energy;
    cost += Penalties(&grad_c, nullptr, nullptr);
    {
      Eigen::Matrix3Xd& grad_q = grad_q_work;
      minco.propagate_grad(grad_c, zero_t, &grad_q, &grad_t_work);
      for (std::size_t i = 0; i < vertices.size(); ++i) {
        const int k = static_cast<int>(vertices[i].cols());
        Eigen::Map<const Eigen::VectorXd> xi(x + offsets[i], k);
        const double s = std::max(xi.squaredNorm(), 1e-300);
        for (int m = 0; m < k; ++m)
          grad_x[offsets[i] + m] = 2.0 * xi(m) / s * (vertices[i].col(m) - q.col(i)).dot(grad_q.col(i));
      }
    }
    return FinishCost(cost);
  }

  // Flags a non-finite cost as a failure.
  double FinishCost(double cost) {
    if (!std::isfinite(cost)) failed = true;
    return cost;
  }
};

// Boundary conditions, normalised corridor and per-piece precomputation of the problem.
template <int S>
void SetUpProblem(const State& start, const State& goal, const Corridor& corridor,
                  const std::vector<double>& durations_s, const TrajOptOptions& options,
                  Problem<S>* prob) {
  const int n = static_cast<int>(corridor.size());
  prob->opt = options;
  prob->durations = Eigen::Map<const Eigen::VectorXd>(durations_s.data(), n);
  typename Minco<S>::Boundary head, tail;
  const Vec3 hs[4] = {start.p, start.v, start.a, start.j};
  const Vec3 ts[4] = {goal.p, goal.v, goal.a, goal.j};
  for (int k = 0; k < S; ++k) {
    head.col(k) = hs[k];
    tail.col(k) = ts[k];
  }
  prob->minco.set_conditions(head, tail, n);
  for (const HPolytope& p : corridor) prob->polys.push_back(p.normalized());
  prob->Precompute();
}

// Each inner waypoint as convex weights (square roots in *x) over the vertices of the overlap of
// its two polytopes. False (with out->status/message) when an overlap is empty.
template <int S>
bool InitialWaypointWeights(const Corridor& corridor, const std::vector<Vec3>& initial_waypoints,
                            Problem<S>* prob, std::vector<double>* x, TrajOptResult* out) {
  const int n = static_cast<int>(corridor.size());
  for (int i = 0; i + 1 < n; ++i) {
    const std::vector<Vec3> verts = EnumerateVertices(Intersect(corridor[i], corridor[i + 1]));
    if (verts.empty()) {
      out->status = TrajOptStatus::kNoVertices;
      out->message = "polytopes " + std::to_string(i) + " and " + std::to_string(i + 1) + " do not intersect";
      return false;
    }
    Eigen::Matrix3Xd v(3, verts.size());
    for (std::size_t k = 0; k < verts.size(); ++k) v.col(k) = verts[k];
    const Eigen::VectorXd w = ConvexWeights(v, initial_waypoints[i]);
    prob->offsets.push_back(static_cast<int>(x->size()));
    for (int k = 0; k < w.size(); ++k) x->push_back(std::sqrt(w(k)));
    prob->vertices.push_back(std::move(v));
  }
  return true;
}

// L-BFGS from *x (updated in place, *cost set) with the options' backend. A run that gives up
// without progress (NLopt's L-BFGS occasionally fails its very first line search) is restarted
// from the vertex centroids, a deterministic and well-scaled second start.
template <int S>
lbfgs::Outcome RunLbfgs(const TrajOptOptions& options, double initial_cost, Problem<S>* prob,
                        std::vector<double>* xp, double* cost) {
  std::vector<double>& x = *xp;
  const lbfgs::Objective objective = [prob](const double* xv, double* grad) { return prob->Evaluate(xv, grad); };
  lbfgs::Outcome run;
  run.stop = lbfgs::Stop::kConverged;
  for (int attempt = 0; attempt < 2 && !x.empty(); ++attempt) {
    if (attempt == 1) {
      for (std::size_t i = 0; i < prob->vertices.size(); ++i) {
        const int k = static_cast<int>(prob->vertices[i].cols());
        for (int m = 0; m < k; ++m) x[prob->offsets[i] + m] = std::sqrt(1.0 / k);
      }
    }
    run = lbfgs::Minimize(options.backend, options, objective, &x);
    *cost = run.cost;
    if (prob->failed) break;
    if (run.stop != lbfgs::Stop::kFailed || *cost < initial_cost) break;
  }
  return run;
}

// The result at the returned point x: re-evaluated so the coefficients match x, then the status
// from NLopt's code and the progress over the initial cost.
template <int S>
void FinishResult(const State& start, double initial_cost, const lbfgs::Outcome& run, const std::vector<double>& x,
                  Problem<S>* prob, TrajOptResult* out) {
  const std::string code = std::string(to_string(prob->opt.backend)) + " code " + std::to_string(run.code);
  const double final_cost = prob->Evaluate(x.data(), nullptr);
  out->evaluations = prob->evaluations;
  out->cost = final_cost;
  if (prob->failed || !std::isfinite(final_cost)) {
    out->status = TrajOptStatus::kNumericalFailure;
    out->message = "non-finite cost during optimisation (" + code + ")";
    return;
  }
  out->max_corridor_violation_m = -std::numeric_limits<double>::infinity();
  prob->Penalties(nullptr, &out->max_corridor_violation_m, &out->max_speed_mps);
  out->trajectory = prob->minco.trajectory(start.t_s);
  if (run.stop == lbfgs::Stop::kFailed) {
    const std::string name = to_string(prob->opt.backend);
    if (final_cost < initial_cost) {
      out->status = TrajOptStatus::kSuccess;
      out->message = name + " stopped early (code " + std::to_string(run.code) + ")";
    } else {
      out->status = TrajOptStatus::kNoProgress;
      out->message = name + " failed without progress (code " + std::to_string(run.code) + ")";
    }
    return;
  }
  out->status = TrajOptStatus::kSuccess;
}

template <int S>
TrajOptResult Optimize(const State& start, const State& goal, const Corridor& corridor,
                       const std::vector<double>& durations_s, const std::vector<Vec3>& initial_waypoints,
                       const TrajOptOptions& options) {
  TrajOptResult out;
  Problem<S> prob;
  SetUpProblem(start, goal, corridor, durations_s, options, &prob);
  std::vector<double> x;
  if (!InitialWaypointWeights(corridor, initial_waypoints, &prob, &x, &out)) return out;
  const double initial_cost = prob.Evaluate(x.data(), nullptr);
  if (prob.failed) {
    out.status = TrajOptStatus::kInfeasibleStart;
    out.message = "MINCO system could not be solved at the initial waypoints";
    return out;
  }
  double cost = initial_cost;
  const lbfgs::Outcome run = RunLbfgs(options, initial_cost, &prob, &x, &cost);
  FinishResult(start, initial_cost, run, x, &prob, &out);
  return out;
}

}  // namespace

TrajOptOptions SpotSolverSettings(TrajOptOptions base) {
  base.lbfgs_memory = 8;
  base.stall_evaluations = 20;
  base.stall_relative = 1e-3;
  base.backend = LbfgsBackend::kLiblbfgs;
  return base;
}

const char* to_string(LbfgsBackend b) {
  switch (b) {
    case LbfgsBackend::kNlopt: return "nlopt";
    case LbfgsBackend::kLiblbfgs: return "liblbfgs";
    case LbfgsBackend::kLbfgspp: return "lbfgspp";
  }
  return "unknown";
}

std::optional<LbfgsBackend> LbfgsBackendNamed(std::string_view name) {
  for (LbfgsBackend b : {LbfgsBackend::kNlopt, LbfgsBackend::kLiblbfgs, LbfgsBackend::kLbfgspp})
    if (name == to_string(b)) return b;
  return std::nullopt;
}

const char* to_string(TrajOptStatus s) {
  switch (s) {
    case TrajOptStatus::kSuccess: return "success";
    case TrajOptStatus::kInvalidInput: return "invalid_input";
    case TrajOptStatus::kNoVertices: return "no_vertices";
    case TrajOptStatus::kInfeasibleStart: return "infeasible_start";
    case TrajOptStatus::kNumericalFailure: return "numerical_failure";
    case TrajOptStatus::kNoProgress: return "no_progress";
  }
  return "unknown";
}

TrajOptResult OptimizeInCorridor(const State& start, const State& goal, const Corridor& corridor,
                                 const std::vector<double>& durations_s,
                                 const std::vector<Vec3>& initial_waypoints, const TrajOptOptions& options) {
  TrajOptResult out;
  const std::size_t n = corridor.size();
  bool ok = n >= 1 && durations_s.size() == n && initial_waypoints.size() + 1 == n &&
            (options.order == 3 || options.order == 4);
  for (double t : durations_s) ok = ok && std::isfinite(t) && t > 0.0;
  for (const Vec3& q : initial_waypoints) ok = ok && q.allFinite();
  ok = ok && start.p.allFinite() && start.v.allFinite() && start.a.allFinite() && start.j.allFinite() &&
       goal.p.allFinite() && goal.v.allFinite() && goal.a.allFinite() && goal.j.allFinite();
  if (!ok) {
    out.status = TrajOptStatus::kInvalidInput;
    out.message = "need N polytopes, N positive durations, N-1 waypoints, finite states, order 3 or 4";
  } else if (options.order == 3) {
    out = Optimize<3>(start, goal, corridor, durations_s, initial_waypoints, options);
  } else {
    out = Optimize<4>(start, goal, corridor, durations_s, initial_waypoints, options);
  }
  if (options.observer) {
    TrajOptProblem problem{start, goal, corridor, durations_s, initial_waypoints, options};
    problem.options.observer = nullptr;
    options.observer(problem, out);
  }
  return out;
}

TrajOptResult OptimizeInCorridor(const TrajOptProblem& problem) {
  return OptimizeInCorridor(problem.start, problem.goal, problem.corridor, problem.durations_s,
                            problem.initial_waypoints, problem.options);
}

}  // namespace spot
