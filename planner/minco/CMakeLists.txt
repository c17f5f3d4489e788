# spot::minco: MINCO (s = 3, 4) with a banded O(N) solve, corridor trajectory optimisation (L-BFGS:
# NLopt by default, liblbfgs or LBFGS++ by option; include/spot/minco/lbfgs.hpp).
find_library(SPOT_LIBLBFGS lbfgs REQUIRED)      # Debian liblbfgs-dev
find_path(SPOT_LBFGSPP_INCLUDE LBFGS.h REQUIRED) # Debian liblbfgspp-dev (header-only)
spot_add_library(spot_minco ALIAS spot::minco
  SOURCES src/banded.cpp src/minco.cpp src/traj_opt.cpp src/lbfgs_backend.cpp
  DEPS spot::core spot::corridor Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt ${SPOT_LIBLBFGS})
target_include_directories(spot_minco SYSTEM PRIVATE ${SPOT_LBFGSPP_INCLUDE})

spot_add_test(spot_minco_tests
  SOURCES tests/minco_test.cpp tests/traj_opt_test.cpp
  DEPS spot::minco spot::corridor)
