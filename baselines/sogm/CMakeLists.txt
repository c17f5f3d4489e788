# spot::sogm: the wu2024ICRA baseline (spatio-temporal occupancy grid + kinodynamic space-time A*).
spot_add_library(spot_sogm ALIAS spot::sogm
  SOURCES src/st_occupancy.cpp src/st_astar.cpp src/sogm_planner.cpp src/sogm_method.cpp
  DEPS spot::core spot::corridor spot::minco Eigen3::Eigen)

spot_add_test(spot_sogm_tests
  SOURCES tests/st_occupancy_test.cpp tests/st_astar_test.cpp tests/sogm_planner_test.cpp
  DEPS spot::sogm)
