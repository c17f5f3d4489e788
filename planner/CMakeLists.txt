# planner/: the algorithms, knowing nothing of the simulator (no sim/, no Bullet, no YAML).
add_subdirectory(core)

find_package(NLopt REQUIRED)
find_package(nanoflann REQUIRED)

# Each sub-module is a small library; spot::planner gathers them.
spot_optional_subdirectory(collision)   # spot::collision: static kd-tree, spatio-temporal hash grid
spot_optional_subdirectory(st_rrt)      # spot::st_rrt: spatio-temporal RRT*
spot_optional_subdirectory(corridor)    # spot::corridor: CIRI decomposition, MVIE, ST corridors
spot_optional_subdirectory(minco)       # spot::minco: MINCO (s = 3, 4), L-BFGS via NLopt
spot_optional_subdirectory(backup)      # spot::backup: Cauchy potential field backup planner
spot_optional_subdirectory(spot)        # spot::spot_planner: the FSM planner

add_library(spot_planner INTERFACE)
foreach(t spot_collision spot_st_rrt spot_corridor spot_minco spot_backup spot_fsm)
  if(TARGET ${t})
    target_link_libraries(spot_planner INTERFACE ${t})
  endif()
endforeach()
target_link_libraries(spot_planner INTERFACE spot_core)
add_library(spot::planner ALIAS spot_planner)
