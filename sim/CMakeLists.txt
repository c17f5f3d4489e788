# sim/: the Bullet world (spot::sim) and the offscreen renderer (spot::render, sim/render/).
# (spot::sim is defined here by the simulator issue.)
if(SPOT_BUILD_RENDER)
  spot_optional_subdirectory(render)
endif()
