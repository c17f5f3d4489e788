// SUPER's sampled penalties (see the header).
#include "spot/super/sampled_penalties.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace spot::super {
namespace {
// True when some entry of v is not exactly zero (NaN included): an entry is +-0 exactly when its
// bits other than the sign are 0. Branch-free: the three comparisons with their short-circuit
// branches were 51 instructions per node, 99 M in BM_Replay/super_5 (with the snap skip below,
// the replay's planning went 5 682 -> 5 605 M).
bool IsSet(const Vec3& v) {
  std::uint64_t u[3];
  std::memcpy(u, v.data(), sizeof u);
  return ((u[0] | u[1] | u[2]) & ~(std::uint64_t{1} << 63)) != 0;
}
// A quadrature node of a piece: the powers of its local time s, the bases of the derivatives 0 to
// 3 and the position, velocity, acceleration and jerk there.
struct NodeKinematics {
  NodeKinematics() {}  // no zero fill: every field is written before it is read
  double pw[8];
  Eigen::Matrix<double, 8, 1> b0, b1, b2, b3;
  Vec3 pos, vel, acc, jer;
};

// Entries p and p + 1 of a basis, stored as one 16-byte pair: Eigen's products read the bases in
// pairs, and a pair written as two 8-byte halves cannot be forwarded to that load (it waits for
// both stores to retire). Those loads were the hottest instructions of AddSampledPenalties
// (with DemandAtPair's 8-byte loads: AddSampledPenalties and DemandAt 25 % -> 16 % of the
// replay's perf samples, 1 474 -> 1 366 M Ir in BM_Replay/super_5).
void StorePair(Eigen::Matrix<double, 8, 1>* b, int p, double lo, double hi) {
#if defined(__SSE2__)
  _mm_storeu_pd(b->data() + p, _mm_set_pd(hi, lo));
#else
  (*b)(p) = lo;
  (*b)(p + 1) = hi;
#endif
}

void NodeAt(const Eigen::Matrix<double, 8, 3>& ci, double s, NodeKinematics* nk) {
  double pw[8];
  pw[0] = 1.0;
  for (int p = 1; p < 8; ++p) pw[p] = pw[p - 1] * s;
  // Entry p of the bases: pw[p], p pw[p - 1], p (p - 1) pw[p - 2], p (p - 1) (p - 2) pw[p - 3]
  // (the integer factor times the power), 0 below the derivative's order.
  auto b1 = [&](int p) { return p >= 1 ? p * pw[p - 1] : 0.0; };
  auto b2 = [&](int p) { return p >= 2 ? p * (p - 1) * pw[p - 2] : 0.0; };
  auto b3 = [&](int p) { return p >= 3 ? p * (p - 1) * (p - 2) * pw[p - 3] : 0.0; };
  for (int p = 0; p < 8; p += 2) {
    nk->pw[p] = pw[p];
    nk->pw[p + 1] = pw[p + 1];
    StorePair(&nk->b0, p, pw[p], pw[p + 1]);
    StorePair(&nk->b1, p, b1(p), b1(p + 1));
    StorePair(&nk->b2, p, b2(p), b2(p + 1));
    StorePair(&nk->b3, p, b3(p), b3(p + 1));
  }
  nk->pos.noalias() = ci.transpose() * nk->b0;
  nk->vel.noalias() = ci.transpose() * nk->b1;
  nk->acc.noalias() = ci.transpose() * nk->b2;
  nk->jer.noalias() = ci.transpose() * nk->b3;
}

// DemandAt at every node, two at a time (the last one alone when the count is odd).
void Demands(const std::vector<NodeKinematics>& kin, std::vector<AttitudeDemand>* out) {
  const std::size_t m = kin.size();
  std::size_t k = 0;
  for (; k + 2 <= m; k += 2) DemandAtPair(kin[k].acc, kin[k].jer, kin[k + 1].acc, kin[k + 1].jer, &(*out)[k]);
  if (k < m) (*out)[k] = DemandAt(kin[k].acc, kin[k].jer);
}
}  // namespace

double TauToT(double tau) { return tau > 0.0 ? (0.5 * tau + 1.0) * tau + 1.0 : 1.0 / ((0.5 * tau - 1.0) * tau + 1.0); }
double TToTau(double t) { return t > 1.0 ? std::sqrt(2.0 * t - 1.0) - 1.0 : 1.0 - std::sqrt(2.0 / t - 1.0); }
double DTDTau(double tau) {
  if (tau > 0.0) return tau + 1.0;
  const double den = (0.5 * tau - 1.0) * tau + 1.0;
  return (1.0 - tau) / (den * den);
}

