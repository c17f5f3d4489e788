# scenarios/: scenario and campaign files (*.yaml), their schema validation with FILE:LINE:COL
# errors, and seeded world generation. The only module that uses yaml-cpp.
find_package(yaml-cpp REQUIRED)

# spot::diagnostic: the one Diagnostic type and its formatter (no dependency; also used by bench/trace).
spot_add_library(spot_diagnostic ALIAS spot::diagnostic SOURCES src/diagnostic.cpp)

spot_add_library(spot_scenario ALIAS spot::scenario
  SOURCES
    src/fields.cpp
    src/scenario_io.cpp
    src/world_gen.cpp
  DEPS spot::core spot::world spot::diagnostic
  PRIVATE_DEPS yaml-cpp)

spot_add_test(spot_scenario_tests
  SOURCES tests/scenario_io_test.cpp tests/world_gen_test.cpp
  DEPS spot::scenario)
if(SPOT_BUILD_TESTS)
  target_compile_definitions(spot_scenario_tests PRIVATE
    SPOT_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
