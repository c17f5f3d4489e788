# spot::st_rrt: spatio-temporal RRT* with free spheres (SPOT paper Sec. III-B).
spot_add_library(spot_st_rrt ALIAS spot::st_rrt
  SOURCES src/st_rrt_star.cpp
  DEPS spot::collision spot::core)

spot_add_test(spot_st_rrt_tests
  SOURCES tests/st_rrt_star_test.cpp tests/nearest_set_test.cpp tests/node_index_test.cpp tests/informed_set_test.cpp
  DEPS spot::st_rrt nanoflann::nanoflann)