UnitFaces NormalizedFaces(const HPolytope& p) {
  const HPolytope u = p.normalized();
  UnitFaces out;
  out.rows.resize(static_cast<std::size_t>(u.num_faces()));
  for (int h = 0; h < u.num_faces(); ++h) {
    out.rows[h] = Eigen::Vector4d(u.A(h, 0), u.A(h, 1), u.A(h, 2), u.b(h));
    out.scale = std::max(out.scale, 1.0 + std::abs(u.b(h)));
  }
  return out;
}

void AddSampledPenalties(const Eigen::MatrixX3d& c, const Eigen::VectorXd& times,
                         const std::vector<const UnitFaces*>& faces, const Attractors* attract,
                         const SampledPenaltyOptions& o, std::vector<InactiveBall>* balls, double* cost_out,
                         Eigen::MatrixX3d* grad_c, Eigen::VectorXd* grad_t, PenaltyPeaks* peaks) {
  const int n = static_cast<int>(times.size());
  const double vmax2 = o.max_speed_mps * o.max_speed_mps, amax2 = o.max_accel_mps2 * o.max_accel_mps2;
  const double mu = o.smoothing;
  const int res = std::max(1, o.quadrature_per_piece);
  const bool attracting = attract && o.weight_attract > 0.0;
  PenaltyPeaks local;
  PenaltyPeaks& pk = peaks ? *peaks : local;
  double cost = 0.0;
  // Per piece: the nodes' kinematics first, then (with attitude limits) their demands two nodes at
  // a time, then the penalties node by node in the order they always ran. The demands' division
  // chains (9 divisions and a square root per node, 7.9 % of the replay's time in DemandAt) were
  // one after another; as pairs of lanes they overlap. The same operations on the same values
  // (a NaN demand may differ in sign or payload, see DemandAtPair: it fails every comparison below,
  // the peaks' max and the penalties' > 0 tests, or makes the cost NaN, which the objective turns
  // into +inf with a zero gradient).
  std::vector<NodeKinematics> kin(static_cast<std::size_t>(res + 1));
  std::vector<AttitudeDemand> demands(o.attitude ? static_cast<std::size_t>(res + 1) : 0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 8, 3> ci = c.block<8, 3>(8 * i, 0);
    // The snap's coefficients' bound (rows 4 to 7), infinite when any coefficient is not finite:
    // rows 0 to 3 enter the snap's product too, times a basis entry of 0, so one of them at +-inf
    // or NaN makes the snap NaN whatever rows 4 to 7 hold (see below).
    const double snap_coeff = ci.allFinite() ? ci.bottomRows<4>().cwiseAbs().maxCoeff()
                                             : std::numeric_limits<double>::infinity();
    const UnitFaces& piece_faces = *faces[static_cast<std::size_t>(i)];
    const double step = times(i) / res;
    for (int j = 0; j <= res; ++j) NodeAt(ci, j * step, &kin[static_cast<std::size_t>(j)]);
    if (o.attitude) Demands(kin, &demands);
    for (int j = 0; j <= res; ++j) {
      const NodeKinematics& nk = kin[static_cast<std::size_t>(j)];
      const double* pw = nk.pw;
      const Eigen::Matrix<double, 8, 1>&b0 = nk.b0, &b1 = nk.b1, &b2 = nk.b2, &b3 = nk.b3;
      const Vec3 &pos = nk.pos, &vel = nk.vel, &acc = nk.acc, &jer = nk.jer;
      // The snap enters only the duration gradient's g_jer . snap term (computed there, below).
      auto snap = [&]() -> Vec3 {
        Eigen::Matrix<double, 8, 1> b4;
        for (int p = 0; p < 8; ++p) b4(p) = p >= 4 ? p * (p - 1) * (p - 2) * (p - 3) * pw[p - 4] : 0.0;
        return ci.transpose() * b4;
      };
      bool jerk_gradient = false;  // g_jer is still the +0 vector it starts as
      Vec3 g_pos = Vec3::Zero(), g_vel = Vec3::Zero(), g_acc = Vec3::Zero();
      double pena = 0.0, df = 0.0;
      // Most faces are inactive: the penalty and its gradient vanish at viol <= 0. A node whose
      // faces are surely all inactive skips them (its face violation is then not in the peaks).
      InactiveBall* ball = balls ? &(*balls)[static_cast<std::size_t>(i * (res + 1) + j)] : nullptr;
      if (!ball || !FacesSurelyInactive(*ball, piece_faces.scale, pos)) {
        double slack = std::numeric_limits<double>::infinity();
        bool active = false;
        for (const Eigen::Vector4d& face : piece_faces.rows) {
          const double viol = face[0] * pos[0] + face[1] * pos[1] + face[2] * pos[2] - face[3];
          pk.face_m = std::max(pk.face_m, viol);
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
      // SUPER's attractors: the start node of every piece but the first is waypoint i - 1, the end
      // node of every piece but the last is waypoint i (so each waypoint is drawn twice).
      if (attracting && ((j == 0 && i != 0) || (j == res && i != n - 1))) {
        const int w = j == res ? i : i - 1;
        const Vec3 d = pos - attract->centers.col(w);
        const double dead = attract->dead_m(w);
        const double f = SmoothedL1(d.squaredNorm() - dead * dead, mu, &df);
        pena += o.weight_attract * f;
        g_pos += o.weight_attract * df * 2.0 * d;
      }
      {
        const double v2 = vel.squaredNorm() - vmax2;
        pk.speed2 = std::max(pk.speed2, v2);
        const double f = SmoothedL1(v2, mu, &df);
        pena += o.weight_speed * f;
        g_vel += o.weight_speed * df * 2.0 * vel;
      }
      {
        const double a2 = acc.squaredNorm() - amax2;
        pk.accel2 = std::max(pk.accel2, a2);
        const double f = SmoothedL1(a2, mu, &df);
        pena += o.weight_accel * f;
        g_acc += o.weight_accel * df * 2.0 * acc;
      }
      Vec3 g_jer = Vec3::Zero();
      if (o.attitude) {
        const AttitudeLimits& lim = *o.attitude;
        const AttitudeDemand& d = demands[static_cast<std::size_t>(j)];
        const double w2max = lim.max_body_rate_radps * lim.max_body_rate_radps;
        const double m = o.thrust_mass_kg;
        const double mean = m * (0.5 * (lim.max_thrust_mps2 + lim.min_thrust_mps2));
        const double radius = m * (0.5 * (lim.max_thrust_mps2 - lim.min_thrust_mps2));
        const double force = m * d.thrust_mps2;
        const double w2 = d.body_rate_radps.squaredNorm() - w2max;
        const double t2 = (force - mean) * (force - mean) - radius * radius;
        pk.body_rate2 = std::max(pk.body_rate2, w2);
        pk.thrust2 = std::max(pk.thrust2, t2);
        double df_w = 0.0, df_t = 0.0;
        const double f_w = SmoothedL1(w2, mu, &df_w);
        const double f_t = SmoothedL1(t2, mu, &df_t);
        if (df_w > 0.0 || df_t > 0.0 || f_w > 0.0 || f_t > 0.0) {
          pena += o.weight_body_rate * f_w + o.weight_thrust * f_t;
          // d/d(thrust in m/s^2) of the force's penalty: the chain rule through f = m * thrust.
          DemandBackward(acc, jer, o.weight_body_rate * df_w * 2.0 * d.body_rate_radps,
                         o.weight_thrust * df_t * 2.0 * (force - mean) * m, &g_acc, &g_jer);
          jerk_gradient = true;
        }
      }
      const double node = (j == 0 || j == res) ? 0.5 : 1.0;
      const double alpha = static_cast<double>(j) / res;
      // The coefficient gradient sums four outer products; a column of g that no penalty set is
      // exact +0, and with a finite basis (|s^7| < 1e300 bounds every entry) its product is exact
      // zeros. Adding those changes an entry x of grad_c only when x is -0, which no entry is (it
      // starts at +0 and is only added to, and a sum is -0 only when both terms are). So a node
      // with no set column adds nothing, and one with a single set column adds that column's
      // product alone: the same bits for a quarter of the work or none (AddSampledPenalties
      // 926 M -> 820 M instructions in BM_Replay/super_5's backup runs).
      const bool finite_basis = std::abs(pw[7]) < 1e300;
      const int set = (IsSet(g_pos) ? 1 : 0) | (IsSet(g_vel) ? 2 : 0) | (IsSet(g_acc) ? 4 : 0) | (IsSet(g_jer) ? 8 : 0);
      if (!finite_basis || (set != 0 && set != 1 && set != 2 && set != 4 && set != 8)) {
        grad_c->block<8, 3>(8 * i, 0) += (b0 * g_pos.transpose() + b1 * g_vel.transpose() +
                                         b2 * g_acc.transpose() + b3 * g_jer.transpose()) *
                                        (node * step);
      } else if (set != 0) {
        // Entry (p, k): (b_m(p) g_m(k)) (node step), the full sum's product and scaling (written
        // out: Eigen may fold a scalar into a product's factor, which would round differently).
        const int m = set == 1 ? 0 : set == 2 ? 1 : set == 4 ? 2 : 3;
        const Eigen::Matrix<double, 8, 1>& bm = m == 0 ? b0 : m == 1 ? b1 : m == 2 ? b2 : b3;
        const Vec3& gm = m == 0 ? g_pos : m == 1 ? g_vel : m == 2 ? g_acc : g_jer;
        const double w = node * step;
        for (int k = 0; k < 3; ++k)
          for (int p = 0; p < 8; ++p) (*grad_c)(8 * i + p, k) += (bm(p) * gm(k)) * w;
      }
      // With g_jer = +0 and a finite snap the last term is +-0, and (x + +-0) * alpha node step +
      // node pena / res has the bits of the sum without it: x + +-0 is x but for x = -0 with +0
      // (+0 then), and either zero times the non-negative alpha node step is a zero the +0-or-
      // positive node pena / res absorbs (pena starts at +0 and adds terms: never -0). A finite
      // snap: |snap| <= snap_coeff (24 + 120 |s| + 360 s^2 + 840 |s|^3) <= 1344 snap_coeff
      // max(1, |s|^3) < 1e300 with all eight rows finite. So the snap is computed only when the
      // jerk's gradient was set or that bound fails (AddSampledPenalties' own instructions
      // 1 414 -> 1 330 M in BM_Replay/super_5, with the branch-free IsSet).
      const double g_dot = g_pos.dot(vel) + g_vel.dot(acc) + g_acc.dot(jer);
      const bool snap_term = jerk_gradient || !(snap_coeff * 1344.0 * std::max(1.0, std::abs(pw[3])) < 1e300);
      (*grad_t)(i) += (snap_term ? g_dot + g_jer.dot(snap()) : g_dot) * alpha * node * step + node * pena / res;
      cost += node * step * pena;
    }
  }
  *cost_out += cost;
}

TrajOptOptions SupersLbfgsSettings(int memory, double relative_tolerance, int max_evaluations) {
  TrajOptOptions s;
  s.backend = LbfgsBackend::kLbfgspp;
  s.lbfgs_bracketing = true;
  s.lbfgs_memory = memory;
  s.lbfgs_past = 3;
  s.relative_tolerance = relative_tolerance;
  s.max_evaluations = max_evaluations;
  return s;
}

std::string SupersNodeTestFailure(const PenaltyPeaks& pk, const SampledPenaltyOptions& o, bool check_face,
                                  bool check_speed, double margin) {
  if (check_face && o.weight_corridor > 0.0 && pk.face_m > 0.2) return "corridor violation " + std::to_string(pk.face_m) + " m";
  if (check_speed && o.weight_speed > 0.0 && pk.speed2 > o.max_speed_mps * margin)
    return "speed " + std::to_string(std::sqrt(std::max(0.0, pk.speed2 + o.max_speed_mps * o.max_speed_mps))) + " m/s";
  if (o.weight_accel > 0.0 && pk.accel2 > o.max_accel_mps2 * margin)
    return "acceleration " + std::to_string(std::sqrt(std::max(0.0, pk.accel2 + o.max_accel_mps2 * o.max_accel_mps2))) +
           " m/s^2";
  if (o.attitude && o.weight_body_rate > 0.0 && pk.body_rate2 > o.attitude->max_body_rate_radps * margin)
    return "body rate above " + std::to_string(o.attitude->max_body_rate_radps) + " rad/s";
  if (o.attitude && o.weight_thrust > 0.0 && pk.thrust2 > o.max_accel_mps2 * margin) return "thrust out of its interval";
  return "";
}

}  // namespace spot::super
