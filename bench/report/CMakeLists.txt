# spot::report: `spotsim report DIR` (static HTML page of a campaign with a failure gallery).
# Needs the renderer (clips) and nlohmann-json (meta.json).
if(SPOT_BUILD_RENDER)
  find_package(nlohmann_json REQUIRED)
  spot_add_library(spot_report ALIAS spot::report
    SOURCES src/report.cpp
    DEPS spot::campaign spot::trace_render
    PRIVATE_DEPS nlohmann_json::nlohmann_json spot::compare spot::cluster)
endif()

if(SPOT_BUILD_RENDER AND SPOT_BUILD_TESTS)
  spot_add_test(spot_report_tests
    SOURCES tests/report_test.cpp
    DEPS spot::report nlohmann_json::nlohmann_json)
  add_dependencies(spot_report_tests spotsim)
  target_compile_definitions(spot_report_tests PRIVATE
    SPOTSIM="$<TARGET_FILE:spotsim>"
    SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SPOTSIM_FAKE="$<TARGET_FILE:spotsim_fake>"
    SPOTSIM_PAIRS="$<TARGET_FILE:spotsim_pairs>")
  add_dependencies(spot_report_tests spotsim_fake spotsim_pairs)
endif()
