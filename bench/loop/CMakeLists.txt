# spot::loop: the closed-loop trial (bench::RunTrial), the method registry and the trace writer.
# Every method (spot, spot-nobackup, straight, super-1, super-5, sogm) is registered in
# src/builtin_methods.cpp.
spot_add_library(spot_loop ALIAS spot::loop
  SOURCES
    src/closed_loop.cpp
    src/method_registry.cpp
    src/builtin_methods.cpp
    src/json_writer.cpp
    src/trace_writer.cpp
    src/failure_cause.cpp
    src/plugin_loader.cpp
  PRIVATE_DEPS ${CMAKE_DL_LIBS}
  DEPS spot::bench spot::core spot::world spot::sim spot::scenario spot::straight spot::spot spot::super spot::process
       spot::sogm)

spot_add_test(spot_loop_tests
  SOURCES tests/loop_test.cpp tests/registry_test.cpp tests/rules_test.cpp tests/outcome_test.cpp
  DEPS spot::loop)
if(SPOT_BUILD_TESTS)
  target_compile_definitions(spot_loop_tests PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# SPOT in the closed loop on the paper scenario: succeeds, reproducible bit for bit.
spot_add_test(spot_spot_loop_tests
  SOURCES tests/spot_closed_loop_test.cpp
  DEPS spot::loop)

# SPOT's backup in scripted encounters through the real loop (issue 10).
spot_add_test(spot_backup_loop_tests
  SOURCES tests/backup_encounter_test.cpp
  DEPS spot::loop)

# Recorded hashes of paper.yaml worlds and `straight` trial records (built by the Clang lane too).
spot_add_test(spot_determinism_tests
  SOURCES tests/determinism_test.cpp
  DEPS spot::loop)
if(SPOT_BUILD_TESTS)
  target_compile_definitions(spot_determinism_tests PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# TraceWriter -> spot::trace reader round trip (and NaN -> null).
spot_add_test(spot_trace_round_trip_tests
  SOURCES tests/trace_round_trip_test.cpp
  DEPS spot::loop spot::trace)
if(SPOT_BUILD_TESTS)
  target_compile_definitions(spot_trace_round_trip_tests PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# Adding a method touches its folder plus one registration line: no method name as a string
# literal in bench/ or scripts/ outside the registry (names read from `spotsim methods --format json`).
if(SPOT_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME spot_method_names_check
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/method_names/check_method_names.py
                   $<TARGET_FILE:spotsim> ${PROJECT_SOURCE_DIR})
endif()
