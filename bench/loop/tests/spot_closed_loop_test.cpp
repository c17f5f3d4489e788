// SPOT in the closed loop (bench::RunTrial: simulated quadrotor, PID, lidar, tracker) on the paper
// scenario with 10 obstacles and a fixed seed: the trial succeeds and is reproducible bit for bit.
// (A planner test that needs the loop harness; it never touches the simulator's headers.)
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "spot/bench/trial.hpp"
#include "spot/core/rng.hpp"
#include "spot/scenario/scenario.hpp"
#include "spot/scenario/world_gen.hpp"

namespace spot {
namespace {

bench::TrialConfig PaperTrial(const scenario::ScenarioSpec* spec, const std::string& method,
                              int obstacles, int trial) {
  bench::TrialConfig c;
  c.scenario = spec;
  c.method.name = method;
  c.obstacles = obstacles;
  c.trial = trial;
  c.seed = DeriveSeed(1, {HashString(spec->name), static_cast<std::uint64_t>(obstacles),
                          static_cast<std::uint64_t>(trial)});
  c.world = scenario::GenerateWorld(*spec, obstacles, c.seed);
  return c;
}

// FNV-1a over the deterministic columns of a trial record.
std::uint64_t RecordHash(const bench::TrialRecord& r) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix_bytes = [&h](const void* p, std::size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  const int ints[] = {static_cast<int>(r.outcome), static_cast<int>(r.collision_with), r.replans,
                      r.backups, r.plan_calls};
  const double doubles[] = {r.path_length_m, r.flight_time_s, r.min_clearance_m};
  mix_bytes(ints, sizeof ints);
  mix_bytes(doubles, sizeof doubles);
  mix_bytes(r.message.data(), r.message.size());
  return h;
}

TEST(SpotClosedLoop, TenObstaclePaperTrialSucceedsAndIsReproducible) {
  const scenario::ScenarioSpec spec;  // the paper scenario's defaults
  const bench::TrialConfig cfg = PaperTrial(&spec, "spot", 10, 0);
  const bench::TrialRecord a = bench::RunTrial(cfg);
  ASSERT_EQ(a.outcome, bench::Outcome::kSuccess) << a.message;
  EXPECT_GT(a.min_clearance_m, 0.0);
  EXPECT_GT(a.path_length_m, 14.0);
  EXPECT_GT(a.plan_calls, 10);
  const bench::TrialRecord b = bench::RunTrial(cfg);
  EXPECT_EQ(RecordHash(a), RecordHash(b));
  EXPECT_EQ(a.plan_calls, b.plan_calls);
  EXPECT_EQ(a.flight_time_s, b.flight_time_s);
}

}  // namespace
}  // namespace spot
