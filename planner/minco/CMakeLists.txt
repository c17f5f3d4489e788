# spot::minco: MINCO (s = 3, 4) with a banded O(N) solve, corridor trajectory optimisation (NLopt).
spot_add_library(spot_minco ALIAS spot::minco
  SOURCES src/banded.cpp src/minco.cpp src/traj_opt.cpp
  DEPS spot::core spot::corridor Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt)

spot_add_test(spot_minco_tests
  SOURCES tests/minco_test.cpp tests/traj_opt_test.cpp
  DEPS spot::minco spot::corridor)
