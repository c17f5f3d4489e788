# spot::spot: SPOT's state machine (Initial / Incremental / Backup / Hover) over ST-RRT*,
# the spatio-temporal corridor, MINCO and the backup planner; the safety monitor.
spot_add_library(spot_spot ALIAS spot::spot
  SOURCES src/cloud_filter.cpp src/safety_monitor.cpp src/spot_planner.cpp src/spot_method.cpp
  DEPS spot::core spot::collision spot::st_rrt spot::backup)

spot_add_test(spot_spot_tests
  SOURCES tests/safety_monitor_test.cpp tests/spot_planner_test.cpp tests/backup_encounter_test.cpp
          tests/corridor_bounds_test.cpp tests/cloud_filter_test.cpp
  DEPS spot::spot)
