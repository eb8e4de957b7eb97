find_package(GTest REQUIRED)
include(GoogleTest)

# One executable for the suite keeps link time down; files mirror core/.
add_executable(shade_tests
  camera_test.cpp
  chart_test.cpp
  cli_test.cpp
  colour_test.cpp
  compare_test.cpp
  config_test.cpp
  extremes_test.cpp
  fog_test.cpp
  hostile_test.cpp
  image_io_test.cpp
  materials_test.cpp
  meshes_test.cpp
  metrics_test.cpp
  raster_test.cpp
  render_test.cpp
  scene_test.cpp
  shading_test.cpp
  texture_test.cpp
  trade_test.cpp
  transparency_test.cpp
)
target_link_libraries(shade_tests PRIVATE shade_core shade_warnings GTest::gtest_main OpenImageIO::OpenImageIO)
target_compile_definitions(shade_tests PRIVATE
  SHADE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHADE_BINARY="$<TARGET_FILE:shade>")
add_dependencies(shade_tests shade)
gtest_discover_tests(shade_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The JSON Schema of the config, checked against the bundled example configs.
add_test(NAME config_schema COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_schema.py)
