# Folders by stage, each including only folders below it (docs/architecture.md):
# util < lighting < output < scene < config < render < jobs.
add_library(shade_core STATIC
  util/install_paths.cpp  # shade's own files found relative to the running code
  lighting/environment.cpp
  lighting/materials.cpp
  output/chart.cpp
  output/colour.cpp
  output/srgb_simd.cpp  # compiled once per SIMD target, as render/shading_simd.cpp
  output/flip.cpp  # LDR-FLIP, compare's perceptual column
  output/exr_file.cpp  # EXR through OpenEXR (zip and zips: OpenEXR's Core API, libdeflate)
  output/image_io.cpp
  output/metrics.cpp
  output/oiio_bridge.cpp  # loads libshade_oiio.so on first use
  output/output_files.cpp
  output/text.cpp  # text drawn into images (compare's sheet, the chart)
  output/png_file.cpp  # PNG through libpng
  scene/gltf_accessors.cpp  # the glTF loader (core/scene/gltf_loader.h), one file per step
  scene/gltf_animation.cpp  # animation sampled at a time into the nodes' pose
  scene/gltf_draco.cpp  # KHR_draco_mesh_compression through Debian's libdraco
  scene/gltf_meshopt.cpp  # EXT_meshopt_compression through Debian's libmeshoptimizer
  scene/gltf_spec_fixups.cpp
  scene/gltf_integers.cpp
  scene/gltf_loader.cpp
  scene/gltf_materials.cpp
  scene/gltf_meshes.cpp
  scene/gltf_nodes.cpp
  scene/image_decode.cpp  # PNG through libpng, JPEG through libjpeg-turbo, the rest through stb_image
  scene/meshes.cpp
  scene/scene.cpp
  scene/scene_files.cpp
  scene/tangents.cpp
  scene/texture.cpp
  config/choices.cpp  # the names of every enumerated setting (core/config/choices.h)
  config/config.cpp
  config/config_tree.cpp  # YAML/JSON into one tree with places; the typed reads every file schema uses
  render/camera.cpp
  render/coverage_simd.cpp  # compiled once per SIMD target, as shading_simd.cpp
  render/kernels.cpp  # the pixel kernels, one instantiation per feature set
  render/kernels_simd.cpp  # the SIMD pixel path
  render/plan.cpp
  render/raster.cpp
  render/render.cpp  # the frame: its stages in order, the tiles on threads
  render/vertex_stage.cpp  # vertices projected; varyings and vertex lighting where set-up keeps them
  render/setup.cpp  # clipping, culling and bounding into triangle records
  render/render_stats.cpp  # --stats json
  render/resolve.cpp  # a tile's shaded samples into pixels (per SIMD target, as shading_simd.cpp)
  render/shading_simd.cpp  # compiled once per SIMD target by Highway's foreach_target.h
  render/surface_simd.cpp  # the same: texture maps and materials per sample in lanes
  render/vertex_simd.cpp  # the same: the vertex stage's projection in lanes
  render/planes_simd.cpp  # the same: a tile's triangles' weight planes in lanes
  render/visibility.cpp  # coverage and the depth test per tile, the stage before shading
  jobs/batch.cpp
  jobs/build_info.cpp  # --version: the SIMD target and the libraries' versions
  jobs/compare.cpp
  jobs/compare_sheet.cpp  # its heat maps and contact sheet
  jobs/environment_map.cpp  # an environment map read and prepared, once per file
  jobs/images.cpp  # convert and chart
  jobs/job.cpp
  jobs/sequence.cpp  # an orbit of the camera rendered from one loaded scene, frame patterns
  jobs/trade.cpp
  jobs/trade_plot.cpp  # its picture, as SVG
)
target_include_directories(shade_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(shade_core PUBLIC SHADE_VERSION="${PROJECT_VERSION}"
  SHADE_OIIO_VERSION="${OpenImageIO_VERSION}"
  # The OpenColorIO config of the build tree (an installed tree has its own: core/util/install_paths.h).
  SHADE_OCIO_CONFIG="${PROJECT_SOURCE_DIR}/configs/ocio/config.ocio")
target_link_libraries(shade_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE shade_warnings hwy::hwy TinyGLTF::TinyGLTF yaml-cpp OpenEXR::OpenEXR OpenEXR::OpenEXRCore PkgConfig::libdeflate
          PNG::PNG JPEG::JPEG PkgConfig::OpenColorIO draco::draco meshoptimizer::meshoptimizer
          ${FARMHASH_LIBRARY} ${STB_LIBRARY} ${CMAKE_DL_LIBS})
target_include_directories(shade_core SYSTEM PRIVATE ${FARMHASH_INCLUDE_DIR})

# OpenImageIO as a module beside the executables, opened on first use (core/output/oiio_bridge.h):
# linked into them it would cost every run its dynamic loading (docs/performance.md).
add_library(shade_oiio MODULE output/oiio_module.cpp)
target_include_directories(shade_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shade_oiio PRIVATE shade_warnings OpenImageIO::OpenImageIO)
set_target_properties(shade_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                      CXX_VISIBILITY_PRESET hidden)
add_dependencies(shade_core shade_oiio)
install(TARGETS shade_oiio LIBRARY DESTINATION lib/shade)  # core/util/install_paths.h finds it there
# The SIMD coverage loop, projection, weight planes and resolve promise depths, positions,
# planes and pixels bit-identical to the scalar code's: no multiply-add fusing there (GCC fuses by default outside ISO C,
# and the AVX2 and AVX-512 targets have FMA).
set_source_files_properties(render/coverage_simd.cpp render/vertex_simd.cpp render/planes_simd.cpp render/resolve.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# The sanitized build (ASan + UBSan, the test command's largest cost) compiles less:
# the kernels' lighting specialisations are left to the release suite (see
# SHADE_FEW_KERNEL_VARIANTS in render/kernels.cpp, a quarter of the file's compile time),
# and the SIMD shading file skips UBSan's pointer-overflow check (ASan still checks every
# access).
if(SHADE_FUZZ)
  target_compile_options(shade_core PRIVATE -fsanitize=fuzzer-no-link)
endif()
if(SHADE_SANITIZE OR SHADE_FUZZ)
  set_property(SOURCE render/kernels.cpp APPEND PROPERTY COMPILE_DEFINITIONS SHADE_FEW_KERNEL_VARIANTS)
  set_property(SOURCE render/shading_simd.cpp render/surface_simd.cpp APPEND PROPERTY COMPILE_OPTIONS
               -fno-sanitize=pointer-overflow)
  # The SIMD files for three of Highway's five x86 targets: AVX-512, AVX2 and the scalar
  # one (vectors of 16, 8 and 1 lanes: the widest and narrowest tails). The release suite
  # runs SSE4 and SSSE3 (4 lanes) through every test (docs/development.md: the sanitized
  # phase 28 s shorter).
  target_compile_definitions(shade_core PRIVATE "HWY_DISABLED_TARGETS=(HWY_SSSE3|HWY_SSE4)")
endif()
# The sanitized build compiles core as unity files of six, and the release build file by
# file (the product's objects, and a quick rebuild of one file): most of a core file's
# compile time under the sanitizers is parsing the same json, yaml and glm headers.
# The Highway files re-include themselves per target, and the kernels (the heaviest
# file) gain nothing from company: they stay alone.
if(SHADE_SANITIZE OR SHADE_FUZZ)
  set_target_properties(shade_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
  set_source_files_properties(render/coverage_simd.cpp render/shading_simd.cpp render/surface_simd.cpp
                              render/vertex_simd.cpp render/planes_simd.cpp render/resolve.cpp render/kernels.cpp
                              output/srgb_simd.cpp
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
