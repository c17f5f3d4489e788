// AddSampledPenalties against its earlier form (kept below as the oracle), bit for bit: the
// coefficient gradient skips the outer products of the columns of g that no penalty set, and the
// duration gradient the snap term while the jerk's gradient is +0, which must leave every double
// as the full sums gave it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "spot/core/rng.hpp"
#include "spot/super/sampled_penalties.hpp"

namespace spot::super {
namespace {

// Nodes by the number of set columns of g (0, 1, more), seen by the oracle.
int g_columns_seen[3] = {0, 0, 0};
void CountColumns(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  int set = 0;
  for (const Vec3* v : {&a, &b, &c, &d}) set += !v->isZero(0.0);
  ++g_columns_seen[std::min(set, 2)];
}

// AddSampledPenalties as it was before the skip (commit 7e28ad9), verbatim but for its name and
// the count.
void ReferenceSampledPenalties(const Eigen::MatrixX3d& c, const Eigen::VectorXd& times,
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
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 8, 3> ci = c.block<8, 3>(8 * i, 0);
    const UnitFaces& piece_faces = *faces[static_cast<std::size_t>(i)];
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
        const AttitudeDemand d = DemandAt(acc, jer);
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
        }
      }
      const double node = (j == 0 || j == res) ? 0.5 : 1.0;
      const double alpha = static_cast<double>(j) / res;
      CountColumns(g_pos, g_vel, g_acc, g_jer);
      grad_c->block<8, 3>(8 * i, 0) += (b0 * g_pos.transpose() + b1 * g_vel.transpose() + b2 * g_acc.transpose() +
                                       b3 * g_jer.transpose()) *
                                      (node * step);
      (*grad_t)(i) += (g_pos.dot(vel) + g_vel.dot(acc) + g_acc.dot(jer) + g_jer.dot(sna)) * alpha * node * step +
                      node * pena / res;
      cost += node * step * pena;
    }
  }
  *cost_out += cost;
}

// The same bits, but for NaN: IEEE 754 leaves a NaN result's sign and payload unspecified, and
// x86 returns the first NaN operand of an add, whose order the compiler chooses (Clang's and the
// CI's GCC build give the coefficient gradient's NaNs of trials 10, 60, ... the other sign). A NaN
// must be a NaN in both; any other double the same bits.
bool SameBits(const double* a, const double* b, std::size_t n) {
  for (std::size_t q = 0; q < n; ++q) {
    if (std::isnan(a[q]) || std::isnan(b[q])) {
      if (!(std::isnan(a[q]) && std::isnan(b[q]))) return false;
    } else if (std::memcmp(&a[q], &b[q], sizeof(double)) != 0) {
      return false;
    }
  }
  return true;
}

