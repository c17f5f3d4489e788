// SUPER's exploratory optimiser: the cost of exp_traj_optimizer_s4.cpp (costFunctional and
// constraintsFunctional) with SUPER's exploratory configuration, over MINCO minimum snap (s = 4)
// and our L-BFGS layer (spot/minco/lbfgs.hpp). Variable layout: x = [tau_1 .. tau_N, q_1 .. q_{N-1}].
#include "spot/super/exploratory_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/corridor/ellipsoid.hpp"
#include "spot/minco/lbfgs.hpp"
#include "spot/minco/minco.hpp"

namespace spot::super {
namespace {

using Snap = Minco<4>;

// What one problem needs at every evaluation: the pieces' unit faces, the attractors, the
// boundary states.
struct Prepared {
  std::vector<UnitFaces> faces;
  std::vector<const UnitFaces*> piece_faces;
  Attractors attract;
  Snap::Boundary head = Snap::Boundary::Zero();
  Snap::Boundary tail = Snap::Boundary::Zero();
  int pieces = 0;
};

// ExploratoryWellPosed but for the polytopes' faces (checked once normalised, below).
bool StatesAndGuideWellPosed(const ExploratoryProblem& pr) {
  if (pr.corridor.empty() || pr.guide_path.size() < 2 || pr.guide_path.size() != pr.guide_stamps_s.size())
    return false;
  return pr.start.p.allFinite() && pr.start.v.allFinite() && pr.start.a.allFinite() && pr.start.j.allFinite() &&
         pr.goal.allFinite() && std::isfinite(pr.guide_stamps_s.back());
}

bool Prepare(const ExploratoryProblem& pr, Prepared* out) {
  if (!StatesAndGuideWellPosed(pr)) return false;
  out->faces.clear();
  for (const HPolytope& p : pr.corridor) {
    out->faces.push_back(NormalizedFaces(p));
    if (out->faces.back().rows.empty()) return false;
  }
  if (!ExploratoryAttractors(pr.corridor, &out->attract)) return false;
  out->pieces = static_cast<int>(pr.corridor.size());
  out->piece_faces.clear();
  for (const UnitFaces& f : out->faces) out->piece_faces.push_back(&f);
  out->head.col(0) = pr.start.p;
  out->head.col(1) = pr.start.v;
  out->head.col(2) = pr.start.a;
  out->head.col(3) = pr.start.j;
  out->tail = Snap::Boundary::Zero();
  out->tail.col(0) = pr.goal;
  return true;
}

struct Evaluation {
  double cost = 0.0;
  PenaltyPeaks peaks;
  bool ok = false;
};

// The cost at x; with grad, its gradient. `minco` holds the trajectory of x afterwards.
Evaluation Evaluate(const Prepared& pp, const ExploratoryOptions& o, std::vector<InactiveBall>* balls,
                    const double* x, double* grad, Snap* minco) {
  Evaluation ev;
  const int n = pp.pieces;
  Eigen::VectorXd times(n);
  for (int i = 0; i < n; ++i) times(i) = TauToT(x[i]);
  Eigen::Matrix3Xd inner(3, n - 1);
  for (int i = 0; i + 1 < n; ++i) inner.col(i) = Vec3(x[n + 3 * i], x[n + 3 * i + 1], x[n + 3 * i + 2]);
  minco->set_conditions(pp.head, pp.tail, n);
  if (!minco->set_parameters(inner, times)) return ev;
  Eigen::MatrixX3d grad_c = Eigen::MatrixX3d::Zero(minco->coeffs().rows(), 3);
  Eigen::VectorXd grad_t = Eigen::VectorXd::Zero(n);
  double cost = 0.0;
  if (o.weight_energy > 0.0) {
    cost = o.weight_energy * minco->energy();
    minco->add_energy_grad_coeffs(&grad_c);
    minco->add_energy_grad_durations(&grad_t);
    if (o.weight_energy != 1.0) {
      grad_c *= o.weight_energy;
      grad_t *= o.weight_energy;
    }
  }
  AddSampledPenalties(minco->coeffs(), times, pp.piece_faces, &pp.attract, o.penalties, balls, &cost, &grad_c, &grad_t,
                      &ev.peaks);
  cost += o.weight_time * times.sum();
  ev.cost = cost;
  ev.ok = std::isfinite(cost);
  if (!grad) return ev;
  Eigen::Matrix3Xd grad_inner;
  Eigen::VectorXd grad_times;
  minco->propagate_grad(grad_c, grad_t, &grad_inner, &grad_times);
  for (int i = 0; i < n; ++i) grad[i] = (grad_times(i) + o.weight_time) * DTDTau(x[i]);
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k < 3; ++k) grad[n + 3 * i + k] = grad_inner(k, i);
  return ev;
}

std::vector<double> InitialPoint(const ExploratoryProblem& pr, const Prepared& pp, const ExploratoryOptions& o) {
  const int n = pp.pieces;
  std::vector<double> x(static_cast<std::size_t>(n + 3 * (n - 1)), 0.0);
  // processCorridorWithGuideTraj: each attractor takes the stamp of the guide point nearest it.
  std::vector<double> stamps(static_cast<std::size_t>(n + 1), 0.0);
  stamps.back() = pr.guide_stamps_s.back();
  for (int w = 0; w + 1 < n; ++w) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < pr.guide_path.size(); ++g) {
      const double d = (pr.guide_path[g] - pp.attract.centers.col(w)).norm();
      if (d < best) {
        best = d;
        stamps[static_cast<std::size_t>(w + 1)] = pr.guide_stamps_s[g];
      }
    }
    for (int k = 0; k < 3; ++k) x[static_cast<std::size_t>(n + 3 * w + k)] = pp.attract.centers(k, w);
  }
  for (int i = 0; i < n; ++i) {
    const double t = std::max(o.min_initial_piece_s, stamps[static_cast<std::size_t>(i + 1)] - stamps[static_cast<std::size_t>(i)]);
    x[static_cast<std::size_t>(i)] = TToTau(o.initial_time_scale * t);
  }
  return x;
}

}  // namespace

