# An out-of-tree planner for SPOT bench: one .cpp built into a plugin against the installed
# SpotBench package (README "Add your own planner"):
#   cmake -S examples/plugin -B build-plugin -DCMAKE_PREFIX_PATH=<SpotBench install prefix>
#   cmake --build build-plugin
#   spotsim run --plugin build-plugin/libstop_line.so --scenario scenarios/paper.yaml --method stop-line ...
cmake_minimum_required(VERSION 3.22)
project(stop_line_plugin LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(SpotBench 0.1 REQUIRED)

# MODULE: a library to dlopen, never linked against. It carries its own copy of spot::core.
add_library(stop_line MODULE stop_line_planner.cpp)
target_link_libraries(stop_line PRIVATE spot::core)
# Only the two entry points need to be visible.
set_target_properties(stop_line PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