TEST(SampledPenalties, EqualTheFullOuterProductSumBitForBit) {
  Rng rng(5);
  const int pieces = 3;
  // A box of half-width 2 around the origin as unit faces.
  UnitFaces box;
  for (int k = 0; k < 3; ++k)
    for (const double s : {1.0, -1.0}) {
      Eigen::Vector4d f = Eigen::Vector4d::Zero();
      f[k] = s;
      f[3] = 2.0;
      box.rows.push_back(f);
      box.scale = 3.0;
    }
  const std::vector<const UnitFaces*> faces(pieces, &box);
  Attractors attract;
  attract.centers = Eigen::Matrix3Xd::Zero(3, pieces - 1);
  attract.dead_m = Eigen::VectorXd::Constant(pieces - 1, 0.5);
  for (int trial = 0; trial < 300; ++trial) {
    SampledPenaltyOptions o;
    o.weight_corridor = 1e6;
    o.weight_speed = 1e5;
    o.weight_accel = 1e5;
    o.weight_attract = trial % 3 == 0 ? 10.0 : 0.0;
    if (trial % 2 == 0) {
      o.attitude = AttitudeLimits{};
      o.weight_body_rate = 1e5;
      o.weight_thrust = 1e5;
      o.thrust_mass_kg = 1.64;
    }
    o.quadrature_per_piece = 4 + trial % 9;
    // Coefficients from quiet (every node inside) to violent (speed, acceleration, faces).
    const double scale = std::pow(10.0, rng.uniform(-2.0, 1.0));
    Eigen::MatrixX3d c(8 * pieces, 3);
    for (int r = 0; r < c.rows(); ++r)
      for (int k = 0; k < 3; ++k) c(r, k) = (r % 8 == 0 ? rng.uniform(-2.5, 2.5) : rng.uniform(-1, 1) * scale) / (1 + r % 8);
    // A few with snap coefficients so large that the snap's finiteness bound fails (the snap is
    // then computed whatever the jerk's gradient) or only just holds.
    if (trial % 50 == 7 || trial % 50 == 8)
      for (int r = 0; r < c.rows(); ++r)
        if (r % 8 >= 4) c.row(r) *= trial % 50 == 7 ? 1e299 : 1e150;
    // A few with a non-finite coefficient below the snap's rows: it enters the snap's product times
    // a basis entry of 0, so the snap is NaN while rows 4 to 7 are finite and small.
    if (trial % 50 == 9) c(8 + 3, 0) = std::numeric_limits<double>::infinity();
    if (trial % 50 == 10) c(8 + 3, 1) = -std::numeric_limits<double>::infinity();
    if (trial % 50 == 11) c(8 + 2, 2) = std::numeric_limits<double>::quiet_NaN();
    Eigen::VectorXd times(pieces);
    for (int i = 0; i < pieces; ++i) times(i) = rng.uniform(0.2, 2.0);
    if (trial % 4 == 1) times(1) = times(0);  // equal durations, as in the backup
    // A snap that overflows while the position, its rates and the jerk stay finite (a piece of
    // 1e-160 s; no attitude penalty, so the jerk's gradient stays +0): only the finiteness bound
    // makes the new code compute it, and the full sum's +0 . inf makes the duration gradient NaN.
    const bool overflowing_snap = trial % 50 == 13;
    if (overflowing_snap) {
      c.row(4) << 1e307, 0.0, 0.0;
      times(0) = 1e-160;
    }
    Eigen::MatrixX3d grad_c0 = Eigen::MatrixX3d::Zero(c.rows(), 3);
    if (trial % 5 == 0)  // an earlier gradient in grad_c, as the exploratory optimiser's energy term
      for (int r = 0; r < c.rows(); ++r)
        for (int k = 0; k < 3; ++k) grad_c0(r, k) = rng.uniform(-1, 1);
    const Eigen::VectorXd grad_t0 = Eigen::VectorXd::Zero(pieces);
    std::vector<InactiveBall> balls_new = NodeBalls(pieces, o), balls_ref = balls_new;
    const bool with_balls = trial % 3 != 2;
    // Twice over the same balls: the second pass skips the faces of the nodes deep inside.
    for (int pass = 0; pass < 2; ++pass) {
      double cost_new = 1.5, cost_ref = 1.5;
      Eigen::MatrixX3d gc_new = grad_c0, gc_ref = grad_c0;
      Eigen::VectorXd gt_new = grad_t0, gt_ref = grad_t0;
      PenaltyPeaks pk_new, pk_ref;
      const Attractors* att = o.weight_attract > 0.0 ? &attract : nullptr;
      AddSampledPenalties(c, times, faces, att, o, with_balls ? &balls_new : nullptr, &cost_new, &gc_new, &gt_new,
                          &pk_new);
      ReferenceSampledPenalties(c, times, faces, att, o, with_balls ? &balls_ref : nullptr, &cost_ref, &gc_ref,
                                &gt_ref, &pk_ref);
      ASSERT_TRUE(SameBits(&cost_new, &cost_ref, 1)) << "trial " << trial;
      ASSERT_TRUE(SameBits(gc_new.data(), gc_ref.data(), gc_new.size())) << "trial " << trial;
      ASSERT_TRUE(SameBits(gt_new.data(), gt_ref.data(), gt_new.size())) << "trial " << trial;
      if (overflowing_snap) {
        ASSERT_TRUE(std::isnan(gt_ref(0)) && std::isfinite(gt_ref(1))) << "trial " << trial;
      }
      const double peaks_new[5] = {pk_new.face_m, pk_new.speed2, pk_new.accel2, pk_new.body_rate2, pk_new.thrust2};
      const double peaks_ref[5] = {pk_ref.face_m, pk_ref.speed2, pk_ref.accel2, pk_ref.body_rate2, pk_ref.thrust2};
      ASSERT_TRUE(SameBits(peaks_new, peaks_ref, 5)) << "trial " << trial;
    }
  }
  // Every branch of the skip was taken: nodes with no set column, one, and more.
  EXPECT_GT(g_columns_seen[0], 100);
  EXPECT_GT(g_columns_seen[1], 100);
  EXPECT_GT(g_columns_seen[2], 100);
}

}  // namespace
}  // namespace spot::super
