# `import shade`: the Python module over core/ (pybind11, against Debian's python3).
# Built into build/python/; PYTHONPATH=build/python finds it.
# NO_EXTRAS: no link-time optimisation (a bound call is not a hot loop; LTO doubled the link).
pybind11_add_module(shade_python MODULE NO_EXTRAS shade_module.cpp)
set_target_properties(shade_python PROPERTIES OUTPUT_NAME shade LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(shade_python PRIVATE shade_core shade_warnings)
# Bindings, not loops (the work is core's, at the build's flags): -O1 compiles in half the time.
target_compile_options(shade_python PRIVATE -O1)
add_dependencies(shade_python shade_oiio)
