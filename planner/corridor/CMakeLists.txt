# spot::corridor: CIRI convex decomposition, MVIE, vertex enumeration, spatio-temporal corridors.
spot_add_library(spot_corridor ALIAS spot::corridor
  SOURCES src/ellipsoid.cpp src/vertices.cpp src/ciri.cpp src/st_corridor.cpp
  DEPS spot::core Eigen3::Eigen)

spot_add_test(spot_corridor_tests
  SOURCES tests/ellipsoid_test.cpp tests/vertices_test.cpp tests/ciri_test.cpp
          tests/st_corridor_test.cpp tests/former_code_test.cpp
  DEPS spot::corridor)
