// The state index of SOGM's space-time A* (internal header of spot::sogm; tested in
// tests/st_astar_test.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>

#include "spot/sogm/st_astar.hpp"

namespace spot::sogm {

// The core's state index over the exact state: cell, step and (with velocity_state) velocity.
// Lattice::key packs them into 64 bits, which is injective only while the velocity index fits its
// 10 bits (at most 4 voxels per step: max_speed_mps < 2.5 at 0.2 s and 0.1 m) and the step its 6
// (horizon_steps < 64); beyond that distinct states shared a key, were merged, and the search went
// on with another state's step and velocity. The key now only picks the bucket; states compare
// whole. Where the key is injective (the defaults) the same states are merged as before, so the
// searches are the same.
class ExactStateIndex {
 public:
  ExactStateIndex(bool velocity_state, std::size_t reserve_states) : velocity_state_(velocity_state) {
    map_.reserve(reserve_states);
  }
  template <typename Graph>
  std::pair<int, bool> emplace(const Graph& graph, const StState& s, int id) {
    const Key k{s.cell, s.step, velocity_state_ ? s.vel : std::array<int, 3>{0, 0, 0}, graph.key(s)};
    auto [it, inserted] = map_.emplace(k, id);
    return {it->second, inserted};
  }

 private:
  struct Key {
    std::array<int, 3> cell;
    int step;
    std::array<int, 3> vel;
    std::uint64_t packed;
    bool operator==(const Key& o) const { return cell == o.cell && step == o.step && vel == o.vel; }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const { return std::hash<std::uint64_t>{}(k.packed); }
  };
  bool velocity_state_;
  std::unordered_map<Key, int, Hash> map_;
};

}  // namespace spot::sogm
