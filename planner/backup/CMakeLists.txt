# spot::backup: SPOT's backup mode (paper Sec. III-E): C_static, Cauchy potential field escape
# direction, backup goal, and the path -> corridor -> MINCO tools shared with the FSM.
spot_add_library(spot_backup ALIAS spot::backup
  SOURCES src/cauchy_field.cpp src/trajectory_tools.cpp src/backup_planner.cpp
  DEPS spot::core spot::collision spot::st_rrt spot::corridor spot::minco)

spot_add_test(spot_backup_tests
  SOURCES tests/cauchy_field_test.cpp tests/backup_planner_test.cpp
  DEPS spot::backup)
