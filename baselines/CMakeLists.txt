# baselines/: each baseline a Planner made of planner/ modules plus only what differs.
spot_optional_subdirectory(straight)   # spot::straight: flies the straight line (the floor)
spot_optional_subdirectory(super)      # SUPER (Ren et al. 2025), super-1 and super-5
spot_optional_subdirectory(sogm)       # wu2024ICRA (SOGM)

add_library(spot_baselines INTERFACE)
foreach(t spot_straight spot_super spot_sogm)
  if(TARGET ${t})
    target_link_libraries(spot_baselines INTERFACE ${t})
  endif()
endforeach()
add_library(spot::baselines ALIAS spot_baselines)
