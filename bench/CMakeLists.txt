# Benchmarks are programs, not tests: they print times and ratios measured in one
# run, so machine noise cancels in the ratios.
add_executable(shade_bench bench_render.cpp)
target_link_libraries(shade_bench PRIVATE shade_core shade_warnings benchmark::benchmark)

# Not a Google Benchmark: prints the 8-bit banding table of the README.
add_executable(shade_banding banding.cpp)
target_link_libraries(shade_banding PRIVATE shade_core shade_warnings)
