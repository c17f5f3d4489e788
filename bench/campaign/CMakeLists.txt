find_package(nlohmann_json 3 REQUIRED)
# spot::campaign: campaign runner (forked, isolated trials; crash-safe CSV; resume; shards),
# merge, meta.json, Table I / Table II.
spot_add_library(spot_campaign ALIAS spot::campaign
  SOURCES
    src/csv.cpp
    src/stats.cpp
    src/runner.cpp
    src/interrupt_hint.cpp
    src/meta.cpp
    src/merge.cpp
    src/output_lock.cpp
    src/tables.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
  DEPS spot::bench spot::scenario
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# The binary's own git revision (spotsim --version, meta.json): regenerated at every build, the
# file only rewritten when HEAD or the dirty state changed.
add_custom_target(spot_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
  COMMENT "git revision -> build_info.cpp")
add_dependencies(spot_campaign spot_build_info)
target_compile_definitions(spot_campaign PRIVATE SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(SPOT_BUILD_TESTS)
  # The CLI front end with a fake trial function and test methods (crash, throw, nan, hang).
  add_executable(spotsim_fake tests/spotsim_fake.cpp)
  target_link_libraries(spotsim_fake PRIVATE spot::cli)
  set_target_properties(spotsim_fake PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
  spot_warnings(spotsim_fake)

  spot_add_test(spot_campaign_tests
    SOURCES tests/campaign_test.cpp tests/cli_test.cpp tests/interrupt_test.cpp tests/robust_test.cpp
    DEPS spot::campaign spot::cli_registry)
  # The real binary (bench/cli) for the input checks, the fake one for the runner's properties.
  add_dependencies(spot_campaign_tests spotsim_fake spotsim)
  target_compile_definitions(spot_campaign_tests PRIVATE
    SPOTSIM="$<TARGET_FILE:spotsim>"
    SPOTSIM_FAKE="$<TARGET_FILE:spotsim_fake>"
    SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SPOT_CAMPAIGN_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests")
  if(SPOT_BUILD_RENDER)  # spotsim has `report` (bench/cli/CMakeLists.txt); the tests ask it then
    target_compile_definitions(spot_campaign_tests PRIVATE SPOT_HAVE_REPORT=1)
  endif()
endif()
