# spotsim: the command line (run, merge, table, validate). The front end is a library so that the
# tests can drive it with a fake trial function (bench/campaign/tests).
find_package(CLI11 REQUIRED)

spot_add_library(spot_cli ALIAS spot::cli
  SOURCES src/spotsim.cpp render_command.cpp
  DEPS spot::campaign
  PRIVATE_DEPS CLI11::CLI11 spot::cluster spot::compare spot::results_db)
if(SPOT_BUILD_RENDER)  # `spotsim render` (render_command.cpp; refuses when built without it)
  target_link_libraries(spot_cli PRIVATE spot_trace_render)
  target_compile_definitions(spot_cli PRIVATE SPOT_HAVE_RENDER=1)
endif()

if(SPOT_BUILD_RENDER)  # `spotsim report` (bench/report; it draws clips)
  target_link_libraries(spot_cli PRIVATE spot_report)
  target_compile_definitions(spot_cli PRIVATE SPOT_HAVE_REPORT=1 SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

add_executable(spotsim main.cpp)
target_link_libraries(spotsim PRIVATE spot::cli spot::loop)
spot_warnings(spotsim)
