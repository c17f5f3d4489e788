# spot::core: the shared vocabulary (Eigen only).
spot_add_library(spot_core ALIAS spot::core
  SOURCES
    src/piecewise_polynomial.cpp
    src/hpolytope.cpp
    src/planner.cpp
    src/method_descriptor.cpp
    src/rng.cpp
    src/dynamic_limits.cpp
    src/polytope_vertices.cpp
  DEPS Eigen3::Eigen)

spot_add_test(spot_core_tests
  SOURCES tests/piecewise_polynomial_test.cpp tests/rng_test.cpp
          tests/hpolytope_test.cpp tests/dynamic_limits_test.cpp tests/astar_test.cpp
  DEPS spot::core)
