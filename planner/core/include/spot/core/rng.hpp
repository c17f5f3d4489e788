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
  // Next raw 64-bit value. This and the two uniforms are inline, with the same arithmetic: out of
  // line, BM_Replay/spot's Initial call spent 6.09 M instructions in StRrtStar's sampling, 3.90 M
  // inline (callgrind; the whole call 80.7 -> 78.5 M).
  std::uint64_t next_u64() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n) (n > 0).
  std::uint64_t uniform_int(std::uint64_t n);
  // Standard normal (Box-Muller, no cached state beyond this object).
  double normal();
  // Normal with mean and standard deviation.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  // A generator for an independent sub-stream (e.g. the sensor's noise) derived from this one.
  Rng split(std::uint64_t key);

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace spot
