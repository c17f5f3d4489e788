# spot::trace: the reader of trace files (results/SCHEMA.md), JSON parsed by simdjson (Debian's
# libsimdjson-dev, its CMake package).
find_package(simdjson REQUIRED)
spot_add_library(spot_trace ALIAS spot::trace
  SOURCES src/trace_reader.cpp
  DEPS spot::core spot::world spot::diagnostic
  PRIVATE_DEPS simdjson::simdjson)

# spot::request_recording: a trial's plan requests in a compact file (deflated by zlib, Debian's
# zlib1g-dev), for the replay benchmarks and their test (bench/micro).
find_package(ZLIB REQUIRED)
spot_add_library(spot_request_recording ALIAS spot::request_recording
  SOURCES src/request_recording.cpp
  DEPS spot::core
  PRIVATE_DEPS ZLIB::ZLIB)

spot_add_test(spot_trace_tests
  SOURCES tests/trace_reader_test.cpp
  DEPS spot::trace)

# spot::trace_render: trace -> Scene -> PNG frames (the body of `spotsim render`); needs spot::render.
if(SPOT_BUILD_RENDER)
  spot_add_library(spot_trace_render ALIAS spot::trace_render
    SOURCES src/trace_scene.cpp
    DEPS spot::trace spot::render)
  spot_add_test(spot_trace_render_tests
    SOURCES tests/trace_scene_test.cpp
    DEPS spot::trace_render)
endif()

# `spotsim render` (bench/cli/render_command.cpp) driven through CLI11 without the rest of spotsim.
if(SPOT_BUILD_RENDER AND SPOT_BUILD_TESTS)
  find_package(CLI11 REQUIRED)
  spot_add_test(spot_render_command_tests
    SOURCES tests/render_command_test.cpp ${PROJECT_SOURCE_DIR}/bench/cli/render_command.cpp
    DEPS spot::trace_render CLI11::CLI11)
  target_include_directories(spot_render_command_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench/cli/include)
  target_compile_definitions(spot_render_command_tests PRIVATE SPOT_HAVE_RENDER=1)
endif()
