# spot::trace: a small JSON reader of our own and the reader of trace files (results/SCHEMA.md).
spot_add_library(spot_trace ALIAS spot::trace
  SOURCES src/json.cpp src/trace_reader.cpp
  DEPS spot::core)

spot_add_test(spot_trace_tests
  SOURCES tests/json_test.cpp tests/trace_reader_test.cpp
  DEPS spot::trace)

# spot::trace_render: trace -> Scene -> PNG frames (the body of `spotsim render`); needs spot::render.
if(TARGET spot_render)
  spot_add_library(spot_trace_render ALIAS spot::trace_render
    SOURCES src/trace_scene.cpp
    DEPS spot::trace spot::render)
  spot_add_test(spot_trace_render_tests
    SOURCES tests/trace_scene_test.cpp
    DEPS spot::trace_render)
endif()
