# spot::straight: the `straight` method (flies the minimum-jerk straight line, ignores obstacles).
spot_add_library(spot_straight ALIAS spot::straight
  SOURCES src/straight_planner.cpp src/straight_method.cpp
  DEPS spot::core)

spot_add_test(spot_straight_tests SOURCES tests/straight_planner_test.cpp DEPS spot::straight)
