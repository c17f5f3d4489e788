// Microbenchmarks of planner/minco: the banded MINCO solve and a corridor optimisation of 8 pieces.
#include <benchmark/benchmark.h>

#include <vector>

#include "spot/core/rng.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/minco/minco.hpp"
#include "spot/minco/traj_opt.hpp"

namespace spot {
namespace {

template <int S>
void BM_MincoSolve(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Rng rng(1);
  Minco<S> m;
  m.set_conditions(Minco<S>::Boundary::Zero(), Minco<S>::Boundary::Zero(), n);
  Eigen::Matrix3Xd q(3, n - 1);
  for (int i = 0; i < q.size(); ++i) q(i) = rng.uniform(-3, 3);
  Eigen::VectorXd t = Eigen::VectorXd::Constant(n, 1.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.set_parameters(q, t));
    benchmark::DoNotOptimize(m.coeffs().data());
  }
}
BENCHMARK_TEMPLATE(BM_MincoSolve, 3)->Arg(8)->Arg(64)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_MincoSolve, 4)->Arg(8)->Unit(benchmark::kMicrosecond);

// New durations every call (what a time-optimising planner such as SUPER does per evaluation):
// 64 random cases (waypoints and boundary states U(-3, 3), durations U(0.5, 2) s) in turn, so
// every call factorises. GCOPTER's setParameters does the same work per call (results/bench/profile.md).
template <int S>
void BM_MincoSolveNewDurations(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Rng rng(2);
  constexpr int kCases = 64;
  std::vector<Eigen::Matrix3Xd> q(kCases, Eigen::Matrix3Xd(3, n - 1));
  std::vector<Eigen::VectorXd> t(kCases, Eigen::VectorXd(n));
  for (int c = 0; c < kCases; ++c) {
    for (int i = 0; i < q[c].size(); ++i) q[c](i) = rng.uniform(-3, 3);
    for (int i = 0; i < n; ++i) t[c](i) = rng.uniform(0.5, 2.0);
  }
  typename Minco<S>::Boundary head, tail;
  for (int i = 0; i < head.size(); ++i) head(i) = rng.uniform(-3, 3);
  for (int i = 0; i < tail.size(); ++i) tail(i) = rng.uniform(-3, 3);
  Minco<S> m;
  m.set_conditions(head, tail, n);
  int c = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.set_parameters(q[c], t[c]));
    benchmark::DoNotOptimize(m.coeffs().data());
    c = c + 1 == kCases ? 0 : c + 1;
  }
}
BENCHMARK_TEMPLATE(BM_MincoSolveNewDurations, 3)->Arg(8)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_MincoSolveNewDurations, 4)->Arg(8)->Unit(benchmark::kMicrosecond);

// spot = SPOT's solver settings (SpotSolverSettings: L-BFGS memory 8, stall stop); full = the
// TrajOptOptions defaults (memory 16, NLopt's ftol_rel only: runs to about 400 evaluations), which
// the baselines use.
void BM_TrajOpt8Pieces(benchmark::State& state, bool spot_settings) {
  // A zig-zag 8-segment path through a random cloud, its CIRI corridor built once (SPOT options).
  Rng rng(5);
  std::vector<Vec3> nodes{Vec3(0, 0, 1.5)};
  for (int k = 0; k < 8; ++k) nodes.push_back(nodes.back() + Vec3(1.0, k % 2 ? 0.6 : -0.6, 0.0));
  std::vector<Vec3> pts;
  while (pts.size() < 2000) {
    const Vec3 p{rng.uniform(-1, 9), rng.uniform(-4, 4), rng.uniform(0, 3)};
    bool clear = true;
    for (size_t k = 0; k + 1 < nodes.size() && clear; ++k) {
      const Vec3 ab = nodes[k + 1] - nodes[k];
      const double s = std::clamp((p - nodes[k]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      clear = (nodes[k] + s * ab - p).norm() > 1.0;
    }
    if (clear) pts.push_back(p);
  }
  CorridorOptions copt;
  const CorridorResult cor = BuildCorridor(nodes, pts, copt);
  if (cor.status != CorridorStatus::kSuccess) {
    state.SkipWithError(cor.message.c_str());
    return;
  }
  std::vector<double> durations;
  for (size_t i = 0; i + 1 < nodes.size(); ++i) durations.push_back((nodes[i + 1] - nodes[i]).norm() / 0.75);
  const std::vector<Vec3> interior(nodes.begin() + 1, nodes.end() - 1);
  State start, goal;
  start.p = nodes.front();
  goal.p = nodes.back();
  const TrajOptOptions opt = spot_settings ? SpotSolverSettings() : TrajOptOptions{};
  int evaluations = 0;
  double cost = 0.0;
  for (auto _ : state) {
    TrajOptResult r = OptimizeInCorridor(start, goal, cor.polytopes, durations, interior, opt);
    evaluations = r.evaluations;
    cost = r.cost;
    benchmark::DoNotOptimize(r.trajectory.coeffs().data());
  }
  state.counters["evaluations"] = evaluations;
  state.counters["cost"] = cost;
}
BENCHMARK_CAPTURE(BM_TrajOpt8Pieces, spot, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajOpt8Pieces, full, false)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spot
