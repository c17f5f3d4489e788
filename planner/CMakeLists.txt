# planner/: the algorithms, knowing nothing of the simulator (no sim/, no Bullet, no YAML).
find_package(NLopt REQUIRED)
find_package(nanoflann REQUIRED)

add_subdirectory(core)        # spot::core: the shared vocabulary (Eigen only)
add_subdirectory(collision)   # spot::collision: static kd-tree, spatio-temporal hash grid
add_subdirectory(st_rrt)      # spot::st_rrt: spatio-temporal RRT*
add_subdirectory(corridor)    # spot::corridor: CIRI decomposition, MVIE, ST corridors
add_subdirectory(minco)       # spot::minco: MINCO (s = 3, 4), L-BFGS via NLopt
add_subdirectory(backup)      # spot::backup: Cauchy potential field backup planner
add_subdirectory(spot)        # spot::spot: SPOT's state machine
