# Benchmarks are programs, not tests: they print times and ratios measured in one
# run, so machine noise cancels in the ratios.
add_executable(shade_bench bench_render.cpp)
target_link_libraries(shade_bench PRIVATE shade_core shade_warnings benchmark::benchmark)
target_compile_definitions(shade_bench PRIVATE SHADE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# Not a Google Benchmark: prints the 8-bit banding table of the README.
add_executable(shade_banding banding.cpp)
target_link_libraries(shade_banding PRIVATE shade_core shade_warnings)

# Prints the README's table of transparency sort modes: time and error against `exact`.
add_executable(shade_transparency transparency.cpp)
target_link_libraries(shade_transparency PRIVATE shade_core shade_warnings)
target_compile_definitions(shade_transparency PRIVATE SHADE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Frame time against Mesa llvmpipe through the test-only OSMesa peer (when built).
if(TARGET shade_mesa_peer)
  add_executable(shade_vs_mesa vs_mesa.cpp)
  target_link_libraries(shade_vs_mesa PRIVATE shade_core shade_mesa_peer shade_warnings)
  # llvmpipe's whole process beside shade's (scripts/bench/process_bench.sh).
  add_executable(shade_mesa_render mesa_render.cpp)
  target_link_libraries(shade_mesa_render PRIVATE shade_core shade_mesa_peer shade_warnings)
endif()