SampledPenaltyOptions SupersExploratoryPenalties() {
  SampledPenaltyOptions p;
  p.max_speed_mps = 5.0;
  p.max_accel_mps2 = 5.0;
  p.weight_corridor = 5e6;  // penna_pos
  p.weight_attract = 1e3;   // penna_attract
  p.weight_speed = 5e5;     // penna_vel
  p.weight_accel = 5e5;     // penna_acc
  p.attitude = AttitudeLimits{};
  p.weight_body_rate = 5e5;     // penna_omg
  p.weight_thrust = 1e5;        // penna_thr
  p.thrust_mass_kg = 1.64;      // flatness/mass
  p.smoothing = 0.01;           // smooth_eps
  p.quadrature_per_piece = 15;  // integral_reso
  return p;
}

TrajOptOptions ExploratorySolverSettings() { return SupersLbfgsSettings(256, 5e-6, 3000); }

namespace {
// PointIsInside: every face within 0.01 m.
bool Holds(const HPolytope& p, const Vec3& x) { return p.max_violation(x) <= 0.01; }
// The largest ball in the intersection of two polytopes; false when it has no interior (SUPER's
// findInterior / findInteriorDist fail).
bool InteriorBall(const HPolytope& a, const HPolytope& b, ChebyshevResult* ball) {
  HPolytope both = a;
  for (int h = 0; h < b.num_faces(); ++h) both.add_halfspace(b.A.row(h).transpose(), b.b(h));
  *ball = ChebyshevCenter(both);
  return ball->status != MvieStatus::kEmptyPolytope && ball->status != MvieStatus::kUnbounded &&
         ball->status != MvieStatus::kNumericalFailure && ball->radius_m > 0.0 && ball->center.allFinite();
}
bool Overlap(const HPolytope& a, const HPolytope& b) {
  ChebyshevResult ball;
  return InteriorBall(a, b, &ball);
}
}  // namespace

