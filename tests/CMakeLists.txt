find_package(GTest REQUIRED)
include(GoogleTest)

# One executable for the suite keeps link time down; files mirror core/.
add_executable(shade_tests
  batch_test.cpp
  camera_test.cpp
  chart_test.cpp
  cli_test.cpp
  colour_test.cpp
  compare_test.cpp
  config_test.cpp
  extremes_test.cpp
  fog_test.cpp
  gltf_samples_test.cpp
  hostile_test.cpp
  image_io_test.cpp
  materials_test.cpp
  meshes_test.cpp
  metrics_test.cpp
  plan_test.cpp
  raster_test.cpp
  render_test.cpp
  scene_test.cpp
  shading_test.cpp
  tangents_test.cpp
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

# The Mesa peer (OSMesa, llvmpipe) and the conformance tests against it, when
# libosmesa6-dev is installed (scripts/setup.sh installs it). Not in sanitizer
# builds: Mesa is not instrumented, and its JIT is not ours to check.
pkg_check_modules(OSMesa IMPORTED_TARGET osmesa)
if(OSMesa_FOUND AND NOT SHADE_SANITIZE AND NOT SHADE_FUZZ)
  add_library(shade_mesa_peer STATIC peer/mesa_peer.cpp)
  target_include_directories(shade_mesa_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(shade_mesa_peer PUBLIC shade_core PkgConfig::OSMesa PRIVATE shade_warnings)
  target_sources(shade_tests PRIVATE conformance_test.cpp)
  target_link_libraries(shade_tests PRIVATE shade_mesa_peer)
elseif(NOT OSMesa_FOUND)
  message(WARNING "libosmesa6-dev not found: the Mesa conformance tests are not built (run scripts/setup.sh)")
endif()
