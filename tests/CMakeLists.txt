find_package(GTest REQUIRED)

# One executable for the suite keeps link time down; folders and files mirror core/.
add_executable(shade_tests
  jobs/batch_test.cpp
  render/camera_test.cpp
  output/chart_test.cpp
  cli/cli_test.cpp
  output/colour_test.cpp
  output/exr_file_test.cpp
  jobs/compare_test.cpp
  config/config_test.cpp
  render/coverage_simd_test.cpp
  render/extremes_test.cpp
  lighting/fog_test.cpp
  scene/gltf_integers_test.cpp
  scene/gltf_samples_test.cpp
  cli/hostile_test.cpp
  cli/validator_corpus_test.cpp
  output/image_io_test.cpp
  jobs/job_test.cpp
  lighting/materials_test.cpp
  scene/meshes_test.cpp
  output/metrics_test.cpp
  output/output_files_test.cpp
  render/plan_test.cpp
  render/raster_test.cpp
  render/render_test.cpp
  render/resolve_test.cpp
  scene/scene_test.cpp
  render/shading_simd_test.cpp
  render/surface_simd_test.cpp
  config/settings_test.cpp
  lighting/shading_test.cpp
  jobs/sequence_test.cpp
  scene/tangents_test.cpp
  scene/texture_test.cpp
  jobs/trade_test.cpp
  render/transparency_test.cpp
  render/vertex_simd_test.cpp
  render/planes_simd_test.cpp
  render/visibility_test.cpp
  render/kernel_agreement_test.cpp
  jobs/asked_test.cpp
  lighting/brdf_test.cpp
  render/gltf_brdf_test.cpp
  scene/image_decode_test.cpp
  output/flip_test.cpp
  jobs/trade_plot_test.cpp
  scene/gltf_draco_test.cpp
  scene/gltf_scenes_test.cpp
  scene/gltf_animation_test.cpp
  scene/gltf_extensions_test.cpp
  scene/gltf_values_test.cpp
  scene/gltf_meshopt_test.cpp
)
target_link_libraries(shade_tests PRIVATE shade_core shade_warnings GTest::gtest_main OpenImageIO::OpenImageIO PNG::PNG JPEG::JPEG ${STB_LIBRARY}
  meshoptimizer::meshoptimizer)  # its encoders make the EXT_meshopt_compression test files
# Test code is compiled with little optimisation: it is built twice by the test command
# and its time is in core/, which keeps the build's own flags.
target_compile_options(shade_tests PRIVATE -O1)
if(SHADE_SANITIZE OR SHADE_FUZZ)
  # Under clang with ASan and UBSan, -O1 makes the test files three times slower to
  # compile than -O0 and their run only a little faster (docs/development.md); core keeps -O1.
  target_compile_options(shade_tests PRIVATE -O0)
endif()
# Compiled as 6 unity files of ~6 tests each: every test file parses gtest, glm and the
# core headers and instantiates the same templates, which was most of its compile time
# (halved; docs/development.md). The list keeps the order of file names the batches were
# made with: a file-local helper's name must not clash with another's in its batch.
set_target_properties(shade_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
add_dependencies(shade_tests shade config_schema_lists shade_manual)
# Run as a few shards (gtest's own sharding) rather than one process per case, which
# would pay the start-up (the image libraries, OSMesa) and each suite's fixture per case. One case: build/bin/shade_tests --gtest_filter='Suite.Case'.
set(SHADE_TEST_SHARDS 8)
math(EXPR last_shard "${SHADE_TEST_SHARDS} - 1")
foreach(shard RANGE ${last_shard})
  add_test(NAME shade_tests_${shard}_of_${SHADE_TEST_SHARDS} COMMAND shade_tests --gtest_brief=1)
  set_tests_properties(shade_tests_${shard}_of_${SHADE_TEST_SHARDS} PROPERTIES TIMEOUT 900
                       ENVIRONMENT "GTEST_TOTAL_SHARDS=${SHADE_TEST_SHARDS};GTEST_SHARD_INDEX=${shard};SHADE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

# The C++ sources as .clang-format lays them out (clang-format from scripts/setup.sh).
add_test(NAME format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh)

# core/'s folders include only themselves and the folders below them, with no cycle.
add_test(NAME layers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})

# `cmake --install` gives a tree that still works once moved (tests/install/check_install.sh).
if(NOT SHADE_SANITIZE AND NOT SHADE_FUZZ)
  add_test(NAME install_relocatable COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh
                                            ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
endif()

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
  target_sources(shade_tests PRIVATE render/conformance_test.cpp)
  target_link_libraries(shade_tests PRIVATE shade_mesa_peer)
elseif(NOT OSMesa_FOUND)
  message(WARNING "libosmesa6-dev not found: the Mesa conformance tests are not built (run scripts/setup.sh)")
endif()

# `import shade` (python/): pytest from Debian's python3-pytest, against the module
# the build put in build/python and the shade executable beside the tests.
if(TARGET shade_python)
  add_dependencies(shade_tests shade_python)
  add_test(NAME python_module COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SHADE=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/shade")
endif()

# Every shell command of the README's and docs/*.md's code blocks, run at a small size
# (tests/readme_commands.py --list shows which run and why the others do not). Release
# only: the commands are the user's, and the sanitized suite runs the same code.
if(NOT SHADE_SANITIZE AND NOT SHADE_FUZZ)
  add_test(NAME readme_commands COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands.py
                                        ${PROJECT_SOURCE_DIR} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
endif()
