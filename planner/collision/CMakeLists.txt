# spot::collision: static nearest-distance indices (nanoflann, PCL, brute force), the
# spatio-temporal hash grid of SPOT's Alg. 1-2, and clearance queries for the tree.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree)

spot_add_library(spot_collision ALIAS spot::collision
  SOURCES
    src/static_index.cpp
    src/static_index_pcl.cpp
    src/st_hash_grid.cpp
    src/clearance.cpp
    src/safety_criterion.cpp
  DEPS spot::core
  PRIVATE_DEPS nanoflann::nanoflann ${PCL_LIBRARIES})
# PCL headers are included by src/static_index_pcl.cpp only (the imported targets bring them).

spot_add_test(spot_collision_tests
  SOURCES tests/static_index_test.cpp tests/st_hash_grid_test.cpp tests/clearance_test.cpp
    tests/safety_criterion_test.cpp
  DEPS spot::collision)
