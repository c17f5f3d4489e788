// SUPER's attitude limits. Its optimisers penalise the body rate and the thrust interval and then
// reject a result above them (exp_traj_optimizer_s4.cpp and backup_traj_optimizer_s4.cpp in SUPER's
// code; docs/baselines.md "SUPER" gives the lines). SUPER's exploratory optimiser (the default) and
// its backup penalise them as SUPER's do; with free_durations false our corridor optimiser
// (planner/minco) has no such penalty, so the planner applies the rejection test to its results and
// re-times a rejected exploratory trajectory, as it does for one above the caps.
#include "spot/super/attitude_limits.hpp"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace spot::super {

namespace {
constexpr double kGravity_mps2 = 9.81;  // SUPER's flatness `grav`
}  // namespace

AttitudeDemand DemandAt(const Vec3& accel_mps2, const Vec3& jerk_mps3) {
  AttitudeDemand out;
  const Vec3 f = accel_mps2 + Vec3(0.0, 0.0, kGravity_mps2);
  out.thrust_mps2 = f.norm();
  if (!(out.thrust_mps2 > 1e-9)) return out;
  const Vec3 z = f / out.thrust_mps2;
  const Vec3 dz = (jerk_mps3 - z * z.dot(jerk_mps3)) / out.thrust_mps2;
  // 1 + z_z > 0 unless the thrust points straight down, which no trajectory within the caps asks.
  const double den = std::max(1.0 + z.z(), 1e-9);
  out.body_rate_radps = Vec3(-dz.y() + z.y() * dz.z() / den, dz.x() - z.x() * dz.z() / den,
                             (z.y() * dz.x() - z.x() * dz.y()) / den);
  return out;
}

#if defined(__SSE2__)
namespace {
// Lane k holds the value of instant k.
struct Pair {
  __m128d v;
};
inline Pair Lanes(double a, double b) { return {_mm_set_pd(b, a)}; }
// Two entries from memory, one 8-byte load each: a 16-byte load of a Vec3 written by 8-byte stores
// waits for them to retire (no store forwarding), which was a tenth of DemandAtPair's time.
inline Pair Load(const double* a, const double* b) { return {_mm_loadh_pd(_mm_load_sd(a), b)}; }
inline Pair operator+(Pair a, Pair b) { return {_mm_add_pd(a.v, b.v)}; }
inline Pair operator-(Pair a, Pair b) { return {_mm_sub_pd(a.v, b.v)}; }
inline Pair operator*(Pair a, Pair b) { return {_mm_mul_pd(a.v, b.v)}; }
inline Pair operator/(Pair a, Pair b) { return {_mm_div_pd(a.v, b.v)}; }
}  // namespace

void DemandAtPair(const Vec3& a0, const Vec3& j0, const Vec3& a1, const Vec3& j1, AttitudeDemand out[2]) {
  // DemandAt's operations as its compiled code runs them (GCC 12 -O3: the operand order of the
  // commutative ones and -dz_y + q as q - dz_y). Non-NaN results have its bits; a NaN's sign and
  // payload may differ (the compiler picks the first operand of a commutative operation, here as
  // there), which reaches no result (see AddSampledPenalties).
  const Pair fx = Load(&a0.x(), &a1.x()) + Lanes(0.0, 0.0), fy = Load(&a0.y(), &a1.y()) + Lanes(0.0, 0.0),
             fz = Lanes(kGravity_mps2, kGravity_mps2) + Load(&a0.z(), &a1.z());
  const Pair thrust = {_mm_sqrt_pd((fz * fz + (fx * fx + fy * fy)).v)};
  const Pair zx = fx / thrust, zy = fy / thrust, zz = fz / thrust;
  const Pair jx = Load(&j0.x(), &j1.x()), jy = Load(&j0.y(), &j1.y()), jz = Load(&j0.z(), &j1.z());
  const Pair zj = (jx * zx + jy * zy) + jz * zz;
  const Pair dzx = (jx - zj * zx) / thrust, dzy = (jy - zj * zy) / thrust, dzz = (jz - zj * zz) / thrust;
  // std::max(1 + z_z, 1e-9) is (1 + z_z < 1e-9 ? 1e-9 : 1 + z_z): maxpd(1e-9, x) returns x unless
  // 1e-9 > x, NaN included.
  const Pair den = {_mm_max_pd(_mm_set1_pd(1e-9), (zz + Lanes(1.0, 1.0)).v)};
  const Pair wx = dzz * zy / den - dzy, wy = dzx - dzz * zx / den, wz = (dzx * zy - dzy * zx) / den;
  // DemandAt returns a zero rate unless thrust > 1e-9 (NaN: not).
  const __m128d keep = _mm_cmpgt_pd(thrust.v, _mm_set1_pd(1e-9));
  double t[2], x[2], y[2], z[2];
  _mm_storeu_pd(t, thrust.v);
  _mm_storeu_pd(x, _mm_and_pd(keep, wx.v));
  _mm_storeu_pd(y, _mm_and_pd(keep, wy.v));
  _mm_storeu_pd(z, _mm_and_pd(keep, wz.v));
  for (int k = 0; k < 2; ++k) {
    out[k].thrust_mps2 = t[k];
    out[k].body_rate_radps = Vec3(x[k], y[k], z[k]);
  }
}
#else
void DemandAtPair(const Vec3& a0, const Vec3& j0, const Vec3& a1, const Vec3& j1, AttitudeDemand out[2]) {
  out[0] = DemandAt(a0, j0);
  out[1] = DemandAt(a1, j1);
}
#endif

