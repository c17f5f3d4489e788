# Tests of bench/cluster. spot_cluster_tests: parsers, scripts, --scheduler local / parallel.
# spot_cluster_slurm_tests: on real slurmctld/slurmd started by scripts/slurm-local through a ctest
# fixture (cluster_slurm_start / cluster_slurm_stop; the stop runs even when a test fails), serial.
spot_add_test(spot_cluster_tests
  SOURCES tests/resources_test.cpp tests/submit_local_test.cpp
  DEPS spot::cluster)
add_dependencies(spot_cluster_tests spotsim)
target_compile_definitions(spot_cluster_tests PRIVATE SPOTSIM="$<TARGET_FILE:spotsim>" SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(spot_cluster_slurm_tests tests/slurm_test.cpp)
target_link_libraries(spot_cluster_slurm_tests PRIVATE spot::cluster GTest::gtest GTest::gtest_main)
set_target_properties(spot_cluster_slurm_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
spot_warnings(spot_cluster_slurm_tests)
add_dependencies(spot_cluster_slurm_tests spotsim)
target_compile_definitions(spot_cluster_slurm_tests PRIVATE SPOTSIM="$<TARGET_FILE:spotsim>" SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(SPOT_BUILD_RENDER)  # the merge job's report (its failure is only a warning there)
  target_compile_definitions(spot_cluster_slurm_tests PRIVATE SPOT_HAVE_REPORT=1)
endif()

# A short folder per build tree (the munge socket path must stay under 108 bytes).
string(MD5 _spot_build_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${_spot_build_hash}" 0 8 _spot_build_hash)
set(SPOT_SLURM_TEST_DIR "/tmp/spot-slurm-ctest-${_spot_build_hash}")
set(_slurm_local "${CMAKE_SOURCE_DIR}/scripts/slurm-local")
# Start: first stop whatever a killed earlier run left in that folder.
add_test(NAME cluster_slurm_start
         COMMAND sh -c "'${_slurm_local}' stop '${SPOT_SLURM_TEST_DIR}' && '${_slurm_local}' start '${SPOT_SLURM_TEST_DIR}'")
add_test(NAME cluster_slurm_stop COMMAND "${_slurm_local}" stop "${SPOT_SLURM_TEST_DIR}")
set_tests_properties(cluster_slurm_start PROPERTIES FIXTURES_SETUP slurm_cluster RESOURCE_LOCK slurm_cluster TIMEOUT 120)
set_tests_properties(cluster_slurm_stop PROPERTIES FIXTURES_CLEANUP slurm_cluster RESOURCE_LOCK slurm_cluster TIMEOUT 60)
gtest_discover_tests(spot_cluster_slurm_tests DISCOVERY_MODE PRE_TEST
                     WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                     PROPERTIES FIXTURES_REQUIRED slurm_cluster RESOURCE_LOCK slurm_cluster RUN_SERIAL TRUE
                                TIMEOUT 600
                                ENVIRONMENT "SPOT_SLURM_DIR=${SPOT_SLURM_TEST_DIR};SLURM_CONF=${SPOT_SLURM_TEST_DIR}/etc/slurm.conf")
