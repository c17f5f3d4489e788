# world/: spot::world, the generated world (arena, start, goal, moving cylinders) and its
# closed-form obstacle motion. Used by sim/, scenarios/, bench/ (loop, traces, renderer) and the
# tests; never by planner/ or baselines/: what a planner can know is exactly its PlanRequest.
spot_add_library(spot_world ALIAS spot::world
  SOURCES src/world_def.cpp
  DEPS spot::core)

spot_add_test(spot_world_tests
  SOURCES tests/world_def_test.cpp
  DEPS spot::world)

include(SpotWorldBoundary)
