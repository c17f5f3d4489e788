# spot::corridor: CIRI convex decomposition, MVIE, vertex enumeration, spatio-temporal corridors.
find_path(SPOT_LBFGSPP_INCLUDE LBFGS.h REQUIRED) # Debian liblbfgspp-dev (header-only): FIRI's MVIE
spot_add_library(spot_corridor ALIAS spot::corridor
  SOURCES src/ellipsoid.cpp src/firi_mvie.cpp src/vertices.cpp src/ciri.cpp src/st_corridor.cpp
  DEPS spot::core Eigen3::Eigen)
target_include_directories(spot_corridor SYSTEM PRIVATE ${SPOT_LBFGSPP_INCLUDE})

spot_add_test(spot_corridor_tests
  SOURCES tests/ellipsoid_test.cpp tests/vertices_test.cpp tests/ciri_test.cpp
          tests/st_corridor_test.cpp tests/former_code_test.cpp tests/firi_mvie_test.cpp
  DEPS spot::corridor)
