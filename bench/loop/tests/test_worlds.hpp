// Worlds shared by the loop's tests.
#pragma once

#include "spot/world/world_def.hpp"

namespace spot::loop::test {

// The paper scenario's arena, start and goal, with no obstacles.
inline WorldDef EmptyPaperWorld() {
  WorldDef w;
  w.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  w.start = Vec3(0, 0, 1.5);
  w.goal = Vec3(16, 0, 1.5);
  return w;
}

}  // namespace spot::loop::test
