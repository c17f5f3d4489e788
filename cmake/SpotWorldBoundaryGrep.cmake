# ctest spot_world_boundary: fails when a library source under planner/ or baselines/ (not under
# a tests/ folder) includes spot/world/
# (the generated world is the simulator's truth; a planner knows only its PlanRequest).
# Usage: cmake -DSOURCE_DIR=<repo> -P SpotWorldBoundaryGrep.cmake
set(offenders "")
set(scanned 0)
foreach(dir planner baselines)
  file(GLOB_RECURSE files ${SOURCE_DIR}/${dir}/*.hpp ${SOURCE_DIR}/${dir}/*.h ${SOURCE_DIR}/${dir}/*.cpp
                          ${SOURCE_DIR}/${dir}/*.cc)
  list(FILTER files EXCLUDE REGEX "/tests/")
  foreach(f ${files})
    math(EXPR scanned "${scanned} + 1")
    file(STRINGS ${f} hits REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]spot/world/")
    if(hits)
      file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
      list(APPEND offenders "${rel}: ${hits}")
    endif()
  endforeach()
endforeach()
if(scanned EQUAL 0)
  message(FATAL_ERROR "world boundary: no sources found under ${SOURCE_DIR}/planner or baselines")
endif()
if(offenders)
  list(JOIN offenders "\n  " text)
  message(FATAL_ERROR "world boundary: planner/ or baselines/ include spot/world/:\n  ${text}")
endif()
message(STATUS "world boundary: ${scanned} files under planner/ and baselines/, none includes spot/world/")
