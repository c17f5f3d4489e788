# scenarios/: scenario and campaign files, their schema validation, seeded world generation.
# (Header-only until the campaign issue adds the parser.)
add_library(spot_scenario INTERFACE)
target_include_directories(spot_scenario INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(spot_scenario INTERFACE spot_core)
add_library(spot::scenario ALIAS spot_scenario)
