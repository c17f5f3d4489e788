cmake_minimum_required(VERSION 3.22)
project(spot_bench VERSION 0.1.0 LANGUAGES C CXX)

# SPOT bench: a headless batch benchmarking simulator for UAV planners among moving obstacles.
# Layout and dependency rules: see README.md and results/SCHEMA.md.

option(SPOT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SPOT_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks (spot_micro)" ON)
option(SPOT_BUILD_RENDER "Build the OSMesa offscreen renderer (spot::render)" ON)
option(SPOT_WERROR "Treat warnings as errors" OFF)
option(SPOT_BUILD_FUZZERS "Build the libFuzzer targets in bench/fuzz (Clang; the `fuzz` preset)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SpotHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

if(SPOT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # Every design document a source cites (under docs/) is in the repository (docs/README.md).
  add_test(NAME spot_docs_citations
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/SpotDocsCitations.cmake)
endif()

add_subdirectory(planner)
add_subdirectory(world)
add_subdirectory(scenarios)
add_subdirectory(sim)
add_subdirectory(baselines)
add_subdirectory(bench)
if(SPOT_BUILD_TESTS)
  add_subdirectory(tests/plugin)  # plugins: the installed example and defective ones
endif()
