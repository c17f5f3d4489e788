# spot::process: planners in any language, as programs speaking the process protocol over their
# standard input and output (docs/process-protocol.md). JSON through nlohmann-json (Debian).
find_package(nlohmann_json 3 REQUIRED)
spot_add_library(spot_process ALIAS spot::process
  SOURCES src/child_process.cpp src/protocol.cpp src/process_planner.cpp src/process_method.cpp
  DEPS spot::core spot::scenario
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

spot_add_test(spot_process_tests
  SOURCES tests/process_planner_test.cpp
  DEPS spot::process nlohmann_json::nlohmann_json)
if(TARGET spot_process_tests)
  target_compile_definitions(spot_process_tests PRIVATE
    SPOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SPOT_HOSTILE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests/hostile")
endif()

# The trivial C++ planner of the round-trip benchmark.
add_executable(spot_echo_planner echo_planner.cpp)
spot_warnings(spot_echo_planner)

# Process methods through the real binary.
if(SPOT_BUILD_TESTS)
  spot_add_test(spot_process_method_tests SOURCES tests/process_method_test.cpp DEPS spot::campaign)
  add_dependencies(spot_process_method_tests spotsim)
  target_compile_definitions(spot_process_method_tests PRIVATE
    SPOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SPOTSIM="$<TARGET_FILE:spotsim>")
endif()
