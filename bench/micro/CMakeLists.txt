# spot_micro: one Google Benchmark binary made of every bench/micro/*_bench.cpp.
find_package(benchmark REQUIRED)

# Recorded corridor-optimisation problems (bench/micro/data) and the optimiser comparison's figures.
add_library(spot_trajopt_record STATIC recorded_problems.cpp)
target_link_libraries(spot_trajopt_record PUBLIC spot::minco)
target_include_directories(spot_trajopt_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
spot_warnings(spot_trajopt_record)
# spot_record_trajopt SCENARIO OUT: records the problems from real spot and super-5 trials.
add_executable(spot_record_trajopt record_trajopt.cpp)
target_link_libraries(spot_record_trajopt PRIVATE spot_trajopt_record spot::loop)
spot_warnings(spot_record_trajopt)
# spot_optimizer_table: the side-by-side table of results/bench/optimizer.md (and, with --only, one
# method x backend for callgrind).
add_executable(spot_optimizer_table optimizer_table.cpp)
target_link_libraries(spot_optimizer_table PRIVATE spot_trajopt_record spot::bench)
target_compile_definitions(spot_optimizer_table PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
spot_warnings(spot_optimizer_table)
spot_add_test(spot_optimizer_tests
  SOURCES tests/optimizer_test.cpp
  DEPS spot_trajopt_record)
if(TARGET spot_optimizer_tests)
  target_compile_definitions(spot_optimizer_tests PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# Recorded plan-request sequences of real trials (bench/micro/data/replay) and their replay.
add_library(spot_request_replay STATIC request_replay.cpp)
target_link_libraries(spot_request_replay PUBLIC spot::request_recording spot::loop)
target_include_directories(spot_request_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
spot_warnings(spot_request_replay)
# spot_record_requests SCENARIO METHOD OUT: records one trial's requests.
add_executable(spot_record_requests record_requests.cpp)
target_link_libraries(spot_record_requests PRIVATE spot_request_replay)
spot_warnings(spot_record_requests)
spot_add_test(spot_replay_tests
  SOURCES tests/replay_test.cpp
  DEPS spot_request_replay)
if(TARGET spot_replay_tests)
  target_compile_definitions(spot_replay_tests PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

file(GLOB SPOT_MICRO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(SPOT_MICRO_SOURCES)
  add_executable(spot_micro ${SPOT_MICRO_SOURCES})
  target_link_libraries(spot_micro PRIVATE benchmark::benchmark benchmark::benchmark_main)
  # spot::loop brings the planner, the baselines, the simulator and the scenarios.
  target_link_libraries(spot_micro PRIVATE spot::loop spot::campaign spot::trace spot::process spot_trajopt_record spot_request_replay)
  # process_bench.cpp: the trivial planner at the other end of the round trip.
  add_dependencies(spot_micro spot_echo_planner)
  target_compile_definitions(spot_micro PRIVATE SPOT_ECHO_PLANNER="$<TARGET_FILE:spot_echo_planner>")
  if(SPOT_BUILD_RENDER)
    target_link_libraries(spot_micro PRIVATE spot::render)
  endif()
  spot_warnings(spot_micro)
  target_compile_definitions(spot_micro PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")  # trace_bench.cpp, optimizer_bench.cpp
  if(SPOT_BUILD_TESTS)
    # Keep the suite from rotting: every benchmark runs once, briefly.
    add_test(NAME spot_micro_smoke COMMAND spot_micro --benchmark_min_time=0.001
             )
    set_tests_properties(spot_micro_smoke PROPERTIES TIMEOUT 600)
  endif()
endif()
