// A seeded demonstration scene in the paper's arena (16 x 16 m, cylinders of diameter 0.4-1.0 m,
// height 5 m), with a vehicle, flown path, trajectory, corridor, cloud and path: shared by the
// renderer's tests, its microbenchmark and anyone wanting a picture without a trace.
#pragma once

#include <cstdint>

#include "spot/render/scene.hpp"

namespace spot::render {

// `obstacles` non-overlapping cylinders placed with spot::Rng(seed); the vehicle at (5, 0.5, 1.5)
// flying +x; a 3-piece trajectory ahead of it inside a 2-box corridor; a cloud on the sensed
// cylinders (dynamic for the odd-indexed ones).
Scene MakeDemoScene(int obstacles, std::uint64_t seed);

}  // namespace spot::render
