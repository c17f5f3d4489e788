# A project outside SPOT bench that uses the installed planner (the test spot_install_consumer
# builds it against `cmake --install` of the current build; README "Using the planner as a
# library"). Configure with -DCMAKE_PREFIX_PATH=<install prefix>.
cmake_minimum_required(VERSION 3.22)
project(spot_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(SpotBench 0.1 REQUIRED)

add_executable(spot_consumer main.cpp)
target_link_libraries(spot_consumer PRIVATE spot::spot)
