# spot_micro: one Google Benchmark binary made of every bench/micro/*_bench.cpp.
find_package(benchmark REQUIRED)
file(GLOB SPOT_MICRO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(SPOT_MICRO_SOURCES)
  add_executable(spot_micro ${SPOT_MICRO_SOURCES})
  target_link_libraries(spot_micro PRIVATE benchmark::benchmark benchmark::benchmark_main)
  # spot::loop brings the planner, the baselines, the simulator and the scenarios.
  target_link_libraries(spot_micro PRIVATE spot::loop spot::campaign spot::trace spot::process)
  # process_bench.cpp: the trivial planner at the other end of the round trip.
  add_dependencies(spot_micro spot_echo_planner)
  target_compile_definitions(spot_micro PRIVATE SPOT_ECHO_PLANNER="$<TARGET_FILE:spot_echo_planner>")
  if(SPOT_BUILD_RENDER)
    target_link_libraries(spot_micro PRIVATE spot::render)
  endif()
  spot_warnings(spot_micro)
  target_compile_definitions(spot_micro PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")  # trace_bench.cpp
  if(SPOT_BUILD_TESTS)
    # Keep the suite from rotting: every benchmark runs once, briefly.
    add_test(NAME spot_micro_smoke COMMAND spot_micro --benchmark_min_time=0.001
             )
    set_tests_properties(spot_micro_smoke PROPERTIES TIMEOUT 600)
  endif()
endif()
