# spot::super: the SUPER baseline (Ren et al., Sci. Robot. 2025), methods super-1 and super-5.
spot_add_library(spot_super ALIAS spot::super
  SOURCES src/occupancy_map.cpp src/grid_astar.cpp src/attitude_limits.cpp src/sampled_penalties.cpp src/backup_optimizer.cpp src/exploratory_optimizer.cpp src/super_planner.cpp src/super_method.cpp
  DEPS spot::core spot::corridor spot::minco Eigen3::Eigen)

spot_add_test(spot_super_tests
  SOURCES tests/occupancy_map_test.cpp tests/grid_astar_test.cpp tests/sampled_penalties_test.cpp tests/attitude_limits_test.cpp tests/backup_optimizer_test.cpp tests/exploratory_optimizer_test.cpp tests/super_planner_test.cpp
  DEPS spot::super)
