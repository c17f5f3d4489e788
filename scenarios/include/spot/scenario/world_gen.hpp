// Seeded world generation for a scenario cell, and the one definition of a trial's seed.
// Spawn rules (docs/scenario.md): diameters ~ U(diameter_m); centres uniform in the arena's x-y
// box; each cylinder's surface at least clear_of_start_goal_m horizontally from start and goal;
// no two cylinders closer than min_gap_m surface to surface (0: just not overlapping);
// velocities per the velocity model. Rejection sampling, max_spawn_attempts per cylinder.
#pragma once

#include <cstdint>
#include <string>

#include "spot/scenario/scenario.hpp"
#include "spot/world/world_def.hpp"

namespace spot::scenario {

// Trial seed = DeriveSeed(campaign_seed, {HashString(scenario_name), obstacles, trial}).
// It never depends on the method, the number of jobs or the shard: every method meets the same
// worlds.
std::uint64_t TrialSeed(std::uint64_t campaign_seed, const std::string& scenario_name,
                        int obstacles, int trial);

// Generate the world of one trial. Returns false (and a message in *error) when a cylinder cannot
// be placed within max_spawn_attempts; *out is then unspecified. Deterministic in (spec, seed).
bool TryGenerateWorld(const ScenarioSpec& spec, int obstacles, std::uint64_t seed, WorldDef* out,
                      std::string* error);

// As TryGenerateWorld; throws std::runtime_error with the message on failure (callers that run
// trials should use TryGenerateWorld or validate the campaign first).
WorldDef GenerateWorld(const ScenarioSpec& spec, int obstacles, std::uint64_t seed);

}  // namespace spot::scenario
