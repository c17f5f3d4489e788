# spot::compare: `spotsim compare` (paired tests of methods and campaigns flown on the same worlds).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

spot_add_library(spot_compare ALIAS spot::compare
  SOURCES src/paired_stats.cpp src/compare.cpp src/equivalence.cpp src/compare_command.cpp
  DEPS spot::campaign
  PRIVATE_DEPS CLI11::CLI11 nlohmann_json::nlohmann_json)

if(SPOT_BUILD_TESTS)
  # A front end whose methods succeed on known seeds, so that the discordant pairs are known.
  add_executable(spotsim_pairs tests/spotsim_pairs.cpp)
  target_link_libraries(spotsim_pairs PRIVATE spot::cli)
  set_target_properties(spotsim_pairs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
  spot_warnings(spotsim_pairs)

  spot_add_test(spot_compare_tests
    SOURCES tests/paired_stats_test.cpp tests/compare_test.cpp
    DEPS spot::compare spot::cluster nlohmann_json::nlohmann_json)
  add_dependencies(spot_compare_tests spotsim_pairs)
  target_compile_definitions(spot_compare_tests PRIVATE
    SPOTSIM_PAIRS="$<TARGET_FILE:spotsim_pairs>"
    SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
