# spotsim: the command line (run, merge, table, validate). The front end is a library so that the
# tests can drive it with a fake trial function (bench/campaign/tests).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

spot_add_library(spot_cli ALIAS spot::cli
  SOURCES src/spotsim.cpp src/methods_listing.cpp render_command.cpp
  DEPS spot::campaign
  PRIVATE_DEPS CLI11::CLI11 spot::cluster spot::compare spot::results_db spot::process nlohmann_json::nlohmann_json)
if(SPOT_BUILD_RENDER)  # `spotsim render` (render_command.cpp; refuses when built without it)
  target_link_libraries(spot_cli PRIVATE spot_trace_render)
  target_compile_definitions(spot_cli PRIVATE SPOT_HAVE_RENDER=1)
endif()

if(SPOT_BUILD_RENDER)  # `spotsim report` (bench/report; it draws clips)
  target_link_libraries(spot_cli PRIVATE spot_report)
  target_compile_definitions(spot_cli PRIVATE SPOT_HAVE_REPORT=1 SPOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# The bridge from the method registry (bench/loop) to the front end's hooks.
spot_add_library(spot_cli_registry ALIAS spot::cli_registry
  SOURCES src/registry_hooks.cpp
  DEPS spot::cli spot::loop)

add_executable(spotsim main.cpp)
target_link_libraries(spotsim PRIVATE spot::cli spot::cli_registry spot::loop)
spot_warnings(spotsim)
