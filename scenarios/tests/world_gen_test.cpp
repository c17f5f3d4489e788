// World generation obeys the spawn rules for many seeds and is a pure function of the seed.
#include <gtest/gtest.h>

#include <cmath>

#include "spot/core/rng.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"

namespace spot::scenario {
namespace {

ScenarioSpec Paper() {
  const LoadResult r = LoadScenarioFile(std::string(SPOT_SCENARIO_DIR) + "/paper.yaml");
  EXPECT_TRUE(r.ok());
  return r.spec;
}

void ExpectSpawnRules(const ScenarioSpec& spec, const WorldDef& w, int n, std::uint64_t seed) {
  ASSERT_EQ(static_cast<int>(w.cylinders.size()), n) << "seed " << seed;
  const ObstacleSpec& o = spec.obstacles;
  for (std::size_t i = 0; i < w.cylinders.size(); ++i) {
    const CylinderDef& c = w.cylinders[i];
    EXPECT_GE(c.center_xy.x(), spec.arena.lo.x());
    EXPECT_LE(c.center_xy.x(), spec.arena.hi.x());
    EXPECT_GE(c.center_xy.y(), spec.arena.lo.y());
    EXPECT_LE(c.center_xy.y(), spec.arena.hi.y());
    EXPECT_GE(2 * c.radius_m, o.diameter_m.lo);
    EXPECT_LE(2 * c.radius_m, o.diameter_m.hi);
    EXPECT_EQ(c.height_m, o.height_m);
    EXPECT_GE((c.center_xy - spec.start.head<2>()).norm() - c.radius_m, o.clear_of_start_goal_m);
    EXPECT_GE((c.center_xy - spec.goal.head<2>()).norm() - c.radius_m, o.clear_of_start_goal_m);
    const double speed = c.velocity_xy.norm();
    switch (o.velocity_model) {
      case VelocityModel::kSpeedHeading:
        EXPECT_GE(speed, o.speed_mps.lo - 1e-12);
        EXPECT_LE(speed, o.speed_mps.hi + 1e-12);
        break;
      case VelocityModel::kPerAxis:
        for (int a = 0; a < 2; ++a) {
          EXPECT_GE(c.velocity_xy[a], o.axis_velocity_mps.lo);
          EXPECT_LE(c.velocity_xy[a], o.axis_velocity_mps.hi);
        }
        break;
      case VelocityModel::kStatic:
        EXPECT_EQ(speed, 0.0);
        break;
    }
    for (std::size_t j = 0; j < i; ++j) {
      const CylinderDef& d = w.cylinders[j];
      EXPECT_GE((c.center_xy - d.center_xy).norm(), c.radius_m + d.radius_m + o.min_gap_m)
          << "seed " << seed << " cylinders " << i << ", " << j;
    }
  }
}

TEST(WorldGen, ThousandSeedsObeyTheSpawnRules) {
  ScenarioSpec spec = Paper();
  for (std::uint64_t s = 0; s < 1000; ++s) {
    const std::uint64_t seed = TrialSeed(1, spec.name, 30, static_cast<int>(s));
    ExpectSpawnRules(spec, GenerateWorld(spec, 30, seed), 30, seed);
  }
}

TEST(WorldGen, PerAxisStaticAndGapRulesHold) {
  ScenarioSpec spec = Paper();
  spec.obstacles.min_gap_m = 0.5;
  for (VelocityModel m : {VelocityModel::kPerAxis, VelocityModel::kStatic}) {
    spec.obstacles.velocity_model = m;
    for (std::uint64_t s = 0; s < 200; ++s) ExpectSpawnRules(spec, GenerateWorld(spec, 20, s), 20, s);
  }
}

TEST(WorldGen, SameSeedSameWorldAndDifferentSeedDifferentWorld) {
  const ScenarioSpec spec = Paper();
  const WorldDef a = GenerateWorld(spec, 20, 42), b = GenerateWorld(spec, 20, 42);
  const WorldDef c = GenerateWorld(spec, 20, 43);
  ASSERT_EQ(a.cylinders.size(), b.cylinders.size());
  for (std::size_t i = 0; i < a.cylinders.size(); ++i) {
    EXPECT_EQ(a.cylinders[i].center_xy, b.cylinders[i].center_xy);
    EXPECT_EQ(a.cylinders[i].velocity_xy, b.cylinders[i].velocity_xy);
    EXPECT_EQ(a.cylinders[i].radius_m, b.cylinders[i].radius_m);
  }
  EXPECT_NE(a.cylinders[0].center_xy, c.cylinders[0].center_xy);
}

TEST(WorldGen, RecordedHashOfAWorldIsStable) {
  // Determinism across builds and platforms: a hash of the first world's bits.
  const ScenarioSpec spec = Paper();
  const WorldDef w = GenerateWorld(spec, 10, TrialSeed(1, "paper", 10, 0));
  std::uint64_t h = 0;
  for (const CylinderDef& c : w.cylinders) {
    for (double v : {c.center_xy.x(), c.center_xy.y(), c.radius_m, c.velocity_xy.x(), c.velocity_xy.y()}) {
      h = SplitMix64(h ^ static_cast<std::uint64_t>(std::llround(v * 1e9)));
    }
  }
  EXPECT_EQ(h, 18047519606749314066ULL) << h;  // recorded; a change here changes every campaign
}

TEST(WorldGen, TrialSeedIgnoresMethodAndDependsOnEveryKey) {
  const std::uint64_t s = TrialSeed(1, "paper", 10, 0);
  EXPECT_EQ(s, DeriveSeed(1, {HashString("paper"), 10, 0}));
  EXPECT_NE(s, TrialSeed(2, "paper", 10, 0));
  EXPECT_NE(s, TrialSeed(1, "smoke", 10, 0));
  EXPECT_NE(s, TrialSeed(1, "paper", 20, 0));
  EXPECT_NE(s, TrialSeed(1, "paper", 10, 1));
}

TEST(WorldGen, ImpossibleCrowdIsAnErrorWithAMessage) {
  ScenarioSpec spec = Paper();
  spec.arena = Aabb{Vec3(0, -2, 0), Vec3(16, 2, 6)};
  spec.obstacles.max_spawn_attempts = 100;
  WorldDef w;
  std::string error;
  EXPECT_FALSE(TryGenerateWorld(spec, 500, 3, &w, &error));
  EXPECT_NE(error.find("cannot place cylinder"), std::string::npos);
  EXPECT_THROW(GenerateWorld(spec, 500, 3), std::runtime_error);
}

}  // namespace
}  // namespace spot::scenario