bool SimplifyCorridor(const Vec3& start, const Vec3& goal, Corridor* corridor) {
  Corridor& c = *corridor;
  const int n = static_cast<int>(c.size());
  if (n <= 2) return true;
  int first = -1, last = -1;
  for (int i = 0; i < n; ++i) {
    if (Holds(c[static_cast<std::size_t>(i)], start)) first = i;  // the last one holding the start
    if (Holds(c[static_cast<std::size_t>(n - 1 - i)], goal)) last = n - 1 - i;  // the first holding the goal
  }
  if (first < 0 || last < 0) return false;
  last = std::max(first, last);
  const Corridor kept(c.begin() + first, c.begin() + last + 1);
  if (kept.size() <= 2) {
    c = kept;
    return true;
  }
  // From the polytope last pushed, skip ahead while it overlaps the next one; push the last that
  // overlapped when the next does not, and stop at the first overlapping one that holds the goal.
  Corridor out = {kept[0]};
  std::size_t anchor = 0, last_overlapping = 1;
  for (std::size_t i = 2; i < kept.size(); ++i) {
    if (Overlap(kept[anchor], kept[i])) {
      last_overlapping = i;
      if (Holds(kept[i], goal)) {
        out.push_back(kept[i]);
        break;
      }
    } else {
      out.push_back(kept[last_overlapping]);
      if (anchor == last_overlapping) return false;  // consecutive polytopes that do not overlap
      anchor = last_overlapping;
      --i;  // the same polytope again, from the new anchor
    }
  }
  c = std::move(out);
  return true;
}

bool ExploratoryAttractors(const Corridor& corridor, Attractors* out) {
  const int n = static_cast<int>(corridor.size());
  if (n < 1) return false;
  out->centers.resize(3, n - 1);
  out->dead_m.resize(n - 1);
  for (int i = 0; i + 1 < n; ++i) {
    ChebyshevResult c;
    if (!InteriorBall(corridor[static_cast<std::size_t>(i)], corridor[static_cast<std::size_t>(i + 1)], &c)) return false;
    out->centers.col(i) = c.center;
    out->dead_m(i) = 0.5 * c.radius_m;
  }
  return true;
}

bool ExploratoryWellPosed(const ExploratoryProblem& pr) {
  if (!StatesAndGuideWellPosed(pr)) return false;
  for (const HPolytope& p : pr.corridor)
    if (p.normalized().num_faces() == 0) return false;
  return true;
}

std::vector<double> ExploratoryInitialPoint(const ExploratoryProblem& pr, const ExploratoryOptions& o) {
  Prepared pp;
  if (!Prepare(pr, &pp)) return {};
  return InitialPoint(pr, pp, o);
}

double ExploratoryCost(const ExploratoryProblem& pr, const ExploratoryOptions& o, const std::vector<double>& x,
                       std::vector<double>* grad) {
  if (grad) grad->assign(x.size(), 0.0);
  Prepared pp;
  if (!Prepare(pr, &pp) || x.size() != static_cast<std::size_t>(pp.pieces + 3 * (pp.pieces - 1)))
    return std::numeric_limits<double>::quiet_NaN();
  Snap minco;
  const Evaluation ev = Evaluate(pp, o, nullptr, x.data(), grad ? grad->data() : nullptr, &minco);
  return ev.ok ? ev.cost : std::numeric_limits<double>::quiet_NaN();
}

ExploratoryResult OptimizeExploratory(const ExploratoryProblem& pr, const ExploratoryOptions& o) {
  ExploratoryResult out;
  Prepared pp;
  if (!Prepare(pr, &pp)) {
    out.message = "degenerate exploratory problem (or two polytopes that do not overlap)";
    return out;
  }
  std::vector<double> x = InitialPoint(pr, pp, o);
  std::vector<InactiveBall> balls = NodeBalls(pp.pieces, o.penalties);
  Snap minco;
  int evaluations = 0;
  const lbfgs::Objective f = CountedObjective(
      [&](const double* xv, double* g) { return Evaluate(pp, o, &balls, xv, g, &minco); }, x.size(), &evaluations);
  const lbfgs::Outcome run = lbfgs::Minimize(o.solver.backend, o.solver, f, &x);
  out.evaluations = evaluations;
  if (run.stop == lbfgs::Stop::kFailed) {
    out.message = "L-BFGS failed (code " + std::to_string(run.code) + ")";
    return out;
  }
  const Evaluation ev = Evaluate(pp, o, nullptr, x.data(), nullptr, &minco);
  if (!ev.ok) {
    out.message = "non-finite cost at the result";
    return out;
  }
  out.cost = ev.cost;
  out.peaks = ev.peaks;
  const std::string refusal = SupersNodeTestFailure(ev.peaks, o.penalties, /*check_face=*/true, /*check_speed=*/false);
  if (!refusal.empty()) {
    out.message = "SUPER's node test: " + refusal;
    return out;
  }
  out.trajectory = minco.trajectory(pr.start.t_s);
  out.ok = true;
  return out;
}

}  // namespace spot::super
