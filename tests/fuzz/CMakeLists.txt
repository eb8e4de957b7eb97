# libFuzzer targets for the two parsers of untrusted input. Built only with
# -DSHADE_FUZZ=ON and clang; run by scripts/fuzz.sh.
foreach(target fuzz_gltf fuzz_config)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE shade_core)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
