// Seeded, portable random numbers: the same seed gives the same stream on every platform
// (std:: distributions are implementation-defined, so none are used).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string_view>

namespace spot {

// SplitMix64 finaliser: a bijective 64-bit mix.
std::uint64_t SplitMix64(std::uint64_t x);
// FNV-1a hash of a string.
std::uint64_t HashString(std::string_view s);
// A child seed from a parent seed and a list of keys (order matters). Used for trial seeds:
// DeriveSeed(campaign_seed, {HashString(scenario), obstacles, trial}).
std::uint64_t DeriveSeed(std::uint64_t parent, std::initializer_list<std::uint64_t> keys);

// xoshiro256** generator with explicit seeding. Never global: pass it by reference.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0);
  // Next raw 64-bit value.
  std::uint64_t next_u64();
  // Uniform in [0, 1).
  double uniform();
  // Uniform in [lo, hi).
  double uniform(double lo, double hi);
  // Uniform integer in [0, n) (n > 0).
  std::uint64_t uniform_int(std::uint64_t n);
  // Standard normal (Box-Muller, no cached state beyond this object).
  double normal();
  // Normal with mean and standard deviation.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  // A generator for an independent sub-stream (e.g. the sensor's noise) derived from this one.
  Rng split(std::uint64_t key);

 private:
  std::uint64_t s_[4];
};

}  // namespace spot
