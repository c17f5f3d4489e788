# The test spot_install_consumer (cmake -P): install the current build into a fresh prefix, check
# that nothing of the simulator went with it, configure and build tests/consumer against it, run it.
# Inputs: BUILD_DIR, CONSUMER_DIR, WORK_DIR, GENERATOR, CXX, BUILD_TYPE, CXX_FLAGS, LINKER_FLAGS.
cmake_minimum_required(VERSION 3.22)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# Only the planner: its seven libraries, its headers (spot/<module>/), the package files.
file(GLOB_RECURSE installed RELATIVE ${prefix} ${prefix}/*)
list(SORT installed)
string(REPLACE ";" "\n  " listing "${installed}")
message(STATUS "installed into ${prefix}:\n  ${listing}")
foreach(f ${installed})
  if(NOT f MATCHES "^include/spot/(core|collision|st_rrt|corridor|minco|backup|spot)/[a-z0-9_]+\\.hpp$"
     AND NOT f MATCHES "^lib[^/]*/libspot_(core|collision|st_rrt|corridor|minco|backup|spot)\\.a$"
     AND NOT f MATCHES "^lib[^/]*/cmake/SpotBench/SpotBench[A-Za-z-]*\\.cmake$")
    message(FATAL_ERROR "unexpected file in the install tree: ${f}")
  endif()
endforeach()
file(GLOB exports ${prefix}/lib*/cmake/SpotBench/SpotBenchTargets*.cmake)
foreach(f ${exports})
  file(STRINGS ${f} sim_refs REGEX "[Bb]ullet|BULLET|spot_sim|spot::sim|osmesa|yaml")
  if(sim_refs)
    message(FATAL_ERROR "${f} refers to the simulator: ${sim_refs}")
  endif()
endforeach()
file(GLOB_RECURSE headers ${prefix}/include/*.hpp)
foreach(h ${headers})
  file(STRINGS ${h} bad REGEX "#include [<\"](spot/(sim|scenario|loop|bench|render)/|btBullet|Bullet)")
  if(bad)
    message(FATAL_ERROR "${h} includes the simulator: ${bad}")
  endif()
endforeach()

set(launcher)
if(DEFINED ENV{CMAKE_CXX_COMPILER_LAUNCHER})
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=$ENV{CMAKE_CXX_COMPILER_LAUNCHER})
endif()
run("configure tests/consumer" ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
    -DCMAKE_CXX_FLAGS_INIT=${CXX_FLAGS} -DCMAKE_EXE_LINKER_FLAGS_INIT=${LINKER_FLAGS} ${launcher})
run("build tests/consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run("spot_consumer" ${WORK_DIR}/build/spot_consumer)
message(STATUS "${run_output}")
