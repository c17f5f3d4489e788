# spot::render: offscreen snapshots of a Scene (OSMesa + legacy GL), PNG through libpng.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(GIF REQUIRED)  # animated clips (libgif-dev)

spot_add_library(spot_render ALIAS spot::render
  SOURCES src/image.cpp src/osmesa_context.cpp src/polytope_mesh.cpp src/scene.cpp src/renderer.cpp
          src/demo_scene.cpp src/gif.cpp src/clip_overlay.cpp
  DEPS spot::core
  PRIVATE_DEPS PkgConfig::OSMESA PNG::PNG GIF::GIF)

spot_add_test(spot_render_tests
  SOURCES tests/image_test.cpp tests/polytope_mesh_test.cpp tests/renderer_test.cpp tests/gif_test.cpp
  DEPS spot::render GIF::GIF)  # gif_test reads the frame boxes with giflib
