add_library(shade_core STATIC
  batch.cpp
  camera.cpp
  chart.cpp
  colour.cpp
  compare.cpp
  config.cpp
  coverage_simd.cpp  # compiled once per SIMD target, as shade_simd.cpp
  gltf_integers.cpp
  image_io.cpp
  output_files.cpp
  job.cpp
  materials.cpp
  meshes.cpp
  metrics.cpp
  plan.cpp
  raster.cpp
  render.cpp
  render_kernels.cpp  # the pixel kernels, one instantiation per feature set
  render_simd.cpp  # the SIMD pixel path
  render_stats.cpp  # --stats json
  resolve.cpp  # a tile's shaded samples into pixels
  scene.cpp
  scene_files.cpp
  scene_gltf.cpp  # the only file that includes tiny_gltf.h
  shade_simd.cpp  # compiled once per SIMD target by Highway's foreach_target.h
  tangents.cpp
  texture.cpp
  trade.cpp
  visibility.cpp  # coverage and the depth test per tile, the stage before shading
)
target_include_directories(shade_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(shade_core PUBLIC SHADE_VERSION="${PROJECT_VERSION}"
  # The OpenColorIO config `ocio:` transforms use when neither the config nor $OCIO names one.
  SHADE_OCIO_CONFIG="${PROJECT_SOURCE_DIR}/configs/ocio/config.ocio")
target_link_libraries(shade_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE shade_warnings hwy::hwy TinyGLTF::TinyGLTF yaml-cpp OpenImageIO::OpenImageIO PkgConfig::OpenColorIO)
# The SIMD coverage loop promises depths bit-identical to the scalar loop's: no
# multiply-add fusing there (GCC fuses by default outside ISO C, and the AVX2 and
# AVX-512 targets have FMA).
set_source_files_properties(coverage_simd.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
