# spot::spot_planner: SPOT's state machine (Initial / Incremental / Backup / Hover) over ST-RRT*,
# the spatio-temporal corridor, MINCO and the backup planner; the safety monitor.
spot_add_library(spot_fsm ALIAS spot::spot_planner
  SOURCES src/cloud_filter.cpp src/safety_monitor.cpp src/spot_planner.cpp
  DEPS spot::core spot::collision spot::st_rrt spot::backup)

spot_add_test(spot_fsm_tests
  SOURCES tests/safety_monitor_test.cpp tests/spot_planner_test.cpp tests/backup_encounter_test.cpp
          tests/corridor_bounds_test.cpp
  DEPS spot::spot_planner)

# SPOT in the closed loop (bench::RunTrial): linked by target name, which CMake resolves after
# bench/ has been configured; skipped when the loop module is absent.
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/loop/CMakeLists.txt)
  spot_add_test(spot_fsm_loop_tests
    SOURCES tests/closed_loop_test.cpp
    DEPS spot_loop spot_scenario)
endif()