void DemandBackward(const Vec3& accel_mps2, const Vec3& jerk_mps3, const Vec3& grad_body_rate, double grad_thrust,
                    Vec3* grad_accel, Vec3* grad_jerk) {
  const Vec3 f = accel_mps2 + Vec3(0.0, 0.0, kGravity_mps2);
  const double thrust = f.norm();
  if (!(thrust > 1e-9)) return;
  const Vec3 z = f / thrust;
  const Vec3& j = jerk_mps3;
  const double zj = z.dot(j);
  const Vec3 dz = (j - z * zj) / thrust;
  // DemandAt clamps 1 + z_z at 1e-9 (thrust pointing down): the clamped branch has no z_z term.
  const bool clamped = !(1.0 + z.z() > 1e-9);
  const double den = clamped ? 1e-9 : 1.0 + z.z();
  const Vec3& g = grad_body_rate;
  const double w2 = (z.y() * dz.x() - z.x() * dz.y()) / den;
  // w as a function of (z, dz, den).
  Vec3 g_dz(g.y() + g.z() * z.y() / den, -g.x() - g.z() * z.x() / den, (g.x() * z.y() - g.y() * z.x()) / den);
  Vec3 g_z(-g.y() * dz.z() / den - g.z() * dz.y() / den, g.x() * dz.z() / den + g.z() * dz.x() / den, 0.0);
  if (!clamped) {
    const double g_den = (-g.x() * z.y() * dz.z() + g.y() * z.x() * dz.z()) / (den * den) - g.z() * w2 / den;
    g_z.z() += g_den;
  }
  // dz = (j - z (z.j)) / thrust.
  *grad_jerk += (g_dz - z * z.dot(g_dz)) / thrust;
  g_z += (-zj * g_dz - j * z.dot(g_dz)) / thrust;
  const double g_thrust = grad_thrust - g_dz.dot(dz) / thrust;
  // z = f / |f|, thrust = |f|, f = a + g e_z.
  *grad_accel += (g_z - z * z.dot(g_z)) / thrust + g_thrust * z;
}

AttitudePeaks SampleAttitude(const PiecewisePolynomial& traj, const AttitudeLimits& limits, int samples_per_piece) {
  AttitudePeaks peaks;
  if (traj.empty()) return peaks;
  const int n = std::max(1, samples_per_piece);
  const double w2 = limits.max_body_rate_radps * limits.max_body_rate_radps;
  const double mean = 0.5 * (limits.max_thrust_mps2 + limits.min_thrust_mps2);
  const double radius = 0.5 * (limits.max_thrust_mps2 - limits.min_thrust_mps2);
  const std::vector<double>& breaks = traj.breaks();
  for (int i = 0; i + 1 < static_cast<int>(breaks.size()); ++i) {
    const double t0 = breaks[i], t1 = breaks[i + 1];
    for (int k = 0; k <= n; ++k) {
      // The piece's own end: evaluate just inside it so the sample belongs to piece i.
      const double t = k == n ? t1 - 1e-9 * std::max(1.0, t1 - t0) : t0 + (t1 - t0) * k / n;
      const AttitudeDemand d = DemandAt(traj.acceleration(t), traj.jerk(t));
      const double rate2 = d.body_rate_radps.squaredNorm();
      peaks.body_rate_violation = std::max(peaks.body_rate_violation, rate2 - w2);
      peaks.thrust_violation =
          std::max(peaks.thrust_violation, (d.thrust_mps2 - mean) * (d.thrust_mps2 - mean) - radius * radius);
      peaks.max_body_rate_radps = std::max(peaks.max_body_rate_radps, std::sqrt(rate2));
    }
  }
  return peaks;
}

bool WithinAttitudeLimits(const AttitudePeaks& peaks, const AttitudeLimits& limits) {
  return peaks.body_rate_violation <= limits.margin * limits.max_body_rate_radps &&
         peaks.thrust_violation <= limits.margin * limits.max_accel_mps2;
}

}  // namespace spot::super
