# planner/: the algorithms, knowing nothing of the simulator (no sim/, no Bullet, no YAML).
# Installed as the CMake package SpotBench (cmake/SpotInstall.cmake; README "Using the planner as
# a library").
find_package(NLopt REQUIRED)
find_package(nanoflann REQUIRED)

add_subdirectory(core)        # spot::core: the shared vocabulary (Eigen only)
add_subdirectory(collision)   # spot::collision: static kd-tree, spatio-temporal hash grid
add_subdirectory(st_rrt)      # spot::st_rrt: spatio-temporal RRT*
add_subdirectory(corridor)    # spot::corridor: CIRI decomposition, MVIE, ST corridors
add_subdirectory(minco)       # spot::minco: MINCO (s = 3, 4), L-BFGS via NLopt
add_subdirectory(backup)      # spot::backup: Cauchy potential field backup planner
add_subdirectory(spot)        # spot::spot: SPOT's state machine

include(SpotInstall)
spot_install_libraries(spot_core spot_collision spot_st_rrt spot_corridor spot_minco spot_backup
                       spot_spot)

# A project outside this tree builds and flies SPOT against the installed package (tests/consumer).
if(SPOT_BUILD_TESTS)
  string(TOUPPER "${CMAKE_BUILD_TYPE}" _spot_bt)
  add_test(NAME spot_install_consumer
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_DIR=${PROJECT_SOURCE_DIR}/tests/consumer
      -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer
      -DGENERATOR=${CMAKE_GENERATOR}
      -DCXX=${CMAKE_CXX_COMPILER}
      -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
      "-DCXX_FLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_spot_bt}}"
      "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
      -P ${PROJECT_SOURCE_DIR}/tests/consumer/check_install.cmake)
  set_tests_properties(spot_install_consumer PROPERTIES TIMEOUT 600 LABELS install)
endif()
