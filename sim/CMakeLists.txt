# sim/: the Bullet world (spot::sim) and the offscreen renderer (spot::render, sim/render/).
find_package(PkgConfig REQUIRED)
# Double-precision Bullet; its pkg-config flags carry -DBT_USE_DOUBLE_PRECISION, passed on PUBLIC so
# every translation unit that might see a Bullet header agrees on btScalar.
pkg_check_modules(BULLET64 REQUIRED IMPORTED_TARGET bullet-float64)

spot_add_library(spot_sim ALIAS spot::sim
  SOURCES
    src/quadrotor.cpp
    src/controller.cpp
    src/world.cpp
    src/sensors.cpp
    src/tracker.cpp
  DEPS spot::core spot::world PkgConfig::BULLET64)

spot_add_test(spot_sim_tests
  SOURCES tests/dynamics_test.cpp tests/sensors_test.cpp tests/world_test.cpp
  DEPS spot::sim)

if(SPOT_BUILD_RENDER)
  add_subdirectory(render)
endif()
